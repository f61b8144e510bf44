#include "core/gaussian.h"

#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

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

// Deriche's recursive Gaussian (R. Deriche, "Recursively implementing the Gaussian and its
// derivatives", INRIA RR-1893, 1993), fourth order: for m >= 0 the kernel is
//   h(m) = [a0 cos(w0 t) + a1 sin(w0 t)] exp(-b0 t) + [c0 cos(w1 t) + c1 sin(w1 t)] exp(-b1 t),  t = m / sigma,
// which is Re(sum_j alpha_j z_j^m) with alpha_0 = a0 - i a1, z_0 = exp((-b0 + i w0) / sigma) (and the
// same with c, b1, w1), normalised so that the h(|m|) sum to 1. Each term is a first-order complex
// recursion, run forward (m >= 0) and backward (m >= 1) along a line, so a pixel costs the same at
// every sigma. Written here because no Debian library offers it on our float RGBA windows
// (OpenImageIO's convolve takes an explicit kernel).
struct Recursive {
    std::complex<double> alpha[2], z[2];
    explicit Recursive(double sigma)
    {
        alpha[0] = {1.680, -3.735};
        z[0] = std::exp(std::complex<double>(-1.783, 0.6318) / sigma);
        alpha[1] = {-0.6803, 0.2598};
        z[1] = std::exp(std::complex<double>(-1.723, 1.997) / sigma);
        // The sum over all m of h(|m|) is Re sum_j (2 alpha_j / (1 - z_j) - alpha_j).
        double sum = 0;
        for (int j = 0; j < 2; ++j) sum += (2.0 * alpha[j] / (1.0 - z[j]) - alpha[j]).real();
        for (auto& a : alpha) a /= sum;
    }
};

// The recursion over n samples of `lanes` interleaved values (a pixel's channels, or the channels
// of a block of columns): out[i] = sum_m h(|m|) in[i + m], the input zero outside [0, n). Sample i starts at
// in + i * inStep and out + i * outStep. The complex products are written out in real arithmetic
// (std::complex's NaN-checking product costs twice as much), with the state in double so that
// the poles near 1 of a large sigma lose nothing. `state` holds 4 lanes doubles.
void recursiveLines(const Recursive& g, const float* in, size_t inStep, int n, float* out, size_t outStep, int lanes, double* state)
{
    const double a0r = g.alpha[0].real(), a0i = g.alpha[0].imag(), a1r = g.alpha[1].real(), a1i = g.alpha[1].imag();
    const double z0r = g.z[0].real(), z0i = g.z[0].imag(), z1r = g.z[1].real(), z1i = g.z[1].imag();
    double* r0 = state;
    double* i0 = state + lanes;
    double* r1 = state + 2 * lanes;
    double* i1 = state + 3 * lanes;
    std::fill_n(state, 4 * lanes, 0.0);
    for (int k = 0; k < n; ++k) {
        const float* x = in + size_t(k) * inStep;
        float* o = out + size_t(k) * outStep;
        for (int c = 0; c < lanes; ++c) {
            // s = alpha x + z s
            const double v = x[c];
            const double n0r = a0r * v + z0r * r0[c] - z0i * i0[c], n0i = a0i * v + z0r * i0[c] + z0i * r0[c];
            const double n1r = a1r * v + z1r * r1[c] - z1i * i1[c], n1i = a1i * v + z1r * i1[c] + z1i * r1[c];
            r0[c] = n0r, i0[c] = n0i, r1[c] = n1r, i1[c] = n1i;
            o[c] = float(n0r + n1r);
        }
    }
    std::fill_n(state, 4 * lanes, 0.0);
    for (int k = n - 1; k >= 0; --k) {
        const float* x = in + size_t(k) * inStep;
        float* o = out + size_t(k) * outStep;
        for (int c = 0; c < lanes; ++c) {
            o[c] += float(r0[c] + r1[c]);
            // t = z (alpha x + t)
            const double v = x[c];
            const double u0r = a0r * v + r0[c], u0i = a0i * v + i0[c], u1r = a1r * v + r1[c], u1i = a1i * v + i1[c];
            r0[c] = z0r * u0r - z0i * u0i, i0[c] = z0r * u0i + z0i * u0r;
            r1[c] = z1r * u1r - z1i * u1i, i1[c] = z1r * u1i + z1i * u1r;
        }
    }
}

// The same separable blur as convolve(), recursively: each line runs over the union of the
// source's and the destination's extent (zeros where the source has none) and the destination's
// part is kept. Groups of rows in parallel for the horizontal pass; for the vertical one, blocks
// of columns in parallel, each run down the rows together so that every step reads contiguous
// floats.
template <int C>
void convolveRecursive(const float* src, Box2i s, double sigma, float* dst, Box2i d)
{
    const Recursive g(sigma);
    const int lx0 = std::min(s.x0, d.x0), lx1 = std::max(s.x1, d.x1), ly0 = std::min(s.y0, d.y0), ly1 = std::max(s.y1, d.y1);
    const size_t tmpRow = size_t(d.width()) * C;
    PixelVector tmp(tmpRow * size_t(ly1 - ly0), 0.0f);  // rows ly0 .. ly1, the destination's columns
    // Horizontally, eight rows at a time interleaved into one line, so that the recursion has
    // independent lanes to overlap instead of one chain of dependent steps.
    constexpr int rowsTogether = 8;
    const int groups = (s.height() + rowsTogether - 1) / rowsTogether;
    const int lineLength = lx1 - lx0;
    kage::parallelFor(0, groups, [&](int grp) {
        const int y0 = s.y0 + grp * rowsTogether, rows = std::min(rowsTogether, s.y1 - y0), lanes = rows * C;
        std::vector<float> line(size_t(lineLength) * size_t(lanes), 0.0f), out(line.size());
        for (int r = 0; r < rows; ++r) {
            const float* row = src + size_t(y0 + r - s.y0) * size_t(s.width()) * C;
            for (int x = s.x0; x < s.x1; ++x)
                std::copy_n(row + size_t(x - s.x0) * C, C, line.data() + size_t(x - lx0) * size_t(lanes) + size_t(r) * C);
        }
        std::vector<double> state(4 * size_t(lanes));
        recursiveLines(g, line.data(), size_t(lanes), lineLength, out.data(), size_t(lanes), lanes, state.data());
        for (int r = 0; r < rows; ++r) {
            float* t = tmp.data() + size_t(y0 + r - ly0) * tmpRow;
            for (int x = d.x0; x < d.x1; ++x)
                std::copy_n(out.data() + size_t(x - lx0) * size_t(lanes) + size_t(r) * C, C, t + size_t(x - d.x0) * C);
        }
    });
    constexpr int block = 64;  // columns a task runs down together
    const int blocks = (d.width() + block - 1) / block;
    kage::parallelFor(0, blocks, [&](int b) {
        const int x0 = b * block, lanes = (std::min(d.width(), x0 + block) - x0) * C;
        std::vector<float> out(size_t(ly1 - ly0) * size_t(lanes));
        std::vector<double> state(4 * size_t(lanes));
        recursiveLines(g, tmp.data() + size_t(x0) * C, tmpRow, ly1 - ly0, out.data(), size_t(lanes), lanes, state.data());
        for (int y = d.y0; y < d.y1; ++y)
            std::copy_n(out.data() + size_t(y - ly0) * size_t(lanes), lanes, dst + size_t(y - d.y0) * tmpRow + size_t(x0) * C);
    });
}

// Below this sigma the sampled kernel is both faster (fewer taps than the recursion's
// multiplications) and exact; from it on the recursion's cost no longer grows with sigma
// (`kage_bench --benchmark_filter=blur_cost` shows both side by side).
constexpr double recursiveFromSigma = 4;

template <int C>
void blur(const float* src, Box2i s, double sigma, float* dst, Box2i d, GaussianMethod method)
{
    if (method == GaussianMethod::Auto) method = sigma >= recursiveFromSigma ? GaussianMethod::Recursive : GaussianMethod::Sampled;
    if (method == GaussianMethod::Recursive) convolveRecursive<C>(src, s, sigma, dst, d);
    else convolve<C>(src, s, gaussianKernel(sigma), gaussianRadius(sigma), dst, d);
}

} // namespace

Image gaussianBlur(const Image& in, double sigma, Box2i clip, GaussianMethod method)
{
    const int r = gaussianRadius(sigma);
    Box2i dst = in.dataWindow().grown(r);
    if (!clip.empty()) dst = intersect(dst, clip);
    Image out(in.frame(), dst);
    if (!dst.empty()) blur<Image::channels>(in.data(), in.dataWindow(), sigma, out.data(), dst, method);
    return out;
}

PixelVector gaussianBlurPlane(const PixelVector& src, Box2i srcWindow, double sigma, Box2i dstWindow)
{
    PixelVector out(size_t(dstWindow.area()), 0.0f);
    if (!dstWindow.empty() && !srcWindow.empty()) blur<1>(src.data(), srcWindow, sigma, out.data(), dstWindow, GaussianMethod::Auto);
    return out;
}

} // namespace kage
