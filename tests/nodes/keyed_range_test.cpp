// Keyed parameters as nodes see them: every key is checked against the parameter's range as it
// loads, but a Catmull-Rom spline between keys can overshoot them. What a node reads through its
// Context is held to the range, so a keyed opacity never exceeds 1 and a keyed sigma is never
// negative, and where the keys interpolate (linear, smooth) the value is what the curve says.
#include "graph/testing.h"

#include <gtest/gtest.h>

using namespace kage;
using namespace kage::testing;

namespace {

const Image grey = filled(4, 4, Box2i{0, 0, 4, 4}, 0.5f, 0.5f, 0.5f, 1.0f);

} // namespace

// Keys 0, 0, 1 a frame apart, half a frame off the render's whole frames: the spline through them
// dips below 0 after the first key and rises above 1 before the last.
TEST(KeyedRange, ASplineThatOvershootsIsHeldToTheParameterRange)
{
    NodeHarness tint("Tint");
    tint.input("in", grey).set("opacity", R"({"keys": [[0.5, 1, "spline"], [1.5, 1, "spline"], [2.5, 0, "spline"], [3.5, 0]]})");
    // Unclamped, the curve would be 1.0625 at frame 1 and -0.0625 at frame 3.
    const ImagePtr at1 = tint.evaluate(1);
    EXPECT_EQ(at1->at(0, 0, 3), 1.0f);
    EXPECT_EQ(at1->at(0, 0, 0), 0.5f);
    const ImagePtr at3 = tint.evaluate(3);
    EXPECT_TRUE(at3->dataWindow().empty() || at3->at(0, 0, 3) == 0.0f);
    // In between it follows the curve.
    const ImagePtr at2 = tint.evaluate(2);
    EXPECT_NEAR(at2->at(0, 0, 3), 0.5, 1e-6);
}

TEST(KeyedRange, KeysOnTheRangeItselfInterpolateUnchanged)
{
    NodeHarness tint("Tint");
    tint.input("in", grey).set("opacity", R"({"keys": [[1, 0], [5, 1, "linear"]]})");
    EXPECT_NEAR(tint.evaluate(2)->at(0, 0, 3), 0.25, 1e-6);
    EXPECT_NEAR(tint.evaluate(4)->at(0, 0, 3), 0.75, 1e-6);
    EXPECT_EQ(tint.evaluate(9)->at(0, 0, 3), 1.0f);
}
