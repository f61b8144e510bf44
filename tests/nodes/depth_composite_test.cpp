#include "core/error.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

using namespace kage;
using namespace kage::testing;

namespace {
// Three overlapping half-transparent layers of different colours over an opaque background.
const Image bg = filled(20, 10, Box2i{0, 0, 20, 10}, 0.5f, 0.5f, 0.5f, 1.0f);
const Image red = filled(20, 10, Box2i{2, 2, 12, 8}, 0.5f, 0.0f, 0.0f, 0.5f);
const Image green = filled(20, 10, Box2i{6, 0, 16, 6}, 0.0f, 0.25f, 0.0f, 0.25f);
const Image blue = filled(20, 10, Box2i{8, 4, 18, 10}, 0.0f, 0.0f, 0.75f, 0.75f);

// A over B, premultiplied, one pixel.
std::array<float, 4> over(const std::array<float, 4>& a, const std::array<float, 4>& b)
{
    std::array<float, 4> o;
    for (int c = 0; c < 4; ++c) o[c] = a[c] + b[c] * (1 - a[3]);
    return o;
}

std::array<float, 4> px(const Image& img, int x, int y) { return {img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2), img.at(x, y, 3)}; }
} // namespace

TEST(DepthComposite, StacksTheFarthestFirst)
{
    // Red nearest, blue farthest, green between: at (10, 5), where all three overlap, the result is
    // red over green over blue over the background, whatever the ports they come in on.
    NodeHarness n("DepthComposite");
    n.input("background", bg).input("character", blue).input("other", red).input("other_2", green);
    n.set("depth", -100).set("other_depth", 20).set("other_2_depth", -30);
    const ImagePtr out = n.evaluate();
    const auto want = over(px(red, 10, 5), over(px(green, 10, 5), over(px(blue, 10, 5), px(bg, 10, 5))));
    for (int c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(out->at(10, 5, c), want[c]) << c;
    // Reordered by depth alone: blue nearest now.
    n.set("depth", 50);
    const ImagePtr flipped = n.evaluate();
    const auto want2 = over(px(blue, 10, 5), over(px(red, 10, 5), over(px(green, 10, 5), px(bg, 10, 5))));
    for (int c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(flipped->at(10, 5, c), want2[c]) << c;
    EXPECT_NE(out->at(10, 5, 2), flipped->at(10, 5, 2));
}

TEST(DepthComposite, EqualDepthsKeepThePortOrder)
{
    NodeHarness n("DepthComposite");
    n.input("background", bg).input("character", red).input("other", blue).set("depth", 0).set("other_depth", 0);
    const auto want = over(px(blue, 10, 5), over(px(red, 10, 5), px(bg, 10, 5)));
    const ImagePtr out = n.evaluate();
    for (int c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(out->at(10, 5, c), want[c]) << c;
}

TEST(DepthComposite, DataWindowIsTheUnion)
{
    NodeHarness n("DepthComposite");
    const Image small = filled(20, 10, Box2i{5, 5, 8, 8}, 0.5f, 0.5f, 0.5f, 1.0f);
    n.input("background", small).input("other_3", red).input("other", green);
    EXPECT_EQ(n.evaluate()->dataWindow(), (Box2i{2, 0, 16, 8}));
}

TEST(DepthComposite, WithoutLayersItPassesTheBackgroundThrough)
{
    NodeHarness n("DepthComposite");
    n.input("background", bg);
    EXPECT_EQ(n.hash(), n.inputHash("background"));
}

TEST(DepthComposite, LayersMustHaveTheBackgroundsFrame)
{
    NodeHarness n("DepthComposite");
    n.input("background", bg).input("other_2", filled(10, 10, Box2i{0, 0, 10, 10}, 0, 0, 0, 1));
    EXPECT_EQ(errorMessage([&] { n.evaluate(); }),
              "node 'subject' at frame 1: input 'other_2' is 10 x 10 but input 'background' is 20 x 10: both inputs must have the same frame size");
}
