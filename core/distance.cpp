#include "core/distance.h"

#include "core/parallel.h"

#include <algorithm>
#include <cmath>

namespace kage {
namespace {

constexpr double far = 1e20;  // "no feature", squared

// Squared Euclidean distance transform of a 1D sampled function: d[q] = min_p (q - p)^2 + f[p],
// and the p that attains it.
void transform1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& nearest, std::vector<int>& v,
                 std::vector<double>& z)
{
    const int n = int(f.size());
    d.resize(size_t(n));
    nearest.resize(size_t(n));
    v.resize(size_t(n));
    z.resize(size_t(n) + 1);
    int k = 0;
    v[0] = 0;
    z[0] = -INFINITY;
    z[1] = INFINITY;
    for (int q = 1; q < n; ++q) {
        double s;
        while (true) {
            const int p = v[size_t(k)];
            s = ((f[size_t(q)] + double(q) * q) - (f[size_t(p)] + double(p) * p)) / (2.0 * (q - p));
            if (s <= z[size_t(k)] && k > 0) {
                --k;
                continue;
            }
            break;
        }
        ++k;
        v[size_t(k)] = q;
        z[size_t(k)] = s;
        z[size_t(k) + 1] = INFINITY;
    }
    k = 0;
    for (int q = 0; q < n; ++q) {
        while (z[size_t(k) + 1] < q) ++k;
        const int p = v[size_t(k)];
        d[size_t(q)] = double(q - p) * (q - p) + f[size_t(p)];
        nearest[size_t(q)] = p;
    }
}

// The squared distances in g, the nearest cells in cell; rows, then columns.
void transform2d(const char* feature, int w, int h, PooledVector<double>& g, PooledVector<int>& cell)
{
    const size_t n = size_t(w) * size_t(h);
    g.resize(n);
    cell.resize(n);
    PooledVector<int> nearestX(n);
    kage::parallelFor(0, h, [&](int y) {
        std::vector<double> f(static_cast<size_t>(w)), d, z;
        std::vector<int> nearest, v;
        for (int x = 0; x < w; ++x) f[size_t(x)] = feature[size_t(y) * w + x] ? 0 : far;
        transform1d(f, d, nearest, v, z);
        std::copy(d.begin(), d.end(), g.begin() + size_t(y) * w);
        std::copy(nearest.begin(), nearest.end(), nearestX.begin() + size_t(y) * w);
    });
    kage::parallelFor(0, w, [&](int x) {
        std::vector<double> f(static_cast<size_t>(h)), d, z;
        std::vector<int> nearest, v;
        for (int y = 0; y < h; ++y) f[size_t(y)] = g[size_t(y) * w + x];
        transform1d(f, d, nearest, v, z);
        for (int y = 0; y < h; ++y) {
            const int row = nearest[size_t(y)];
            g[size_t(y) * w + x] = d[size_t(y)];
            cell[size_t(y) * w + x] = row * w + nearestX[size_t(row) * w + x];
        }
    });
}

// The distance from a pixel's centre to a straight edge crossing it, along the edge's normal
// (gx, gy) (towards more alpha), from its coverage a: positive when the centre is outside
// (Gustavson and Strand's edgedf).
double edgeOffset(double gx, double gy, double a)
{
    if (gx == 0 || gy == 0) return 0.5 - a;
    const double len = std::hypot(gx, gy);
    gx = std::abs(gx / len), gy = std::abs(gy / len);
    if (gx < gy) std::swap(gx, gy);
    const double a1 = 0.5 * gy / gx;
    if (a < a1) return 0.5 * (gx + gy) - std::sqrt(2.0 * gx * gy * a);
    if (a < 1.0 - a1) return (0.5 - a) * gx;
    return -0.5 * (gx + gy) + std::sqrt(2.0 * gx * gy * (1.0 - a));
}

float coverage(float a) { return a > 0 ? std::min(a, 1.0f) : 0.0f; }  // NaN: 0

} // namespace

PooledVector<double> distanceTransform(const std::vector<char>& feature, int w, int h)
{
    PooledVector<double> g;
    PooledVector<int> cell;
    transform2d(feature.data(), w, h, g, cell);
    for (double& d : g) d = std::sqrt(d);
    return g;
}

NearestFeature nearestFeature(const std::vector<char>& feature, int w, int h) { return nearestFeature(feature.data(), w, h); }

NearestFeature nearestFeature(const char* feature, int w, int h)
{
    NearestFeature r;
    transform2d(feature, w, h, r.distance, r.cell);
    for (double& d : r.distance) d = std::sqrt(d);
    return r;
}

int edgeDistanceReach(double range) { return int(std::ceil(std::max(0.0, range))) + 5; }

EdgeDistances edgeDistances(const Image& matte, Box2i window, double range)
{
    EdgeDistances r;
    r.window = window;
    if (window.empty()) return r;
    // The edge pixels that can be nearest to a pixel of the window or its neighbours, within the
    // range, lie in the grid; their neighbours (for the gradient) one pixel further.
    const Box2i grid = window.grown(edgeDistanceReach(range) - 1), ring = grid.grown(1);
    const int rw = ring.width(), w = grid.width(), h = grid.height();
    PooledVector<float> alpha(size_t(rw) * ring.height());  // every one set below
    kage::parallelFor(ring.y0, ring.y1, [&](int y) {
        for (int x = ring.x0; x < ring.x1; ++x) alpha[size_t(y - ring.y0) * rw + size_t(x - ring.x0)] = coverage(matte.at(x, y, 3));
    });
    auto a = [&](int x, int y) { return alpha[size_t(y - ring.y0) * rw + size_t(x - ring.x0)]; };
    auto fractional = [](float v) { return v > 0 && v < 1; };

    // Each edge pixel's edge point, and the inside pixel a grown matte takes its colour from.
    // edge and sides zeroed; the rest is read only where edge is set, after it is written.
    PooledVector<char> edge(size_t(w) * h, 0), sides(edge.size(), 0);
    PooledVector<float> edgeX(edge.size()), edgeY(edge.size());
    PooledVector<int> fromX(edge.size()), fromY(edge.size());
    kage::parallelFor(grid.y0, grid.y1, [&](int y) {
        for (int x = grid.x0; x < grid.x1; ++x) {
            const size_t k = size_t(y - grid.y0) * w + size_t(x - grid.x0);
            const float v = a(x, y);
            const bool in = v >= 0.5f;
            int bx = x, by = y;
            float best = -1;
            const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
            for (int i = 0; i < 4; ++i) {
                const float u = a(nx[i], ny[i]);
                if ((u >= 0.5f) == in || (!fractional(v) && fractional(u))) continue;
                edge[k] = 1;
                if (!fractional(v)) sides[k] |= char(1 << i);
                if (u > best) best = u, bx = nx[i], by = ny[i];
            }
            if (!edge[k]) continue;
            fromX[k] = in ? x : bx, fromY[k] = in ? y : by;
            if (sides[k]) continue;
            constexpr double r2 = 1.4142135623730951;
            const double gx = (a(x + 1, y - 1) + r2 * a(x + 1, y) + a(x + 1, y + 1)) - (a(x - 1, y - 1) + r2 * a(x - 1, y) + a(x - 1, y + 1));
            const double gy = (a(x - 1, y + 1) + r2 * a(x, y + 1) + a(x + 1, y + 1)) - (a(x - 1, y - 1) + r2 * a(x, y - 1) + a(x + 1, y - 1));
            const double len = std::hypot(gx, gy), off = len > 0 ? edgeOffset(gx, gy, v) / len : 0;
            edgeX[k] = float(x + 0.5 + off * gx), edgeY[k] = float(y + 0.5 + off * gy);
        }
    });

    // A pixel of full or no coverage has its edge along the sides it shares with the pixels
    // across (a binary matte's edge is made of pixel sides); one of partial coverage, a point.
    auto toEdge = [&](double px, double py, size_t s) {
        if (!sides[s]) return std::hypot(px - edgeX[s], py - edgeY[s]);
        const double x = grid.x0 + double(s % size_t(w)), y = grid.y0 + double(s / size_t(w));
        const double cx = std::clamp(px, x, x + 1), cy = std::clamp(py, y, y + 1);
        double d = INFINITY;
        if (sides[s] & 1) d = std::min(d, std::hypot(px - x, py - cy));
        if (sides[s] & 2) d = std::min(d, std::hypot(px - x - 1, py - cy));
        if (sides[s] & 4) d = std::min(d, std::hypot(px - cx, py - y));
        if (sides[s] & 8) d = std::min(d, std::hypot(px - cx, py - y - 1));
        return d;
    };
    const NearestFeature nearest = nearestFeature(edge.data(), w, h);
    const size_t n = size_t(window.width()) * window.height();
    r.distance.resize(n), r.insideX.resize(n), r.insideY.resize(n);
    kage::parallelFor(window.y0, window.y1, [&](int y) {
        for (int x = window.x0; x < window.x1; ++x) {
            const size_t i = size_t(y - window.y0) * window.width() + size_t(x - window.x0);
            const size_t k = size_t(y - grid.y0) * w + size_t(x - grid.x0);
            const bool in = a(x, y) >= 0.5f;
            // The edge pixel nearest by centre, or one nearest to a neighbour's centre whose edge
            // is nearer still (the nearest centre need not hold the nearest edge). An edge point
            // lies within 1/sqrt(2) of its pixel's centre, so where the nearest centre is more
            // than range + 1 away every edge is beyond the range: the centre's distance stands
            // (beyond it as well), and most of a large matte skips the search.
            double d = 1e10;
            size_t best = k;
            if (nearest.distance[k] > range + 1) {
                if (nearest.distance[k] < 1e9) d = nearest.distance[k], best = size_t(nearest.cell[k]);
            } else {
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const size_t q = size_t(y + dy - grid.y0) * w + size_t(x + dx - grid.x0);
                        if (nearest.distance[q] > 1e9) continue;
                        const size_t s = size_t(nearest.cell[q]);
                        const double e = toEdge(x + 0.5, y + 0.5, s);
                        if (e < d) d = e, best = s;
                    }
            }
            r.distance[i] = float(in ? -d : d);
            r.insideX[i] = in || d > 1e9 ? x : fromX[best];
            r.insideY[i] = in || d > 1e9 ? y : fromY[best];
        }
    });
    return r;
}

} // namespace kage
