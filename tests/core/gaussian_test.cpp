#include "core/gaussian.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace kage;

namespace {
// The exact sampled Gaussian, normalised over its whole (untruncated) extent: what a blur must
// match within 1e-3 a pixel (shared/shadow-model.md).
double exactWeight(int offset, double sigma)
{
    double sum = 0;
    for (int i = -1000; i <= 1000; ++i) sum += std::exp(-0.5 * i * i / (sigma * sigma));
    return std::exp(-0.5 * offset * offset / (sigma * sigma)) / sum;
}
} // namespace

TEST(Gaussian, KernelIsNormalisedAndReachesFourSigma)
{
    for (double sigma : {0.5, 1.0, 2.5, 8.0}) {
        const auto k = gaussianKernel(sigma);
        EXPECT_EQ(int(k.size()), 2 * int(std::ceil(4 * sigma)) + 1);
        double sum = 0;
        for (float w : k) sum += w;
        EXPECT_NEAR(sum, 1.0, 1e-6);
    }
}

TEST(Gaussian, ImpulseResponseMatchesTheExactGaussian)
{
    for (double sigma : {1.0, 3.0, 6.0}) {
        Image img(Box2i{0, 0, 101, 101}, Box2i{50, 50, 51, 51});
        for (int c = 0; c < 4; ++c) img.pixel(50, 50)[c] = 1;
        const Image out = gaussianBlur(img, sigma);
        double worst = 0;
        for (int y = 50 - 20; y <= 50 + 20; ++y)
            for (int x = 50 - 20; x <= 50 + 20; ++x)
                worst = std::max(worst, std::abs(out.at(x, y, 3) - exactWeight(x - 50, sigma) * exactWeight(y - 50, sigma)));
        EXPECT_LT(worst, 1e-3) << "sigma " << sigma;
    }
}

TEST(Gaussian, PreservesEnergyAndGrowsTheDataWindow)
{
    Image img(Box2i{0, 0, 64, 64}, Box2i{20, 20, 30, 40});
    for (int y = 20; y < 40; ++y)
        for (int x = 20; x < 30; ++x) img.pixel(x, y)[3] = 0.5f;
    const Image out = gaussianBlur(img, 2.0);
    EXPECT_EQ(out.dataWindow(), (Box2i{12, 12, 38, 48}));
    double before = 0, after = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            before += img.at(x, y, 3);
            after += out.at(x, y, 3);
        }
    EXPECT_NEAR(after, before, 1e-3 * before);
}

TEST(Gaussian, ClipLimitsTheOutput)
{
    Image img(Box2i{0, 0, 16, 16}, Box2i{0, 0, 16, 16});
    const Image out = gaussianBlur(img, 3.0, Box2i{0, 0, 16, 16});
    EXPECT_EQ(out.dataWindow(), (Box2i{0, 0, 16, 16}));
}
