// What the viewer asks for: the proxy the zoom implies, and the region on screen, snapped so that
// a small pan asks for nothing new.
#include "apps/kage-view/model/view_region.h"

#include <gtest/gtest.h>

using namespace kage;
using namespace kage::view;

TEST(ViewRegion, TheZoomImpliesTheProxy)
{
    EXPECT_EQ(proxyForZoom(2.0f), 1);
    EXPECT_EQ(proxyForZoom(1.0f), 1);
    EXPECT_EQ(proxyForZoom(0.6f), 1);
    EXPECT_EQ(proxyForZoom(0.5f), 2);  // two frame pixels a screen pixel: half resolution loses nothing
    EXPECT_EQ(proxyForZoom(0.3f), 2);
    EXPECT_EQ(proxyForZoom(0.25f), 4);
    EXPECT_EQ(proxyForZoom(0.05f), 4);
}

TEST(ViewRegion, ZoomedInOnlyWhatIsOnScreenAndAMarginIsAskedFor)
{
    const Box2i frame{0, 0, 7680, 4320};
    // 1600 x 1000 screen pixels at 1:1 over the middle of an 8K frame.
    const Box2i visible{3000, 1600, 4600, 2600};
    const Box2i r = requestRegion(visible, frame);
    EXPECT_TRUE(r.contains(visible));
    EXPECT_LT(r.area(), visible.area() * 2);  // the screen's worth and its margin, of a frame 20 times larger
    EXPECT_EQ(r.x0 % 128, 0);
    EXPECT_EQ(r.y1 % 128, 0);
    // A pan by a few pixels that takes the margin across no grid line asks for the same region:
    // the picture computed serves it.
    EXPECT_EQ(requestRegion({3010, 1610, 4610, 2610}, frame), r);
    EXPECT_EQ(r, (Box2i{2816, 1536, 4736, 2688}));  // a sixteenth of the view's size around it, snapped
}

TEST(ViewRegion, ZoomedOutTheRegionKeepsNearTheFrame)
{
    const Box2i frame{0, 0, 1920, 1080};
    const Box2i r = requestRegion({-4000, -3000, 6000, 4000}, frame);
    EXPECT_EQ(r, frame.grown(240));  // an eighth of the larger side beyond the frame, no more
    EXPECT_TRUE(requestRegion({5000, 5000, 6000, 6000}, frame).empty());
}

TEST(ViewRegion, FittedToTheWindowTheFrameAndWhatIsShownBeyondIt)
{
    // 1920 x 1080 fitted to a 1600 x 1000 window (zoom 5/6): 60 rows beyond the frame above and
    // below are on screen. They are asked for, snapped to 32; the pan margin is not, beyond the frame.
    const Box2i frame{0, 0, 1920, 1080};
    EXPECT_EQ(requestRegion({0, -60, 1920, 1140}, frame), (Box2i{0, -64, 1920, 1152}));
    // The whole frame and nothing beyond it on screen: the frame.
    EXPECT_EQ(requestRegion(frame, frame), frame);
}

TEST(ViewRegion, AtAProxyTheRegionCoversEveryPixelItTouches)
{
    EXPECT_EQ(atProxy({-3, 5, 9, 10}, 2), (Box2i{-2, 2, 5, 5}));
    EXPECT_EQ(atProxy({0, 0, 8, 8}, 4), (Box2i{0, 0, 2, 2}));
    EXPECT_TRUE(atProxy({}, 2).empty());
}
