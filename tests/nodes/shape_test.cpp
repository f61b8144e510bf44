// Shape: rectangles and ellipses, anti-aliased and soft, held to OpenImageIO's filled box, to the
// disc's area and to the soft edge's formula; the data window is the shape and its edge.
#include "mattes.h"

#include "graph/testing.h"

#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace kage;
using namespace kage::testing;

namespace {

NodeHarness& frame(NodeHarness& n) { return n.set("width", 32.0).set("height", 24.0); }

} // namespace

// Edges x = 7..17 and y = 7..13: every pixel inside or outside, as OpenImageIO's filled box with
// corners at pixels (7, 7) and (16, 12) draws it.
TEST(Shape, AHardRectangleOnWholePixelsIsExact)
{
    NodeHarness n("Shape");
    frame(n).set("center", "[12, 10]").set("size", "[10, 6]").set("color", "[1, 0.5, 0.25]");
    const ImagePtr out = n.evaluate();
    EXPECT_EQ(out->dataWindow(), (Box2i{7, 7, 17, 13}));
    OIIO::ImageBuf box(OIIO::ImageSpec(32, 24, 4, OIIO::TypeDesc::FLOAT));
    const float colour[4] = {1, 0.5f, 0.25f, 1};
    OIIO::ImageBufAlgo::render_box(box, 7, 7, 16, 12, colour, true);
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 32; ++x)
            for (int c = 0; c < 4; ++c) ASSERT_EQ(out->at(x, y, c), box.getchannel(x, y, 0, c)) << x << ", " << y;
}

// Radius 8: the coverage's one-pixel edge adds pi / 12 to pi r^2 (the ramp's second moment), and
// sampling at centres moves it by as much again (measured 200.86 against 201.06); 0.3% of the
// area allows both.
TEST(Shape, ADiscsAreaIsPiRSquared)
{
    NodeHarness n("Shape");
    frame(n).set("type", "ellipse").set("center", "[16, 12]").set("size", "[16, 16]");
    const ImagePtr out = n.evaluate();
    EXPECT_NEAR(alphaSum(*out), std::numbers::pi * 64, 0.6);
    EXPECT_EQ(out->dataWindow(), (Box2i{8, 4, 24, 20}));  // centres within 8.5 of (16, 12)
    EXPECT_EQ(out->nonZeroBounds(), out->dataWindow());
    n.set("softness", 4.0);  // a softer edge keeps the area: pi (r^2 + w^2 / 12)
    EXPECT_NEAR(alphaSum(*n.evaluate()), std::numbers::pi * (64 + 16.0 / 12), 0.6);
}

// Softness 8 on the left edge at x = 8: alpha rises linearly from 0 at x = 4 to 1 at x = 12.
TEST(Shape, ASoftEdgeGoesFromZeroToOneOverTheSoftness)
{
    NodeHarness n("Shape");
    frame(n).set("center", "[16, 12]").set("size", "[16, 100]").set("softness", 8.0);
    const ImagePtr out = n.evaluate();
    for (int x = 0; x < 16; ++x) EXPECT_NEAR(out->at(x, 12, 3), std::clamp((x + 0.5 - 4) / 8, 0.0, 1.0), 1e-6) << x;
    EXPECT_EQ(out->dataWindow(), (Box2i{4, 0, 28, 24}));
}

TEST(Shape, InvertedItCoversTheWholeArea)
{
    NodeHarness n("Shape");
    frame(n).set("center", "[12, 10]").set("size", "[10, 6]").set("invert", "true").set("opacity", 0.5);
    const ImagePtr out = n.evaluate(1, 2);
    EXPECT_EQ(out->dataWindow(), (Box2i{-2, -2, 34, 26}));
    EXPECT_EQ(out->at(-2, -2, 3), 0.5f);
    EXPECT_EQ(out->at(12, 10, 3), 0.0f);
    EXPECT_EQ(out->at(17, 10, 0), 0.5f);  // premultiplied white
}

// Turned 45 degrees counter-clockwise as seen (y down), a bar's right end rises to the upper right.
TEST(Shape, RotationTurnsCounterClockwiseAsSeen)
{
    NodeHarness n("Shape");
    frame(n).set("center", "[16, 12]").set("size", "[20, 2]").set("rotation", 45.0);
    const ImagePtr out = n.evaluate();
    EXPECT_GT(out->at(20, 6, 3), 0.5f);
    EXPECT_EQ(out->at(20, 17, 3), 0.0f);
    EXPECT_TRUE(out->dataWindow().contains(out->nonZeroBounds()));
    EXPECT_TRUE(out->nonZeroBounds().grown(1).contains(out->dataWindow()));
    n.set("size", "[6, 10]").set("rotation", 90.0);  // a quarter turn swaps width and height
    NodeHarness upright("Shape");
    frame(upright).set("center", "[16, 12]").set("size", "[10, 6]");
    EXPECT_LT(compare(*n.evaluate(), *upright.evaluate()).maxAbs, 1e-9);
}

TEST(Shape, NothingToDrawHasAnEmptyDataWindow)
{
    NodeHarness n("Shape");
    frame(n).set("center", "[12, 10]").set("size", "[10, 6]").set("opacity", 0.0);
    EXPECT_TRUE(n.evaluate()->dataWindow().empty());
    n.set("opacity", 1.0).set("size", "[0, 6]");
    EXPECT_TRUE(n.evaluate()->dataWindow().empty());
    n.set("center", "[-50, 10]").set("size", "[10, 6]");  // outside the frame
    EXPECT_TRUE(n.evaluate()->dataWindow().empty());
}

TEST(Shape, ParametersAndTheOverscanChangeTheHash)
{
    NodeHarness n("Shape");
    frame(n).set("center", "[12, 10]").set("size", "[10, 6]");
    const Hash a = n.hash();
    n.set("softness", 2.0);
    EXPECT_NE(n.hash(), a);
    n.set("softness", 0.0);
    EXPECT_EQ(n.hash(), a);
    n.input("format", filled(20, 10, Box2i{}, 0, 0, 0, 0));
    const Hash b = n.hash();
    EXPECT_NE(b, a);
    EXPECT_EQ(n.evaluate()->frame(), (Box2i{0, 0, 20, 10}));
    n.input("format", filled(20, 10, Box2i{3, 3, 8, 8}, 1, 1, 1, 1));  // the same frame: the same shape
    EXPECT_EQ(n.hash(), b);
}

// Keys [1, 0] and [11, 16] on softness: 8 at frame 6, the edge of the soft-edge case.
TEST(Shape, AKeyedSoftnessInterpolates)
{
    NodeHarness n("Shape");
    frame(n).set("center", "[16, 12]").set("size", "[16, 100]").set("softness", R"({"keys": [[1, 0], [11, 16]]})");
    const ImagePtr out = n.evaluate(6);
    for (int x = 0; x < 16; ++x) EXPECT_NEAR(out->at(x, 12, 3), std::clamp((x + 0.5 - 4) / 8, 0.0, 1.0), 1e-6) << x;
}

// A hard rectangle's coverage is its area in each pixel, which the box filter keeps: any whole
// pixel edges (odd ones straddle proxy pixels) give the proxy exactly. A soft edge on even pixels
// is linear within each proxy pixel, so equal up to float rounding too. A disc's edge is a ramp
// across the distance, one pixel of the image drawn, which is no box filter of a curve: measured
// 0.050 at most (0.011 on average) at its hard edge and 0.035 soft, held within 0.08 and 0.05.
TEST(Shape, ProxyHalfIsTheFullResultBoxFiltered)
{
    NodeHarness n("Shape");
    frame(n).set("center", "[12, 10]").set("size", "[10, 6]");
    Image full = downsample(*n.evaluate(), 2);
    EXPECT_LT(compare(*n.proxy(2).evaluate(), full).maxAbs, 1e-6);
    n.proxy(1).set("center", "[16, 12]").set("size", "[16, 8]").set("softness", 8.0);
    full = downsample(*n.evaluate(), 2);
    EXPECT_LT(compare(*n.proxy(2).evaluate(), full).maxAbs, 1e-6);
    n.proxy(1).set("type", "ellipse").set("size", "[16, 16]").set("softness", 0.0);
    full = downsample(*n.evaluate(), 2);
    const Difference hard = compare(*n.proxy(2).evaluate(), full);
    EXPECT_LT(hard.maxAbs, 0.08);
    EXPECT_LT(hard.meanAbs, 0.02);
    n.proxy(1).set("softness", 4.0);
    full = downsample(*n.evaluate(), 2);
    EXPECT_LT(compare(*n.proxy(2).evaluate(), full).maxAbs, 0.05);
}
