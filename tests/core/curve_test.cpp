#include "core/curve.h"

#include <gtest/gtest.h>

using namespace kage;

TEST(Curve, HoldsBeforeTheFirstAndAfterTheLastKey)
{
    const std::vector<Key> k{{10, 1, Interp::Linear}, {20, 3, Interp::Linear}};
    EXPECT_EQ(evaluateCurve(k, 0), 1);
    EXPECT_EQ(evaluateCurve(k, 10), 1);
    EXPECT_EQ(evaluateCurve(k, 20), 3);
    EXPECT_EQ(evaluateCurve(k, 99), 3);
}

TEST(Curve, TheKeysInterpolationGovernsTheSegmentAfterIt)
{
    const std::vector<Key> k{{0, 0, Interp::Constant}, {10, 10, Interp::Linear}, {20, 0, Interp::Smooth}, {30, 10, Interp::Linear}};
    EXPECT_EQ(evaluateCurve(k, 5), 0);          // constant holds
    EXPECT_DOUBLE_EQ(evaluateCurve(k, 15), 5);  // linear
    // smooth: 3s^2 - 2s^3 at s = 0.25 is 0.15625, from 0 toward 10
    EXPECT_DOUBLE_EQ(evaluateCurve(k, 22.5), 10 * 0.15625);
}

TEST(Curve, SplineIsCatmullRomWithOneSidedEnds)
{
    const std::vector<Key> k{{0, 0, Interp::Spline}, {10, 10, Interp::Spline}, {20, 0, Interp::Spline}};
    // At the middle key the tangent is (0 - 0) / 20 = 0, at the first key (10 - 0) / 10 = 1.
    // Hermite on [0, 10] at s = 0.5: h00 0.5, h10 0.125, h01 0.5, h11 -0.125, h = 10.
    EXPECT_DOUBLE_EQ(evaluateCurve(k, 5), 0.5 * 0 + 0.125 * 10 * 1 + 0.5 * 10 + -0.125 * 10 * 0);
    EXPECT_DOUBLE_EQ(evaluateCurve(k, 10), 10);
    // The curve is symmetric about the middle key.
    EXPECT_DOUBLE_EQ(evaluateCurve(k, 7), evaluateCurve(k, 13));
}

TEST(Curve, SplineTangentUsesNeighboursWhateverTheirInterpolation)
{
    const std::vector<Key> a{{0, 0, Interp::Constant}, {10, 10, Interp::Spline}, {20, 30, Interp::Linear}};
    const std::vector<Key> b{{0, 0, Interp::Linear}, {10, 10, Interp::Spline}, {20, 30, Interp::Constant}};
    EXPECT_DOUBLE_EQ(evaluateCurve(a, 15), evaluateCurve(b, 15));
}

TEST(Curve, ParsesInterpolationNames)
{
    Interp i;
    EXPECT_TRUE(parseInterp("smooth", i));
    EXPECT_EQ(i, Interp::Smooth);
    EXPECT_FALSE(parseInterp("bezier", i));
}
