// Ramp: linear and radial gradients, held to the formula written out here and to OpenImageIO's
// vertical fill; the data window covers the area asked for, less what a transparent end leaves zero.
#include "graph/testing.h"

#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace kage;
using namespace kage::testing;

namespace {

// Premultiplied ends of the ramps below: (1, 0.5, 0) at 0.8 and (0, 0.25, 1) at 0.4.
const double end0[4] = {0.8, 0.4, 0, 0.8}, end1[4] = {0, 0.1, 0.4, 0.4};

NodeHarness& colours(NodeHarness& n)
{
    return n.set("width", 32.0).set("height", 24.0).set("color0", "[1, 0.5, 0]").set("alpha0", 0.8).set("color1", "[0, 0.25, 1]").set("alpha1", 0.4);
}

double mixed(double t, int c, bool smooth) { return end0[c] + (end1[c] - end0[c]) * (smooth ? t * t * (3 - 2 * t) : t); }

// The largest difference from `expected(x, y, c)` over the frame.
template <class F>
double worst(const Image& img, F&& expected)
{
    double w = 0;
    for (int y = 0; y < img.frameHeight(); ++y)
        for (int x = 0; x < img.frameWidth(); ++x)
            for (int c = 0; c < 4; ++c) w = std::max(w, std::abs(double(img.at(x, y, c)) - double(expected(x, y, c))));
    return w;
}

// t along p0 = (4, 3) to p1 = (28, 20) at the pixel's centre.
double linearT(int x, int y)
{
    const double dx = 24, dy = 17;
    return std::clamp(((x + 0.5 - 4) * dx + (y + 0.5 - 3) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
}

} // namespace

TEST(Ramp, LinearFollowsTheFormula)
{
    NodeHarness n("Ramp");
    colours(n).set("p0", "[4, 3]").set("p1", "[28, 20]");
    const ImagePtr out = n.evaluate();
    EXPECT_EQ(out->frame(), (Box2i{0, 0, 32, 24}));
    EXPECT_EQ(out->dataWindow(), out->frame());
    EXPECT_LT(worst(*out, [](int x, int y, int c) { return mixed(linearT(x, y), c, false); }), 1e-6);  // float rounding
    n.set("falloff", "smooth");
    EXPECT_LT(worst(*n.evaluate(), [](int x, int y, int c) { return mixed(linearT(x, y), c, true); }), 1e-6);
}

// OpenImageIO's fill(top, bottom) gives the top row `top` and the bottom row `bottom`, linear in
// between: a ramp from the centre of row 0 to the centre of the last row.
TEST(Ramp, AVerticalRampIsOpenImageIOsFill)
{
    NodeHarness n("Ramp");
    colours(n).set("p0", "[7, 0.5]").set("p1", "[7, 23.5]");
    const ImagePtr out = n.evaluate();
    const float top[4] = {0.8f, 0.4f, 0, 0.8f}, bottom[4] = {0, 0.1f, 0.4f, 0.4f};
    const OIIO::ImageBuf fill = OIIO::ImageBufAlgo::fill(top, bottom, OIIO::ROI(0, 32, 0, 24, 0, 1, 0, 4));
    EXPECT_LT(worst(*out, [&](int x, int y, int c) { return fill.getchannel(x, y, 0, c); }), 1e-6);
}

// Centre (16, 12), radius 6, to transparent: nothing beyond the radius, so the data window is the
// pixels whose centres are within it.
TEST(Ramp, RadialFollowsTheFormulaAndStopsAtTheRadius)
{
    NodeHarness n("Ramp");
    colours(n).set("type", "radial").set("center", "[16, 12]").set("radius", 6.0).set("alpha1", 0.0);
    const ImagePtr out = n.evaluate();
    EXPECT_EQ(out->dataWindow(), (Box2i{10, 6, 22, 18}));
    EXPECT_EQ(out->nonZeroBounds(), out->dataWindow());
    const auto expected = [](int x, int y, int c) {
        const double t = std::min(std::hypot(x + 0.5 - 16, y + 0.5 - 12) / 6, 1.0);
        return end0[c] * (1 - t);
    };
    EXPECT_LT(worst(*out, expected), 1e-6);
}

TEST(Ramp, ATransparentEndKeepsTheDataWindowTight)
{
    NodeHarness n("Ramp");
    colours(n).set("p0", "[0, 8]").set("p1", "[0, 16]").set("alpha0", 0.0);
    EXPECT_EQ(n.evaluate()->dataWindow(), (Box2i{0, 8, 32, 24}));  // zero where y + 0.5 <= 8
    n.set("alpha0", 0.8).set("alpha1", 0.0);
    EXPECT_EQ(n.evaluate()->dataWindow(), (Box2i{0, 0, 32, 16}));  // zero where y + 0.5 >= 16
    n.set("alpha0", 0.0);
    EXPECT_TRUE(n.evaluate()->dataWindow().empty());
    // Diagonal, to transparent at x + y = 16: the box of the clipped centres, which may take in a
    // row or column of pixels centred on the line itself (zero there).
    n.set("alpha0", 1.0).set("p0", "[0, 0]").set("p1", "[8, 8]");
    const ImagePtr out = n.evaluate();
    const Box2i nonZero = out->nonZeroBounds(), win = out->dataWindow();
    EXPECT_EQ(nonZero, (Box2i{0, 0, 15, 15}));
    EXPECT_TRUE(win.contains(nonZero));
    EXPECT_TRUE(nonZero.grown(1).contains(win)) << win.x1 << " " << win.y1;
}

TEST(Ramp, CoversTheOverscanAskedForAndTakesTheFormatInputsFrame)
{
    NodeHarness n("Ramp");
    colours(n);
    EXPECT_EQ(n.evaluate(1, 4)->dataWindow(), (Box2i{-4, -4, 36, 28}));
    n.input("format", filled(20, 10, Box2i{}, 0, 0, 0, 0));
    const ImagePtr out = n.evaluate();
    EXPECT_EQ(out->frame(), (Box2i{0, 0, 20, 10}));
    EXPECT_EQ(out->dataWindow(), out->frame());
}

TEST(Ramp, ParametersAndTheFormatChangeTheHash)
{
    NodeHarness n("Ramp");
    colours(n);
    const Hash a = n.hash();
    n.set("p1", "[0, 20]");
    const Hash b = n.hash();
    EXPECT_NE(b, a);
    n.set("color1", "[0, 0.25, 0.5]");
    EXPECT_NE(n.hash(), b);
    n.input("format", filled(20, 10, Box2i{}, 0, 0, 0, 0));
    const Hash c = n.hash();
    n.input("format", filled(20, 12, Box2i{}, 0, 0, 0, 0));
    const Hash d = n.hash();
    EXPECT_NE(d, c);
    // Only the format's frame counts: other pixels in the same frame leave the ramp as it was, so
    // a vignette over a moving camera is computed once.
    n.input("format", filled(20, 12, Box2i{2, 2, 9, 9}, 1, 0.5f, 0, 1));
    EXPECT_EQ(n.hash(), d);
}

// Keys [1, 0] and [11, 1] on alpha0: 0.5 at frame 6, at the centre of a radial ramp.
TEST(Ramp, AKeyedAlphaInterpolates)
{
    NodeHarness n("Ramp");
    colours(n).set("type", "radial").set("center", "[16.5, 12.5]").set("alpha0", R"({"keys": [[1, 0], [11, 1]]})");
    EXPECT_NEAR(n.evaluate(6)->at(16, 12, 3), 0.5, 1e-6);
}

// Linear in position between its ends, so the box filter commutes with it where no proxy pixel
// straddles an end: a vertical ramp with ends on even rows, equal up to float rounding.
TEST(Ramp, ProxyHalfIsTheFullResultBoxFiltered)
{
    NodeHarness n("Ramp");
    colours(n).set("p0", "[0, 4]").set("p1", "[0, 20]");
    const Image full = downsample(*n.evaluate(), 2);
    const ImagePtr half = n.proxy(2).evaluate();
    EXPECT_EQ(half->frame(), (Box2i{0, 0, 16, 12}));
    EXPECT_LT(compare(*half, full).maxAbs, 1e-6);
}
