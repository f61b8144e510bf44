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

// Every sigma, by either method, within 1e-3 a pixel of the exact (untruncated, normalised)
// sampled Gaussian, on an opaque box: its edges and corners take every part of the kernel, the
// tails included.
TEST(Gaussian, EverySigmaIsWithinTheModelsAccuracyOnABox)
{
    for (double sigma : {0.7, 2.0, 3.9, 4.0, 6.0, 10.0, 17.0, 32.0, 64.0}) {
        const int n = 64 + 2 * int(std::ceil(4 * sigma)), b0 = n / 2 - 32, b1 = n / 2 + 32;
        Image img(Box2i{0, 0, n, n}, Box2i{b0, b0, b1, b1});
        for (int y = b0; y < b1; ++y)
            for (int x = b0; x < b1; ++x)
                for (int c = 0; c < 4; ++c) img.pixel(x, y)[c] = 1.0f;
        // The exact blur of a box is separable: a product of two 1D profiles.
        std::vector<double> w, profile;
        for (int k = 0; k < n; ++k) w.push_back(exactWeight(k, sigma));
        for (int x = 0; x < n; ++x) {
            double v = 0;
            for (int i = b0; i < b1; ++i) v += w[size_t(std::abs(x - i))];
            profile.push_back(v);
        }
        for (GaussianMethod m : {GaussianMethod::Auto, GaussianMethod::Sampled, GaussianMethod::Recursive}) {
            if (m == GaussianMethod::Recursive && sigma < 2) continue;  // held to it from sigma 2 (Auto uses it from 4)
            const Image out = gaussianBlur(img, sigma, {}, m);
            double worst = 0;
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x)
                    for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(out.at(x, y, c) - profile[size_t(x)] * profile[size_t(y)]));
            EXPECT_LT(worst, 1e-3) << "sigma " << sigma << ", method " << int(m);
        }
    }
}

// A line one pixel wide: the kernel's peak, where a recursive fit is least accurate.
TEST(Gaussian, AThinLineKeepsItsProfile)
{
    for (double sigma : {4.0, 8.0, 40.0}) {
        const int n = 8 + 2 * int(std::ceil(4 * sigma));
        Image img(Box2i{0, 0, n, 8}, Box2i{n / 2, 0, n / 2 + 1, 8});
        for (int y = 0; y < 8; ++y) img.pixel(n / 2, y)[3] = 1.0f;
        const Image out = gaussianBlur(img, sigma, Box2i{0, 0, n, 8}, GaussianMethod::Recursive);
        double across = 0;  // the line is 8 rows tall, blurred vertically too
        for (int j = 0; j < 8; ++j) across += exactWeight(4 - j, sigma);
        double worst = 0;
        for (int x = 0; x < n; ++x) worst = std::max(worst, std::abs(out.at(x, 4, 3) - exactWeight(x - n / 2, sigma) * across));
        EXPECT_LT(worst, 1e-4) << "sigma " << sigma;
    }
}
