// BoundaryLine (the paper's boundary emphasis): the ring a disc's line makes has the area and
// width the placement gives, contact and far split the line in two, the colour goes over the
// shadow, pass-through at width 0, regions, keys, proxies and hashes.
#include "mattes.h"

#include "graph/testing.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace kage;
using namespace kage::testing;

namespace {

constexpr double pi = 3.14159265358979323846;

// A grey disc of radius r about (cx, cy), anti-aliased.
Image disc(int w, int h, double cx, double cy, double r) { return supersampledDisc(w, h, cx, cy, r, {0.3f, 0.3f, 0.3f}); }

double area(const Image& img) { return alphaSum(img); }

} // namespace

TEST(BoundaryLine, WidthZeroPassesTheShadowThrough)
{
    NodeHarness n("BoundaryLine");
    n.input("in", disc(64, 48, 32, 24, 12)).set("width", 0.0);
    EXPECT_EQ(n.hash(), n.inputHash("in"));
    EXPECT_EQ(compare(*n.evaluate(), disc(64, 48, 32, 24, 12)).maxAbs, 0.0);
    n.set("width", 3.0).set("strength", 0.0);
    EXPECT_EQ(n.hash(), n.inputHash("in"));
    EXPECT_EQ(n.computeCount(), 0);
    n.set("line_only", "true");  // the line alone, of which there is none
    EXPECT_TRUE(n.evaluate()->dataWindow().empty());
}

TEST(BoundaryLine, ADiscsRingHasTheAreaOfItsPlacement)
{
    // Radius 20, width 4: inside pi (r^2 - (r - w)^2), centred 2 pi r w, outside pi ((r + w)^2 - r^2),
    // each within 2 pi r 0.1: the ring's boundaries within 0.1 pixel, the sub-pixel accuracy of the
    // edge distances (a boundary away from the edge itself comes out up to 0.05 pixel inward).
    const double r = 20, w = 4;
    const std::map<std::string, double> expected = {
        {"inside", pi * (r * r - (r - w) * (r - w))}, {"centered", 2 * pi * r * w}, {"outside", pi * ((r + w) * (r + w) - r * r)}};
    for (const auto& [placement, a] : expected) {
        NodeHarness n("BoundaryLine");
        n.input("in", disc(80, 80, 40.3, 39.6, r)).set("width", w).set("placement", placement).set("line_only", "true");
        const ImagePtr line = n.evaluate();
        EXPECT_NEAR(area(*line), a, 2 * pi * r * 0.1) << placement;
        // Across the ring along a row through the centre: full coverage within the band's
        // interior, none a pixel outside it.
        const double lo = placement == "inside" ? r - w : placement == "centered" ? r - w / 2 : r;
        const int y = 39;  // centre row: pixel centre 39.5, 0.1 from the disc's centre
        for (int x = 0; x < 80; ++x) {
            const double d = std::abs(x + 0.5 - 40.3);  // distance from the centre along the row
            if (d > lo + 0.7 && d < lo + w - 0.7) {
                EXPECT_NEAR(line->at(x, y, 3), 1.0, 1e-3) << placement << " x " << x;
            }
            if (d < lo - 1.2 || d > lo + w + 1.2) {
                EXPECT_EQ(line->at(x, y, 3), 0.0f) << placement << " x " << x;
            }
        }
    }
}

TEST(BoundaryLine, TheLineGoesOverTheShadowInItsColour)
{
    NodeHarness n("BoundaryLine");
    const Image shadow = disc(64, 64, 32, 32, 16);
    n.input("in", shadow).set("width", 3.0).set("color", "[1, 0.5, 0]").set("strength", 0.5);
    const ImagePtr out = n.evaluate();
    // 1.5 pixels inside the edge on the row through the centre: the line's full coverage at half
    // strength over the opaque shadow.
    const float* p = out->pixel(32 + 14, 31);
    EXPECT_NEAR(p[3], 1.0, 1e-6);
    EXPECT_NEAR(p[0], 0.5 * 1 + 0.5 * 0.3, 1e-5);
    EXPECT_NEAR(p[1], 0.5 * 0.5 + 0.5 * 0.3, 1e-5);
    EXPECT_NEAR(p[2], 0.5 * 0 + 0.5 * 0.3, 1e-5);
    // The middle of the disc and the outside are the shadow's.
    EXPECT_EQ(out->at(32, 32, 0), shadow.at(32, 32, 0));
    EXPECT_EQ(out->at(2, 2, 3), 0.0f);
    EXPECT_EQ(out->dataWindow(), shadow.dataWindow());  // inside the edge: no wider
    n.set("placement", "outside");
    EXPECT_EQ(n.evaluate()->dataWindow(), shadow.dataWindow().grown(3));
}

TEST(BoundaryLine, ContactAndFarSplitTheLine)
{
    // A disc shadow, the character a bar standing on its right: the contact is the part of the
    // line within contact_distance of the bar, the far side the rest; together the whole line.
    const Image shadow = disc(80, 64, 30, 32, 14);
    const Image character = filled(80, 64, Box2i{42, 4, 50, 34}, 1, 1, 1, 1);
    NodeHarness all("BoundaryLine"), contact("BoundaryLine"), far("BoundaryLine");
    for (NodeHarness* n : {&all, &contact, &far}) n->input("in", shadow).input("character", character).set("width", 3.0).set("line_only", "true");
    contact.set("where", "contact").set("contact_distance", 6.0);
    far.set("where", "far").set("contact_distance", 6.0);
    const ImagePtr a = all.evaluate(), c = contact.evaluate(), f = far.evaluate();
    double sumAll = 0, sumC = 0, sumF = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 80; ++x) {
            EXPECT_NEAR(c->at(x, y, 3) + f->at(x, y, 3), a->at(x, y, 3), 1e-6) << x << ", " << y;
            sumAll += a->at(x, y, 3), sumC += c->at(x, y, 3), sumF += f->at(x, y, 3);
            // The contact lies within 6 pixels (and the half-pixel seam) of the bar.
            const double dx = std::max({42.0 - (x + 0.5), 0.0, x + 0.5 - 50}), dy = std::max({4.0 - (y + 0.5), 0.0, y + 0.5 - 34});
            if (std::hypot(dx, dy) > 7.5) {
                EXPECT_EQ(c->at(x, y, 3), 0.0f) << x << ", " << y;
            }
        }
    EXPECT_GT(sumC, 0.05 * sumAll);
    EXPECT_GT(sumF, 0.5 * sumAll);
    NodeHarness alone("BoundaryLine");
    alone.input("in", shadow).set("width", 3.0).set("where", "contact");
    EXPECT_THROW(alone.evaluate(), Error);  // contact needs the character
}

TEST(BoundaryLine, WidthIsKeyedAndInPixels)
{
    NodeHarness keyed("BoundaryLine"), two("BoundaryLine");
    keyed.input("in", disc(64, 64, 32, 32, 16)).set("width", R"({"keys": [[1, 0], [11, 4]]})").set("line_only", "true");
    two.input("in", disc(64, 64, 32, 32, 16)).set("width", 2.0).set("line_only", "true");
    EXPECT_EQ(compare(*keyed.evaluate(6), *two.evaluate()).maxAbs, 0.0);
    // At half resolution the line is half as wide: a quarter of the area, and the full line
    // box-filtered to within the edge's placement on a softer matte.
    const ImagePtr full = two.evaluate();
    const ImagePtr half = two.proxy(2).evaluate();
    EXPECT_NEAR(area(*half), area(*full) / 4, 0.05 * area(*full) / 4);
    EXPECT_LT(compare(*half, downsample(*full, 2)).maxAbs, 0.35);
}

TEST(BoundaryLine, TheHashFollowsEveryParameterAndInput)
{
    NodeHarness n("BoundaryLine");
    n.input("in", disc(48, 48, 24, 24, 10)).input("character", filled(48, 48, Box2i{30, 0, 40, 24}, 1, 1, 1, 1)).set("width", 2.0);
    Hash h = n.hash();
    for (const auto& [param, value] : std::vector<std::pair<std::string, std::string>>{
             {"width", "3"}, {"strength", "0.7"}, {"color", "[0.2, 0, 0]"}, {"placement", "centered"}, {"where", "far"}, {"contact_distance", "5"}, {"line_only", "true"}}) {
        n.set(param, value);
        EXPECT_NE(n.hash(), h) << param;
        h = n.hash();
    }
    n.input("in", disc(48, 48, 24, 24, 11));
    EXPECT_NE(n.hash(), h);
}
