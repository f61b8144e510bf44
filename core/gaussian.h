#pragma once
// Sampled, normalised Gaussian filtering, truncated no closer than 4 sigma (shared/shadow-model.md,
// "Simplification and blur"). Pixels outside the input's data window count as zero, so the result's
// data window is the input's grown by the kernel radius.
#include "core/image.h"

#include <vector>

namespace kage {

int gaussianRadius(double sigma);
// Weights for offsets -radius .. radius, summing to 1.
std::vector<float> gaussianKernel(double sigma);

// How the blur is computed: Auto takes the sampled kernel below sigma 4 and from there the
// recursive filter (Deriche's, fourth order: a constant cost per pixel at any sigma); both are
// within 1e-3 a pixel of the exact sampled Gaussian (tests/core/gaussian_test.cpp).
enum class GaussianMethod { Auto, Sampled, Recursive };

// Blurs all four channels of `in`. The output covers in.dataWindow() grown by the radius,
// intersected with `clip` when clip is not empty.
Image gaussianBlur(const Image& in, double sigma, Box2i clip = {}, GaussianMethod method = GaussianMethod::Auto);

// One channel: `src` holds srcWindow's pixels row by row; returns dstWindow's pixels. Pixels
// outside srcWindow count as zero.
PixelVector gaussianBlurPlane(const PixelVector& src, Box2i srcWindow, double sigma, Box2i dstWindow);

} // namespace kage
