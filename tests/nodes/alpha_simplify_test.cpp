#include "core/gaussian.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace kage;
using namespace kage::testing;

namespace {
// A cross: its arms' ends are the detail a simplification rounds off.
Image cross()
{
    Image img = filled(80, 80, Box2i{35, 10, 45, 70}, 0.9f, 0.1f, 0.1f, 1.0f);
    for (int y = 35; y < 45; ++y)
        for (int x = 10; x < 70; ++x) {
            float* p = img.pixel(x, y);
            p[0] = 0.9f;
            p[1] = 0.1f;
            p[2] = 0.1f;
            p[3] = 1.0f;
        }
    return img;
}
} // namespace

TEST(AlphaSimplify, SigmaZeroLeavesTheAlphaExactlyAsItIs)
{
    NodeHarness n("AlphaSimplify");
    n.input("in", cross()).set("sigma", 0.0);
    EXPECT_EQ(n.hash(), n.inputHash("in"));
    EXPECT_EQ(compare(*n.evaluate(), cross()).maxAbs, 0.0);
}

TEST(AlphaSimplify, HalfLevelIsThePlainThresholdOfTheBlurredAlpha)
{
    const double sigma = 3.0;
    NodeHarness n("AlphaSimplify");
    n.input("in", cross()).set("sigma", sigma);
    const ImagePtr out = n.evaluate();
    // B computed independently with the engine's blur on the alpha.
    const Image b = gaussianBlur(cross(), sigma);
    int disagree = 0, inside = 0;
    for (int y = 0; y < 80; ++y)
        for (int x = 0; x < 80; ++x) {
            const bool plain = b.at(x, y, 3) >= 0.5f;
            const bool simplified = out->at(x, y, 3) >= 0.5f;
            inside += plain;
            disagree += plain != simplified;
        }
    EXPECT_GT(inside, 500);
    EXPECT_EQ(disagree, 0);
}

TEST(AlphaSimplify, RoundsCornersAndKeepsTheMatteInAllChannels)
{
    NodeHarness n("AlphaSimplify");
    n.input("in", cross()).set("sigma", 4.0);
    const ImagePtr out = n.evaluate();
    EXPECT_LT(out->at(10, 35, 3), 0.5f);  // the arm's outer corner is rounded off
    EXPECT_GT(out->at(40, 40, 3), 0.99f); // the centre stays
    for (int c = 0; c < 3; ++c) EXPECT_EQ(out->at(40, 40, c), out->at(40, 40, 3));
    // Anti-aliased: the edge has intermediate values.
    bool partial = false;
    for (int x = 0; x < 80; ++x) partial |= out->at(x, 40, 3) > 0.05f && out->at(x, 40, 3) < 0.95f;
    EXPECT_TRUE(partial);
}

TEST(AlphaSimplify, StaysInsideTheLayerAndFollowsTheDataWindow)
{
    NodeHarness n("AlphaSimplify");
    n.input("in", filled(200, 100, Box2i{0, 0, 10, 10}, 1, 1, 1, 1)).set("sigma", 2.0);
    const ImagePtr out = n.evaluate();
    const Box2i w = out->dataWindow();
    EXPECT_GE(w.x0, 0);
    EXPECT_GE(w.y0, 0);
    EXPECT_LE(w.x1, 10 + 9);
    EXPECT_LE(w.y1, 10 + 9);
}

TEST(AlphaSimplify, AHigherThresholdShrinksTheShape)
{
    double area[2] = {0, 0};
    const double thresholds[2] = {0.3, 0.7};
    for (int i = 0; i < 2; ++i) {
        NodeHarness n("AlphaSimplify");
        n.input("in", cross()).set("sigma", 2.0).set("threshold", thresholds[i]);
        const ImagePtr out = n.evaluate();
        for (int y = 0; y < 80; ++y)
            for (int x = 0; x < 80; ++x) area[i] += out->at(x, y, 3);
    }
    EXPECT_GT(area[0], area[1]);
}
