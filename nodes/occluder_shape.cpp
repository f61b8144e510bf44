#include "nodes/occluder_shape.h"

#include "core/distance.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace kage::shadow {
namespace {

void setAlpha(float* p, float a) { p[0] = p[1] = p[2] = p[3] = a; }

} // namespace

Image inflated(const Image& occ, double r)
{
    const Box2i frame = occ.frame();
    const Box2i src = intersect(occ.dataWindow(), frame);
    if (src.empty()) return Image(frame, Box2i{});
    // The grid: the result's window and one ring beyond it, so that the frame's edge counts as
    // outside (texels beyond the frame are 0).
    const int reach = int(std::ceil(std::max(0.0, r))) + 1;
    const Box2i out = intersect(src.grown(reach), frame);
    const Box2i grid = out.grown(1);
    const int w = grid.width(), h = grid.height();
    std::vector<char> inside(size_t(w) * h), outside(size_t(w) * h);
    for (int y = grid.y0; y < grid.y1; ++y)
        for (int x = grid.x0; x < grid.x1; ++x) {
            const size_t k = size_t(y - grid.y0) * w + size_t(x - grid.x0);
            const bool in = frame.contains(x, y) && occ.at(x, y, 3) >= 0.5f;
            inside[k] = in;
            outside[k] = !in;
        }
    const PooledVector<double> toInside = distanceTransform(inside, w, h), toOutside = distanceTransform(outside, w, h);
    Image img(frame, out);
    for (int y = out.y0; y < out.y1; ++y)
        for (int x = out.x0; x < out.x1; ++x) {
            const size_t k = size_t(y - grid.y0) * w + size_t(x - grid.x0);
            const double sd = inside[k] ? -(toOutside[k] - 0.5) : toInside[k] - 0.5;
            setAlpha(img.pixel(x, y), float(std::clamp(r - sd + 0.5, 0.0, 1.0)));
        }
    return img;
}

namespace {

// The moment ellipse of the alpha in the rows from `firstRow` down.
Image ellipseOfRows(const Image& occ, int firstRow)
{
    const Box2i frame = occ.frame();
    Box2i src = intersect(occ.dataWindow(), frame);
    src.y0 = std::max(src.y0, firstRow);
    if (src.empty()) return Image(frame, Box2i{});
    double m0 = 0, mu = 0, mv = 0;
    for (int y = src.y0; y < src.y1; ++y)
        for (int x = src.x0; x < src.x1; ++x) {
            const double a = occ.at(x, y, 3);
            m0 += a;
            mu += a * (x + 0.5);
            mv += a * (y + 0.5);
        }
    if (!(m0 > 0)) return Image(frame, Box2i{});
    mu /= m0;
    mv /= m0;
    double cuu = 0, cuv = 0, cvv = 0;
    for (int y = src.y0; y < src.y1; ++y)
        for (int x = src.x0; x < src.x1; ++x) {
            const double a = occ.at(x, y, 3), du = x + 0.5 - mu, dv = y + 0.5 - mv;
            cuu += a * du * du;
            cuv += a * du * dv;
            cvv += a * dv * dv;
        }
    cuu /= m0;
    cuv /= m0;
    cvv /= m0;
    const double det = cuu * cvv - cuv * cuv;
    if (!(det > 0)) return Image(frame, Box2i{});
    // The inverse covariance, and the bounds of (x - m)^T C^-1 (x - m) <= 4: |du| <= 2 sqrt(cuu).
    const double iuu = cvv / det, iuv = -cuv / det, ivv = cuu / det;
    const double ru = 2 * std::sqrt(cuu), rv = 2 * std::sqrt(cvv);
    const Box2i box = intersect(Box2i{int(std::floor(mu - ru)) - 1, int(std::floor(mv - rv)) - 1, int(std::ceil(mu + ru)) + 1, int(std::ceil(mv + rv)) + 1}, frame);
    Image img(frame, box);
    constexpr int ss = 4;
    for (int y = box.y0; y < box.y1; ++y)
        for (int x = box.x0; x < box.x1; ++x) {
            int hits = 0;
            for (int b = 0; b < ss; ++b)
                for (int a = 0; a < ss; ++a) {
                    const double du = x + (a + 0.5) / ss - mu, dv = y + (b + 0.5) / ss - mv;
                    hits += iuu * du * du + 2 * iuv * du * dv + ivv * dv * dv <= 4;
                }
            setAlpha(img.pixel(x, y), float(hits) / float(ss * ss));
        }
    return img;
}

} // namespace

Image momentEllipse(const Image& occ) { return ellipseOfRows(occ, occ.frame().y0); }

Image contactEllipse(const Image& occ, double height)
{
    const Box2i win = intersect(occ.dataWindow(), occ.frame());
    int lowest = -1;
    for (int y = win.y0; y < win.y1; ++y)
        for (int x = win.x0; x < win.x1; ++x)
            if (occ.at(x, y, 3) >= 0.5f) lowest = y;
    if (lowest < 0) return Image(occ.frame(), Box2i{});
    // Rows j whose centre j + 0.5 lies at or below lowest + 1 - height.
    return ellipseOfRows(occ, int(std::ceil(lowest + 0.5 - height)));
}

} // namespace kage::shadow
