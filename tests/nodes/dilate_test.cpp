#include "mattes.h"
#include "oiio_image.h"

#include "graph/testing.h"

#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace kage;
using namespace kage::testing;

namespace {

constexpr double pi = 3.14159265358979323846;

// A disc of radius r about (cx, cy), anti-aliased, in a colour premultiplied by its coverage.
Image disc(int w, int h, double cx, double cy, double r) { return supersampledDisc(w, h, cx, cy, r, {0.8f, 0.4f, 0.2f}); }

double area(const Image& img) { return alphaSum(img); }

// A binary rectangle of alpha (and grey) 1.
Image rectangle(Box2i box) { return filled(48, 40, box, 1, 1, 1, 1); }

} // namespace

TEST(Dilate, SizeZeroPassesTheInputThrough)
{
    NodeHarness n("Dilate");
    n.input("in", disc(32, 24, 16, 12, 6)).set("size", 0.0);
    EXPECT_EQ(n.hash(), n.inputHash("in"));
    EXPECT_EQ(compare(*n.evaluate(), disc(32, 24, 16, 12, 6)).maxAbs, 0.0);
    EXPECT_EQ(n.computeCount(), 0);
}

TEST(Dilate, ADiscDilatedByDHasRadiusRPlusD)
{
    // The area of the anti-aliased result against pi (r + d)^2, within 2 pi (r + d) 0.06: the
    // radius within 0.06 pixels (the sub-pixel edge of a curve is estimated from its coverage),
    // for whole and fractional distances, growing and shrinking.
    for (const double d : {3.0, 2.5, -3.0, -4.25}) {
        NodeHarness n("Dilate");
        n.input("in", disc(48, 48, 24, 24, 10)).set("size", d);
        const double expected = pi * (10 + d) * (10 + d);
        EXPECT_NEAR(area(*n.evaluate()), expected, 2 * pi * (10 + d) * 0.06) << d;
    }
}

TEST(Dilate, TheColourGoesWithTheMatte)
{
    NodeHarness n("Dilate");
    n.input("in", disc(48, 48, 24, 24, 10)).set("size", 3.0);
    const ImagePtr out = n.evaluate();
    // A pixel the dilation reached: the edge's colour at its coverage, premultiplied.
    const float a = out->at(24, 35, 3);
    EXPECT_EQ(a, 1.0f);
    EXPECT_NEAR(out->at(24, 35, 0), 0.8f, 1e-6);
    EXPECT_NEAR(out->at(24, 35, 2), 0.2f, 1e-6);
    // With channels alpha, RGB stays as it was.
    n.set("channels", "alpha");
    const ImagePtr alphaOnly = n.evaluate();
    EXPECT_EQ(alphaOnly->at(24, 35, 0), 0.0f);
    EXPECT_EQ(alphaOnly->at(24, 35, 3), 1.0f);
}

TEST(Dilate, TheDataWindowGrowsByTheDistanceOrKeeps)
{
    NodeHarness n("Dilate");
    n.input("in", rectangle({16, 12, 32, 28})).set("size", 3.5);
    EXPECT_EQ(n.evaluate()->dataWindow(), (Box2i{12, 8, 36, 32}));
    n.set("size", -2.0);
    EXPECT_EQ(n.evaluate()->dataWindow(), (Box2i{16, 12, 32, 28}));
}

TEST(Dilate, ErodingARectangleIsOpenImageIOsBoxErode)
{
    // The inner parallel set of a rectangle is a rectangle: the Euclidean and the box erode agree.
    const Image in = rectangle({10, 8, 36, 30});
    NodeHarness n("Dilate");
    n.input("in", in).set("size", -2.0);
    const OIIO::ImageBuf expected = OIIO::ImageBufAlgo::erode(toImageBuf(in.windowed(in.frame())), 5, 5);
    EXPECT_LT(compare(*n.evaluate(), fromImageBuf(expected)).maxAbs, 1e-6);
}

TEST(Dilate, DilatingARectangleRoundsItsCorners)
{
    // Along the sides the box dilate (OpenImageIO's) and the Euclidean one agree; at the corners
    // the Euclidean one is a quarter disc: exact distances from the corner.
    const Box2i box{16, 12, 32, 28};
    const Image in = rectangle(box);
    NodeHarness n("Dilate");
    n.input("in", in).set("size", 4.0);
    const ImagePtr out = n.evaluate();
    const Image boxed = fromImageBuf(OIIO::ImageBufAlgo::dilate(toImageBuf(in.windowed(in.frame())), 9, 9));
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 48; ++x) {
            const double dx = x < box.x0 ? box.x0 - (x + 0.5) : x >= box.x1 ? x + 0.5 - box.x1 : 0;
            const double dy = y < box.y0 ? box.y0 - (y + 0.5) : y >= box.y1 ? y + 0.5 - box.y1 : 0;
            if (dx == 0 || dy == 0) {
                ASSERT_EQ(out->at(x, y, 3), boxed.at(x, y, 3)) << x << ", " << y;
            } else {
                ASSERT_NEAR(out->at(x, y, 3), std::clamp(4.5 - std::hypot(dx, dy), 0.0, 1.0), 1e-6) << x << ", " << y;
            }
        }
    EXPECT_EQ(boxed.at(12, 8, 3), 1.0f);  // the box's corner, which the disc does not reach
    EXPECT_EQ(out->at(12, 8, 3), 0.0f);
}

TEST(Dilate, TheHashFollowsTheSizeChannelsAndInput)
{
    NodeHarness n("Dilate");
    n.input("in", disc(32, 24, 16, 12, 6)).set("size", 2.0);
    const Hash h = n.hash();
    n.set("size", 2.5);
    EXPECT_NE(n.hash(), h);
    n.set("size", 2.0).set("channels", "alpha");
    EXPECT_NE(n.hash(), h);
    n.set("channels", "rgba");
    EXPECT_EQ(n.hash(), h);
    n.input("in", disc(32, 24, 16, 12, 5));
    EXPECT_NE(n.hash(), h);
}

TEST(Dilate, SizeIsKeyedAndInPixels)
{
    NodeHarness n("Dilate");
    n.input("in", disc(48, 48, 24, 24, 10)).set("size", R"({"keys": [[1, 0], [11, 4]]})");
    NodeHarness two("Dilate");
    two.input("in", disc(48, 48, 24, 24, 10)).set("size", 2.0);
    EXPECT_EQ(compare(*n.evaluate(6), *two.evaluate()).maxAbs, 0.0);
    // Half resolution: the full result box-filtered. The proxy's input is the box-filtered matte,
    // whose edge is twice as soft, so its 0.5 level is placed less exactly: an edge pixel within
    // 0.35, the area within 4% (0.15 proxy pixels on the radius).
    const ImagePtr full = two.evaluate();
    const ImagePtr half = two.proxy(2).evaluate();
    const Image expected = downsample(*full, 2);
    EXPECT_LT(compare(*half, expected).maxAbs, 0.35);
    EXPECT_NEAR(area(*half), area(expected), 0.04 * area(expected));
}

TEST(Dilate, OddInputDoesNotBreakIt)
{
    NodeHarness n("Dilate");
    n.input("in", Image(Box2i{0, 0, 16, 16}, Box2i{})).set("size", 3.0);
    EXPECT_TRUE(n.evaluate()->dataWindow().empty());
    Image nan = rectangle({4, 4, 12, 12});
    nan.pixel(6, 6)[3] = NAN;
    NodeHarness m("Dilate");
    m.input("in", nan).set("size", -1.0);
    EXPECT_EQ(m.evaluate()->at(7, 6, 3), 0.0f);  // the NaN is a hole, which the erosion grows
}
