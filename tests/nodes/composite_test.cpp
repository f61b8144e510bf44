#include "graph/testing.h"

#include <gtest/gtest.h>

using namespace kage;
using namespace kage::testing;

namespace {
const Image fg = filled(20, 10, Box2i{2, 2, 6, 6}, 0.4f, 0.2f, 0.0f, 0.5f);
const Image bg = filled(20, 10, Box2i{4, 0, 20, 10}, 0.1f, 0.3f, 0.5f, 1.0f);

std::array<float, 4> composite(const std::string& op, int x, int y)
{
    NodeHarness n("Composite");
    n.input("A", fg).input("B", bg).set("operation", op);
    const ImagePtr out = n.evaluate();
    return {out->at(x, y, 0), out->at(x, y, 1), out->at(x, y, 2), out->at(x, y, 3)};
}
} // namespace

TEST(Composite, OverIsAPlusBTimesOneMinusAlphaA)
{
    const auto p = composite("over", 5, 5);  // both present
    EXPECT_FLOAT_EQ(p[0], 0.4f + 0.1f * 0.5f);
    EXPECT_FLOAT_EQ(p[2], 0.0f + 0.5f * 0.5f);
    EXPECT_FLOAT_EQ(p[3], 1.0f);
    const auto a = composite("over", 2, 2);  // A only
    EXPECT_FLOAT_EQ(a[0], 0.4f);
    EXPECT_FLOAT_EQ(a[3], 0.5f);
}

TEST(Composite, UnderPlusScreenMultiply)
{
    auto p = composite("under", 5, 5);
    EXPECT_FLOAT_EQ(p[0], 0.1f);  // B is opaque: A does not show
    p = composite("plus", 5, 5);
    EXPECT_FLOAT_EQ(p[1], 0.5f);
    EXPECT_FLOAT_EQ(p[3], 1.5f);
    p = composite("screen", 5, 5);
    EXPECT_FLOAT_EQ(p[0], 0.4f + 0.1f - 0.04f);
    p = composite("multiply", 5, 5);
    // W3C multiply with source-over: A B + A (1 - b) + B (1 - a)
    EXPECT_FLOAT_EQ(p[0], 0.4f * 0.1f + 0.4f * 0.0f + 0.1f * 0.5f);
    EXPECT_FLOAT_EQ(p[3], 1.0f);
    // Where A is transparent, multiply keeps B.
    p = composite("multiply", 10, 5);
    EXPECT_FLOAT_EQ(p[0], 0.1f);
}

TEST(Composite, TheDataWindowIsTheUnion)
{
    NodeHarness n("Composite");
    n.input("A", fg).input("B", bg);
    EXPECT_EQ(n.evaluate()->dataWindow(), (Box2i{2, 0, 20, 10}));
}

TEST(Composite, WithoutAItPassesBThrough)
{
    NodeHarness n("Composite");
    n.input("B", bg);
    EXPECT_EQ(n.hash(), n.inputHash("B"));
    EXPECT_EQ(compare(*n.evaluate(), bg).maxAbs, 0.0);
}

TEST(Composite, OverATransparentImageChangesNothing)
{
    NodeHarness n("Composite");
    n.input("A", Image(Box2i{0, 0, 20, 10}, Box2i{})).input("B", bg);
    EXPECT_EQ(compare(*n.evaluate(), bg).maxAbs, 0.0);
}
