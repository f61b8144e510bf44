#include "core/gaussian.h"

#include "core/parallel.h"

#include <cmath>

namespace kage {

int gaussianRadius(double sigma) { return sigma <= 0 ? 0 : int(std::ceil(4.0 * sigma)); }

std::vector<float> gaussianKernel(double sigma)
{
    const int r = gaussianRadius(sigma);
    std::vector<double> w(size_t(2 * r + 1));
    double sum = 0;
    for (int i = -r; i <= r; ++i) {
        w[size_t(i + r)] = r == 0 ? 1.0 : std::exp(-0.5 * (i * i) / (sigma * sigma));
        sum += w[size_t(i + r)];
    }
    std::vector<float> k(w.size());
    for (size_t i = 0; i < w.size(); ++i) k[i] = float(w[i] / sum);
    return k;
}

namespace {

// Separable convolution of C interleaved channels. Horizontal pass over the source rows into the
// destination's columns, then a vertical pass a whole destination row at a time, so the inner
// loop runs over contiguous floats.
template <int C>
void convolve(const float* src, Box2i s, const std::vector<float>& k, int r, float* dst, Box2i d)
{
    const size_t tmpRow = size_t(d.width()) * C;
    PixelVector tmp(tmpRow * size_t(s.height()), 0.0f);
    kage::parallelFor(s.y0, s.y1, [&](int y) {
        const float* row = src + size_t(y - s.y0) * size_t(s.width()) * C;
        float* t = tmp.data() + size_t(y - s.y0) * tmpRow;
        for (int x = d.x0; x < d.x1; ++x) {
            const int i0 = std::max(x - r, s.x0), i1 = std::min(x + r, s.x1 - 1);
            float acc[C] = {};
            for (int i = i0; i <= i1; ++i) {
                const float w = k[size_t(i - x + r)];
                const float* p = row + size_t(i - s.x0) * C;
                for (int c = 0; c < C; ++c) acc[c] += w * p[c];
            }
            float* o = t + size_t(x - d.x0) * C;
            for (int c = 0; c < C; ++c) o[c] = acc[c];
        }
    });
    kage::parallelFor(d.y0, d.y1, [&](int y) {
        float* o = dst + size_t(y - d.y0) * tmpRow;
        const int j0 = std::max(y - r, s.y0), j1 = std::min(y + r, s.y1 - 1);
        for (int j = j0; j <= j1; ++j) {
            const float w = k[size_t(j - y + r)];
            const float* t = tmp.data() + size_t(j - s.y0) * tmpRow;
            for (size_t i = 0; i < tmpRow; ++i) o[i] += w * t[i];
        }
    });
}

} // namespace

Image gaussianBlur(const Image& in, double sigma, Box2i clip)
{
    const int r = gaussianRadius(sigma);
    Box2i dst = in.dataWindow().grown(r);
    if (!clip.empty()) dst = intersect(dst, clip);
    Image out(in.frame(), dst);
    if (!dst.empty()) convolve<Image::channels>(in.data(), in.dataWindow(), gaussianKernel(sigma), r, out.data(), dst);
    return out;
}

PixelVector gaussianBlurPlane(const PixelVector& src, Box2i srcWindow, double sigma, Box2i dstWindow)
{
    PixelVector out(size_t(dstWindow.area()), 0.0f);
    if (!dstWindow.empty() && !srcWindow.empty())
        convolve<1>(src.data(), srcWindow, gaussianKernel(sigma), gaussianRadius(sigma), out.data(), dstWindow);
    return out;
}

} // namespace kage
