// Filtered resampling (resample.h): separable, in the manner of OpenImageIO's resize and Gaffer's
// Resample (a row pass into an intermediate of the output's width, then a column pass; through a
// scale and a move, the columns first), and through an affine map, pixel by pixel.
#include "nodes/resample.h"

#include "core/parallel.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <numbers>

namespace kage {
namespace {

// A coordinate as an int, held inside Box2i::everything so that nothing after it overflows.
int toInt(double v)
{
    constexpr double far = double(Box2i::everything().x1);
    return std::isnan(v) ? 0 : int(std::clamp(v, -far, far));
}

double sinc(double x)
{
    if (x == 0) return 1;
    const double px = std::numbers::pi * x;
    return std::sin(px) / px;
}

// Where the output pixel's centre comes from in the input, and the filter's reach there in
// input pixels (widened when shrinking).
double source(const AxisMap& m, double i) { return (i + 0.5 - m.offset) / m.scale; }
double kernelScale(const AxisMap& m) { return std::min(1.0, m.scale); }
double reach(Filter f, const AxisMap& m) { return filterRadius(f) / kernelScale(m); }

// The input pixels output pixels [i0, i1) can read along one axis (untrimmed: a superset of
// their taps).
std::pair<int, int> inputSpan(Filter f, const AxisMap& m, int i0, int i1)
{
    if (i0 >= i1) return {0, 0};
    const double u0 = source(m, i0), u1 = source(m, i1 - 1);
    if (f == Filter::Impulse) return {toInt(std::floor(u0)), toInt(std::floor(u1)) + 1};
    const double r = reach(f, m);
    return {toInt(std::ceil(u0 - r - 0.5)), toInt(std::floor(u1 + r - 0.5)) + 1};
}

// The output pixels along one axis whose taps reach input pixels [a0, a1): a bound from the
// geometry, then trimmed at each end by the taps themselves.
std::pair<int, int> outputSpan(Filter f, const AxisMap& m, int a0, int a1)
{
    if (a0 >= a1) return {0, 0};
    const double r = reach(f, m) + 1;
    int lo = toInt(std::floor(m.offset + m.scale * (a0 - r) - 0.5)) - 1;
    int hi = toInt(std::ceil(m.offset + m.scale * (a1 + r) - 0.5)) + 1;
    const auto touches = [&](int i) {
        const Taps t = taps(f, m, i);
        return !t.weights.empty() && t.first < a1 && t.end() > a0;
    };
    while (lo < hi && !touches(lo)) ++lo;
    while (hi > lo && !touches(hi - 1)) --hi;
    return {lo, hi};
}

} // namespace

double filterRadius(Filter f)
{
    switch (f) {
    case Filter::Impulse: return 0;
    case Filter::Bilinear: return 1;
    case Filter::Cubic: return 2;
    case Filter::Lanczos3: return 3;
    }
    return 0;
}

double filterWeight(Filter f, double x)
{
    x = std::abs(x);
    if (f == Filter::Impulse) return x < 0.5 ? 1 : 0;  // the nearest pixel's box
    if (x >= filterRadius(f)) return 0;
    switch (f) {
    case Filter::Impulse: return 0;
    case Filter::Bilinear: return 1 - x;
    case Filter::Cubic:
        // Catmull-Rom: Keys' cubic with a = -0.5.
        if (x < 1) return (1.5 * x - 2.5) * x * x + 1;
        return ((-0.5 * x + 2.5) * x - 4) * x + 2;
    case Filter::Lanczos3:
        // Exactly zero at whole x, where sin(pi x) in floating point is not quite.
        if (x == std::floor(x)) return x == 0 ? 1 : 0;
        return sinc(x) * sinc(x / 3);
    }
    return 0;
}

Taps taps(Filter f, const AxisMap& m, int i)
{
    const double u = source(m, i);
    if (f == Filter::Impulse) return {toInt(std::floor(u)), {1.0f}};
    const double s = kernelScale(m), r = reach(f, m);
    const int j0 = toInt(std::ceil(u - r - 0.5)), j1 = toInt(std::floor(u + r - 0.5));
    std::vector<double> w;
    for (int j = j0; j <= j1; ++j) w.push_back(filterWeight(f, (j + 0.5 - u) * s));
    // Trimmed to the weights that count, so a data window ends where the picture does.
    size_t b = 0, e = w.size();
    while (b < e && w[b] == 0) ++b;
    while (e > b && w[e - 1] == 0) --e;
    double sum = 0;
    for (size_t k = b; k < e; ++k) sum += w[k];
    Taps t{j0 + int(b), {}};
    if (sum == 0) return t;
    for (size_t k = b; k < e; ++k) t.weights.push_back(float(w[k] / sum));
    return t;
}

Box2i resampleInputRegion(Filter f, const AxisMap& x, const AxisMap& y, const Box2i& region)
{
    if (region.empty()) return {};
    const auto [x0, x1] = inputSpan(f, x, region.x0, region.x1);
    const auto [y0, y1] = inputSpan(f, y, region.y0, region.y1);
    return intersect(Box2i{x0, y0, x1, y1}, Box2i::everything());
}

Box2i resampledWindow(Filter f, const AxisMap& x, const AxisMap& y, const Box2i& window)
{
    if (window.empty()) return {};
    const auto [x0, x1] = outputSpan(f, x, window.x0, window.x1);
    const auto [y0, y1] = outputSpan(f, y, window.y0, window.y1);
    return intersect(Box2i{x0, y0, x1, y1}, Box2i::everything());
}

Image resample(const Image& in, Filter f, const AxisMap& mx, const AxisMap& my, const Box2i& frame, const Box2i& region)
{
    const Box2i win = intersect(resampledWindow(f, mx, my, in.dataWindow()), region);
    Image out = Image::uninitialized(frame, win);
    if (win.empty()) return out;
    std::vector<Taps> cols, rows;
    for (int x = win.x0; x < win.x1; ++x) cols.push_back(taps(f, mx, x));
    for (int y = win.y0; y < win.y1; ++y) rows.push_back(taps(f, my, y));
    // The input columns the row pass reads, and the input rows (inside the data window: the
    // others are zero) the column pass reads.
    int c0 = INT_MAX, c1 = INT_MIN, r0 = INT_MAX, r1 = INT_MIN;
    for (const Taps& t : cols)
        if (!t.weights.empty()) c0 = std::min(c0, t.first), c1 = std::max(c1, t.end());
    for (const Taps& t : rows)
        if (!t.weights.empty()) r0 = std::min(r0, t.first), r1 = std::max(r1, t.end());
    r0 = std::max(r0, in.dataWindow().y0), r1 = std::min(r1, in.dataWindow().y1);

    const size_t width = size_t(win.width()) * 4;
    PixelVector mid(r1 > r0 ? size_t(r1 - r0) * width : 0, 0.0f);
    if (c0 < c1)
        kage::parallelFor(std::min(r0, r1), r1, [&](int y) {
            std::vector<float> src(size_t(c1 - c0) * 4);
            in.copyRow(y, c0, c1, src.data());
            float* m = mid.data() + size_t(y - r0) * width;
            for (size_t i = 0; i < cols.size(); ++i, m += 4) {
                const Taps& t = cols[i];
                const float* p = src.data() + size_t(t.first - c0) * 4;
                float acc[4] = {0, 0, 0, 0};
                for (size_t k = 0; k < t.weights.size(); ++k, p += 4)
                    for (int c = 0; c < 4; ++c) acc[c] += t.weights[k] * p[c];
                for (int c = 0; c < 4; ++c) m[c] = acc[c];
            }
        });
    kage::parallelFor(win.y0, win.y1, [&](int y) {
        const Taps& t = rows[size_t(y - win.y0)];
        float* o = out.row(y);
        std::fill(o, o + width, 0.0f);
        for (size_t k = 0; k < t.weights.size(); ++k) {
            const int j = t.first + int(k);
            if (j < r0 || j >= r1) continue;
            const float w = t.weights[k];
            const float* m = mid.data() + size_t(j - r0) * width;
            for (size_t i = 0; i < width; ++i) o[i] += w * m[i];
        }
    });
    return out;
}

// ---- Through an affine map ------------------------------------------------------------------

namespace {

// The footprint of an output pixel in the input: the inverse's stretch along each input axis, at
// least one pixel (and one for impulse, which does not filter).
std::array<double, 2> footprint(const Affine& inv, Filter f)
{
    if (f == Filter::Impulse) return {1, 1};
    return {std::clamp(std::hypot(inv.a, inv.b), 1.0, kMaxFootprint), std::clamp(std::hypot(inv.d, inv.e), 1.0, kMaxFootprint)};
}

// The filter's reach in input pixels about a point mapped back through inv.
double inputReach(const Affine& inv, Filter f)
{
    const auto fp = footprint(inv, f);
    return filterRadius(f) * std::max(fp[0], fp[1]);
}

// The box of the corners of `b` mapped by m, grown by `grow` on every side.
Box2i mapped(const Affine& m, const Box2i& b, double grow)
{
    if (b.empty()) return {};
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    for (double x : {double(b.x0), double(b.x1)})
        for (double y : {double(b.y0), double(b.y1)}) {
            const auto [px, py] = m(x, y);
            x0 = std::min(x0, px), y0 = std::min(y0, py), x1 = std::max(x1, px), y1 = std::max(y1, py);
        }
    return {toInt(std::floor(x0 - grow)), toInt(std::floor(y0 - grow)), toInt(std::ceil(x1 + grow)), toInt(std::ceil(y1 + grow))};
}

bool wholePixelMove(const Affine& m)
{
    return m.a == 1 && m.b == 0 && m.d == 0 && m.e == 1 && m.c == std::floor(m.c) && m.f == std::floor(m.f) && std::abs(m.c) < 1e9 &&
           std::abs(m.f) < 1e9;
}

// The taps of one output column (or row) through an axis-aligned map: the input pixels whose
// centres lie within the filter's reach of the point u it comes from, and their weights divided by
// their sum (as the general path divides), cut to the input's span [lo, hi): taps off the data
// window weigh in as zeros, not renormalised.
struct AxisTaps {
    int first = 0;
    std::vector<float> weights;
};

AxisTaps axisTaps(Filter f, double u, double footprint, int lo, int hi)
{
    const double r = filterRadius(f) * footprint;
    const int i0 = toInt(std::ceil(u - 0.5 - r)), i1 = toInt(std::floor(u - 0.5 + r));
    std::vector<double> w;
    double sum = 0;
    for (int i = i0; i <= i1; ++i) sum += w.emplace_back(filterWeight(f, (i + 0.5 - u) / footprint));
    AxisTaps t{std::max(i0, lo), {}};
    if (sum == 0) return t;
    for (int i = t.first; i <= std::min(i1, hi - 1); ++i) t.weights.push_back(float(w[size_t(i - i0)] / sum));
    return t;
}

// A map without rotation or shear (a scale and a move: Multiplane's layers, Transform's zoom) is
// separable: an output pixel's weights are a column's times a row's, so it is filtered along
// columns into an intermediate of the input's columns and the output's rows, and then along rows,
// with the weights worked out once a row and once a column. The general path weighs every tap of
// every pixel again (16 for cubic, 36 for lanczos3); this one reads 2 x 4 (2 x 6), which is what
// makes a pan across a plate fit a display refresh. The column pass comes first because a move
// along x (a camera's pan, the usual move of a multiplane stand) leaves it as it is: given `keep`,
// it is made over the columns the caller asked of the input and kept, and a pan step filters
// along rows alone.
Image resampleAxisAligned(const Image& in, const Affine& inv, Filter f, const Box2i& win, Image& out, const KeptPass* keep)
{
    const auto fp = footprint(inv, f);
    const Box2i src = in.dataWindow();
    std::vector<AxisTaps> cols, rows;
    for (int x = win.x0; x < win.x1; ++x) cols.push_back(axisTaps(f, inv.a * (x + 0.5) + inv.c, fp[0], src.x0, src.x1));
    for (int y = win.y0; y < win.y1; ++y) rows.push_back(axisTaps(f, inv.e * (y + 0.5) + inv.f, fp[1], src.y0, src.y1));
    // The input columns the row pass reads.
    int c0 = INT_MAX, c1 = INT_MIN;
    for (const AxisTaps& t : cols)
        if (!t.weights.empty()) c0 = std::min(c0, t.first), c1 = std::max(c1, t.first + int(t.weights.size()));
    if (c0 >= c1) {
        kage::parallelFor(win.y0, win.y1, [&](int y) { std::fill(out.row(y), out.row(y) + out.rowFloats(), 0.0f); });
        return std::move(out);
    }
    // The column pass over input columns [x0, x1): row y of the intermediate is output row y.
    // Each row a span at a time, every tap summed into the span before it is stored: one write
    // of the row instead of one a tap, in a loop of fixed count that the compiler vectorises.
    const auto columnPass = [&](int x0, int x1) {
        const Box2i window{x0, win.y0, x1, win.y1};
        Image mid = Image::uninitialized(window, window);
        const size_t width = size_t(x1 - x0) * 4;
        constexpr size_t span = 64;
        kage::parallelFor(win.y0, win.y1, [&](int y) {
            const AxisTaps& t = rows[size_t(y - win.y0)];
            float* m = mid.row(y);
            for (size_t i0 = 0; i0 < width; i0 += span) {
                const size_t n = std::min(span, width - i0);
                float acc[span] = {};
                for (size_t k = 0; k < t.weights.size(); ++k) {
                    const float w = t.weights[k];
                    const float* p = in.pixel(x0, t.first + int(k)) + i0;
                    if (n == span)
                        for (size_t i = 0; i < span; ++i) acc[i] += w * p[i];
                    else
                        for (size_t i = 0; i < n; ++i) acc[i] += w * p[i];
                }
                std::copy(acc, acc + n, m + i0);
            }
        });
        return mid;
    };
    // Kept, the pass is made over the columns the caller asked of the input, for whatever move
    // along x within them comes next; its key is what it is made of besides the input (the
    // caller's part): the filter and the map along y, the rows and columns it is made for and
    // the input's window.
    std::shared_ptr<const Image> kept;
    if (keep && keep->keep) {
        const int k0 = std::min(c0, std::max(src.x0, keep->over.x0)), k1 = std::max(c1, std::min(src.x1, keep->over.x1));
        Hasher key;
        key.append("resample: the column pass").append(int(f)).append(inv.e).append(inv.f).append(fp[1]);
        key.append(win.y0).append(win.y1).append(k0).append(k1).append(src.x0).append(src.y0).append(src.x1).append(src.y1);
        kept = keep->keep(key.finish(), [&] { return columnPass(k0, k1); });
    }
    const Image made = kept ? Image() : columnPass(c0, c1);
    const Image& mid = kept ? *kept : made;
    c0 = mid.dataWindow().x0;
    // The row pass: each output pixel its column's taps along the intermediate's row.
    kage::parallelFor(win.y0, win.y1, [&](int y) {
        const float* m = mid.row(y);
        float* o = out.row(y);
        for (const AxisTaps& t : cols) {
            float acc[4] = {0, 0, 0, 0};
            const float* p = m + size_t(t.first - c0) * 4;
            for (size_t k = 0; k < t.weights.size(); ++k, p += 4)
                for (int c = 0; c < 4; ++c) acc[c] += t.weights[k] * p[c];
            for (int c = 0; c < 4; ++c) *o++ = acc[c];
        }
    });
    return std::move(out);
}

} // namespace

Affine Affine::operator*(const Affine& m) const
{
    return {a * m.a + b * m.d, a * m.b + b * m.e, a * m.c + b * m.f + c, d * m.a + e * m.d, d * m.b + e * m.e, d * m.c + e * m.f + f};
}

Affine Affine::inverse() const
{
    const double det = a * e - b * d;
    const double ia = e / det, ib = -b / det, id = -d / det, ie = a / det;
    return {ia, ib, -(ia * c + ib * f), id, ie, -(id * c + ie * f)};
}

Box2i snappedToGrid(const Box2i& region)
{
    if (region.empty()) return region;
    // Each axis on its own grid: a power of two at least a quarter of the region's side there.
    const auto gridFor = [](int side) {
        int grid = 32;
        while (grid < 512 && grid < side / 4) grid *= 2;
        return grid;
    };
    const int gx = gridFor(region.width()), gy = gridFor(region.height());
    const auto down = [](int v, int grid) { return v >= 0 ? v / grid * grid : -((-v + grid - 1) / grid) * grid; };
    const auto up = [&](int v, int grid) { return -down(-v, grid); };
    return intersect(Box2i{down(region.x0, gx), down(region.y0, gy), up(region.x1, gx), up(region.y1, gy)}, Box2i::everything());
}

Box2i affineInputRegion(const Affine& m, Filter f, const Box2i& region)
{
    const Affine inv = m.inverse();
    return intersect(mapped(inv, region, inputReach(inv, f) + 1), Box2i::everything());
}

Box2i affineWindow(const Affine& m, Filter f, const Box2i& window)
{
    if (window.empty()) return {};
    if (wholePixelMove(m)) {
        const int dx = int(m.c), dy = int(m.f);
        return intersect(Box2i{window.x0 + dx, window.y0 + dy, window.x1 + dx, window.y1 + dy}, Box2i::everything());
    }
    // The input points that take a pixel of the window: within the filter's reach of its pixel
    // centres (for impulse, the points inside it), boxed after mapping; the output pixels whose
    // centres lie in that box can be non-zero.
    const bool impulse = f == Filter::Impulse;
    const auto fp = footprint(m.inverse(), f);
    const double rx = impulse ? 0.5 : filterRadius(f) * fp[0], ry = impulse ? 0.5 : filterRadius(f) * fp[1];
    const double ux[2] = {window.x0 + 0.5 - rx, window.x1 - 0.5 + rx}, uy[2] = {window.y0 + 0.5 - ry, window.y1 - 0.5 + ry};
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    for (double u : ux)
        for (double v : uy) {
            const auto [px, py] = m(u, v);
            x0 = std::min(x0, px), y0 = std::min(y0, py), x1 = std::max(x1, px), y1 = std::max(y1, py);
        }
    // An impulse takes the pixel a point falls in, so its box is half-open; a filter weighs
    // nothing at its reach, but the box is kept closed against rounding.
    constexpr double eps = 1e-9;
    if (impulse)
        return intersect(Box2i{toInt(std::ceil(x0 - 0.5 - eps)), toInt(std::ceil(y0 - 0.5 - eps)), toInt(std::ceil(x1 - 0.5 - eps)), toInt(std::ceil(y1 - 0.5 - eps))},
                         Box2i::everything());
    return intersect(Box2i{toInt(std::ceil(x0 - 0.5)), toInt(std::ceil(y0 - 0.5)), toInt(std::floor(x1 - 0.5)) + 1, toInt(std::floor(y1 - 0.5)) + 1},
                     Box2i::everything());
}

Image resampleAffine(const Image& in, const Affine& m, Filter f, const Box2i& frame, const Box2i& region, const KeptPass* keep)
{
    const Box2i win = intersect(affineWindow(m, f, in.dataWindow()), region);
    Image out = Image::uninitialized(frame, win);
    if (win.empty()) return out;
    // A whole-pixel move is a copy with every filter: each output centre lands on an input
    // centre, where every filter here weighs that pixel alone.
    if (wholePixelMove(m)) {
        const int dx = int(m.c), dy = int(m.f);
        kage::parallelFor(win.y0, win.y1, [&](int y) { in.copyRow(y - dy, win.x0 - dx, win.x1 - dx, out.row(y)); });
        return out;
    }
    const Affine inv = m.inverse();
    if (f != Filter::Impulse && m.b == 0 && m.d == 0) return resampleAxisAligned(in, inv, f, win, out, keep);
    const auto fp = footprint(inv, f);
    const double rx = filterRadius(f) * fp[0], ry = filterRadius(f) * fp[1];
    const Box2i src = in.dataWindow();
    kage::parallelFor(win.y0, win.y1, [&](int y) {
        std::vector<double> wx, wy;
        float* o = out.row(y);
        for (int x = win.x0; x < win.x1; ++x, o += 4) {
            const auto [px, py] = inv(x + 0.5, y + 0.5);
            // The taps: input pixels whose centres lie within the footprint; for impulse the one
            // pixel the point falls in (a point on a pixel edge takes the pixel after it).
            int i0, i1, j0, j1;
            double sx = 0, sy = 0;
            if (f == Filter::Impulse) {
                i0 = i1 = toInt(std::floor(px)), j0 = j1 = toInt(std::floor(py));
                wx.assign(1, 1.0), wy.assign(1, 1.0);
                sx = sy = 1;
            } else {
                i0 = toInt(std::ceil(px - 0.5 - rx)), i1 = toInt(std::floor(px - 0.5 + rx));
                j0 = toInt(std::ceil(py - 0.5 - ry)), j1 = toInt(std::floor(py - 0.5 + ry));
                wx.assign(size_t(std::max(0, i1 - i0 + 1)), 0.0);
                wy.assign(size_t(std::max(0, j1 - j0 + 1)), 0.0);
                for (int i = i0; i <= i1; ++i) sx += wx[size_t(i - i0)] = filterWeight(f, (i + 0.5 - px) / fp[0]);
                for (int j = j0; j <= j1; ++j) sy += wy[size_t(j - j0)] = filterWeight(f, (j + 0.5 - py) / fp[1]);
            }
            double acc[4] = {0, 0, 0, 0};
            // Black outside: taps off the data window weigh in as zeros.
            const int ci0 = std::max(i0, src.x0), ci1 = std::min(i1, src.x1 - 1);
            const int cj0 = std::max(j0, src.y0), cj1 = std::min(j1, src.y1 - 1);
            for (int j = cj0; j <= cj1; ++j) {
                const double wj = wy[size_t(j - j0)];
                if (wj == 0 || ci0 > ci1) continue;
                const float* s = in.pixel(ci0, j);
                for (int i = ci0; i <= ci1; ++i, s += 4) {
                    const double w = wj * wx[size_t(i - i0)];
                    acc[0] += w * s[0], acc[1] += w * s[1], acc[2] += w * s[2], acc[3] += w * s[3];
                }
            }
            const double norm = sx * sy;
            for (int c = 0; c < 4; ++c) o[c] = norm != 0 ? float(acc[c] / norm) : 0.0f;
        }
    });
    return out;
}

Image resampleAffine(const Image& in, std::span<const Affine> samples, Filter f, const Box2i& frame, const Box2i& region, const KeptPass* keep)
{
    if (samples.size() == 1) return resampleAffine(in, samples[0], f, frame, region, keep);
    Box2i win;
    for (const Affine& m : samples) win = unite(win, affineWindow(m, f, in.dataWindow()));
    win = intersect(win, region);
    Image out(frame, win);
    const float w = 1.0f / float(samples.size());
    for (const Affine& m : samples) {
        const Image s = resampleAffine(in, m, f, frame, win, keep);
        const Box2i sw = s.dataWindow();
        kage::parallelFor(sw.y0, sw.y1, [&](int y) {
            const float* p = s.row(y);
            float* o = out.pixel(sw.x0, y);
            for (size_t i = 0; i < s.rowFloats(); ++i) o[i] += w * p[i];
        });
    }
    return out;
}

} // namespace kage
