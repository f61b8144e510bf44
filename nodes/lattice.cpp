// Lattice: an image warped by a lattice of points (4 x 4, up to 6 x 6: `size`) laid over a box (the paper's
// "deformation", its future work; docs/shadow-extensions.md, "Deformation"). The box is the input's
// own bound at each frame (the non-zero pixels, grown by `margin`; or the `bound` input's), so a
// lattice set on one frame stays on the shadow as it moves; or a box given in the frame's pixels. Each point is moved by its
// own keyable offset; the warp is the cubic Bezier free-form deformation of those offsets
// (Sederberg and Parry's FFD): a point (u, v) of the box moves by sum B_i(v) B_j(u) offset_ij,
// Bernstein polynomials of degree size - 1, which is smooth, moves the box's corners with their points and
// is the identity when no point moves (the node then passes its input through).
//
// Rendering maps each output pixel back to the input: the box is cut into 32 x 32 cells, each
// cell's corners moved forward, each moved cell drawn as two triangles through which the pixel's
// source position is interpolated, and the input sampled there bilinearly (a mesh warp, as
// compositors draw a grid warp). tests/nodes/lattice_test.cpp holds it to the exact inverse of the
// deformation, found per pixel by Newton's method. Outside the box the input is kept; inside it,
// what the moved cells cover is the warped input, the rest 0.
#include "core/hash.h"
#include "core/parallel.h"
#include "graph/evaluator.h"
#include "graph/registry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace kage {
namespace {

constexpr int maxPoints = 6;  // up to a 6 x 6 lattice (`size`), 4 x 4 by default
constexpr int cells = 32;         // the mesh the warp is drawn with, per side

enum class Placement { Bound, Box };

struct BoundsMemo {
    Box2i box;
    size_t bytes() const { return 0; }
};

// A coordinate as a whole pixel, held within Box2i::everything(): a point moved a billion pixels
// away makes a box that large, not an overflow.
int pixelFloor(double v) { return int(std::clamp(std::floor(v), -double(1 << 29), double(1 << 29))); }
int pixelCeil(double v) { return int(std::clamp(std::ceil(v), -double(1 << 29), double(1 << 29))); }

// The Bernstein polynomials of degree n - 1 at t (n points a side).
std::array<double, maxPoints> bernstein(int n, double t)
{
    std::array<double, maxPoints> b{};
    const int d = n - 1;
    double choose = 1;  // d over k
    for (int k = 0; k <= d; ++k) {
        b[size_t(k)] = choose * std::pow(t, k) * std::pow(1 - t, d - k);
        choose = choose * (d - k) / (k + 1);
    }
    return b;
}

class Lattice final : public NodeType {
    const Param<Placement> placement_ = add("deformation", enumParam("placement", {"bound", "box"}, Placement::Bound,
                                                                     "bound: the lattice covers the input's non-zero pixels at each frame (grown by margin), "
                                                                     "so it follows the shadow; box: the box given by box_center and box_size"));
    const Param<double> margin_ = add("deformation", inPixels(floatParam("margin", 8, 0, 10000, "pixels the input's bound is grown by (placement bound)")));
    const Param<Vec2> boxCenter_ = add("deformation", inPixels(vec2Param("box_center", {0, 0}, "the box's centre, in the frame's pixels (placement box)")));
    const Param<Vec2> boxSize_ = add("deformation", inPixels(vec2Param("box_size", {100, 100}, "the box's width and height, in pixels (placement box)")));
    const Param<int> size_ = add("deformation", intParam("size", 4, 2, maxPoints, "points a side: 4 (the default) to 6 for a finer lattice, 2 for a bilinear one"));
    std::array<Param<Vec2>, maxPoints * maxPoints> points_;

public:
    Lattice() : NodeType("Lattice", 1, "Warps an image by a lattice of points (4 x 4, up to 6 x 6) over its bound (or a box): each point moved by its own offset, a smooth free-form deformation.")
    {
        addInput({"in", imagePort, false, "the image to warp"});
        addInput({"bound", imagePort, true, "where connected (placement bound), the lattice lies on this image's bound instead of the input's: "
                                            "two layers warped as one (the Shadow group's light, on its shadow)"});
        addOutput({"out", imagePort, false, "the warped image"});
        for (int i = 0; i < maxPoints; ++i)
            for (int j = 0; j < maxPoints; ++j)
                points_[size_t(i * maxPoints + j)] =
                    add("deformation", inPixels(vec2Param("point_" + std::to_string(i) + "_" + std::to_string(j), {0, 0},
                                                          "the offset in pixels of the lattice's point in row " + std::to_string(i) + " (0 the top) and column " +
                                                              std::to_string(j) + " (0 the left), while both are below size")));
    }

    std::optional<int> passThrough(const Context& ctx) const override
    {
        const int n = ctx.get(size_);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const Vec2 o = ctx.get(points_[size_t(i * maxPoints + j)]);
                if (o[0] != 0 || o[1] != 0) return std::nullopt;
            }
        return 0;
    }

    // What compute reads: the box (for a bound, the input's), the offsets and the input.
    void hash(const Context& ctx, int output, Hasher& h) const override
    {
        const Box2i b = box(ctx);
        h.append(name()).append(version()).append(output).append(b.x0).append(b.y0).append(b.x1).append(b.y1);
        const int n = ctx.get(size_);
        h.append(n);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const Vec2 o = ctx.get(points_[size_t(i * maxPoints + j)]);
                h.append(o[0]).append(o[1]);
            }
        h.append(ctx.inputHash(0));
    }

    // The region itself, and the whole box when the region meets where the box goes: a moved
    // cell may take its pixels from anywhere in the box.
    Box2i inputRegion(const Context& ctx, int input) const override
    {
        if (input == 1) return {};  // its bound is measured on the whole of it (Context::wholeInputImage)
        const Box2i b = box(ctx);
        if (b.empty()) return ctx.region();
        const Warp w(*this, ctx, b);
        if (intersect(w.destinationBounds(), ctx.region()).empty()) return ctx.region();
        return unite(ctx.region(), b.grown(1));
    }

    Result compute(const Context& ctx, int) const override
    {
        const ImagePtr in = ctx.inputImage(0);
        const Box2i b = box(ctx);
        if (b.empty()) return Result::image(in->windowed(intersect(in->dataWindow(), ctx.region())));
        const Warp warp(*this, ctx, b);
        const Box2i win = intersect(unite(in->dataWindow(), warp.destinationBounds()), ctx.region());
        Image out(in->frame(), win);
        // Outside the box, the input as it is.
        kage::parallelFor(win.y0, win.y1, [&](int y) {
            for (int x = win.x0; x < win.x1; ++x) {
                if (b.contains(x, y)) continue;
                float* p = out.pixel(x, y);
                for (int c = 0; c < 4; ++c) p[c] = in->at(x, y, c);
            }
        });
        // The moved cells, an output row at a time: each row is one thread's, and its triangles
        // are drawn in the mesh's order, so where the lattice folds the result is still the same
        // at every run and every region.
        const std::vector<Warp::Triangle> triangles = warp.triangles();
        kage::parallelFor(win.y0, win.y1, [&](int y) {
            for (const Warp::Triangle& t : triangles)
                if (y >= t.y0 && y < t.y1) t.drawRow(y, *in, out);
        });
        return Result::image(std::move(out));
    }

private:
    // The lattice's box at this frame.
    Box2i box(const Context& ctx) const
    {
        if (ctx.get(placement_) == Placement::Box) {
            const Vec2 c = ctx.get(boxCenter_), s = ctx.get(boxSize_);
            return Box2i{pixelFloor(c[0] - std::abs(s[0]) / 2), pixelFloor(c[1] - std::abs(s[1]) / 2), pixelCeil(c[0] + std::abs(s[0]) / 2),
                         pixelCeil(c[1] + std::abs(s[1]) / 2)};
        }
        const int from = ctx.connected(1) ? 1 : 0;
        const Hash key = Hasher().append("LatticeBounds").append(ctx.inputHash(from)).finish();
        const Box2i bound = ctx.memo<BoundsMemo>(key, [&] { return BoundsMemo{ctx.wholeInputImage(from, ctx.frame())->nonZeroBounds()}; })->box;
        return bound.grown(int(std::ceil(ctx.get(margin_))));
    }

    static Box2i unite(const Box2i& a, const Box2i& b)
    {
        if (a.empty()) return b;
        if (b.empty()) return a;
        return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
    }

public:
    // The deformation over one box at one frame.
    class Warp {
    public:
        Warp(const Lattice& node, const Context& ctx, const Box2i& box) : box_(box)
        {
            n_ = ctx.get(node.size_);
            for (size_t k = 0; k < offsets_.size(); ++k) offsets_[k] = ctx.get(node.points_[k]);
            for (int j = 0; j <= cells; ++j)
                for (int i = 0; i <= cells; ++i) {
                    const Vec2 s = source(i, j);
                    const Vec2 d = displacement((s[0] - box.x0) / box.width(), (s[1] - box.y0) / box.height());
                    dest_[size_t(j * (cells + 1) + i)] = {s[0] + d[0], s[1] + d[1]};
                }
        }

        // The mesh's vertex (i, j) before the warp, in the frame's continuous coordinates.
        Vec2 source(int i, int j) const
        {
            return {box_.x0 + box_.width() * double(i) / cells, box_.y0 + box_.height() * double(j) / cells};
        }

        // The offset at (u, v) of the box, both 0 to 1.
        Vec2 displacement(double u, double v) const
        {
            const auto bu = bernstein(n_, u), bv = bernstein(n_, v);
            Vec2 d{0, 0};
            for (int r = 0; r < n_; ++r)
                for (int c = 0; c < n_; ++c) {
                    const double w = bv[size_t(r)] * bu[size_t(c)];
                    d[0] += w * offsets_[size_t(r * maxPoints + c)][0];
                    d[1] += w * offsets_[size_t(r * maxPoints + c)][1];
                }
            return d;
        }

        // The pixels the moved box can reach.
        Box2i destinationBounds() const
        {
            double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
            for (const Vec2& p : dest_) x0 = std::min(x0, p[0]), y0 = std::min(y0, p[1]), x1 = std::max(x1, p[0]), y1 = std::max(y1, p[1]);
            return {pixelFloor(x0), pixelFloor(y0), pixelCeil(x1), pixelCeil(y1)};
        }

        // A moved cell's half: its corners after the warp (d) and before (s), and the rows it spans.
        struct Triangle {
            std::array<Vec2, 3> d, s;
            double area = 0;
            int y0 = 0, y1 = 0;

            // Every pixel of row y whose centre it covers takes the input, bilinearly, at the source
            // position its barycentric coordinates give.
            void drawRow(int y, const Image& in, Image& out) const
            {
                const Box2i win = out.dataWindow();
                const int x0 = std::max(win.x0, pixelFloor(std::min({d[0][0], d[1][0], d[2][0]})));
                const int x1 = std::min(win.x1, pixelCeil(std::max({d[0][0], d[1][0], d[2][0]})) + 1);
                constexpr double eps = -1e-9;  // a centre on an edge shared by two triangles is drawn (the same value) by both
                const double py = y + 0.5;
                for (int x = x0; x < x1; ++x) {
                    const double px = x + 0.5;
                    const double w1 = ((px - d[0][0]) * (d[2][1] - d[0][1]) - (d[2][0] - d[0][0]) * (py - d[0][1])) / area;
                    const double w2 = ((d[1][0] - d[0][0]) * (py - d[0][1]) - (px - d[0][0]) * (d[1][1] - d[0][1])) / area;
                    const double w0 = 1 - w1 - w2;
                    if (w0 < eps || w1 < eps || w2 < eps) continue;
                    sample(in, w0 * s[0][0] + w1 * s[1][0] + w2 * s[2][0], w0 * s[0][1] + w1 * s[1][1] + w2 * s[2][1], out.pixel(x, y));
                }
            }
        };

        // The mesh's triangles, two a cell, in row order.
        std::vector<Triangle> triangles() const
        {
            std::vector<Triangle> out;
            out.reserve(2 * cells * cells);
            for (int cy = 0; cy < cells; ++cy)
                for (int cx = 0; cx < cells; ++cx)
                    for (int t = 0; t < 2; ++t) {
                        const std::array<std::array<int, 2>, 3> corners =
                            t == 0 ? std::array<std::array<int, 2>, 3>{{{cx, cy}, {cx + 1, cy}, {cx + 1, cy + 1}}}
                                   : std::array<std::array<int, 2>, 3>{{{cx, cy}, {cx + 1, cy + 1}, {cx, cy + 1}}};
                        Triangle tri;
                        for (size_t k = 0; k < 3; ++k) {
                            tri.d[k] = dest_[size_t(corners[k][1] * (cells + 1) + corners[k][0])];
                            tri.s[k] = source(corners[k][0], corners[k][1]);
                        }
                        const auto& d = tri.d;
                        tri.area = (d[1][0] - d[0][0]) * (d[2][1] - d[0][1]) - (d[2][0] - d[0][0]) * (d[1][1] - d[0][1]);
                        if (std::abs(tri.area) < 1e-12) continue;
                        tri.y0 = pixelFloor(std::min({d[0][1], d[1][1], d[2][1]}));
                        tri.y1 = pixelCeil(std::max({d[0][1], d[1][1], d[2][1]})) + 1;
                        out.push_back(tri);
                    }
            return out;
        }

        // The input at a continuous position (pixel centres at +0.5), bilinearly; 0 outside its
        // data window, as everywhere in kage.
        static void sample(const Image& in, double x, double y, float* p)
        {
            const double fx = x - 0.5, fy = y - 0.5;
            const int ix = int(std::floor(fx)), iy = int(std::floor(fy));
            const float tx = float(fx - ix), ty = float(fy - iy);
            for (int c = 0; c < 4; ++c) {
                const float a = in.at(ix, iy, c), b = in.at(ix + 1, iy, c), e = in.at(ix, iy + 1, c), f = in.at(ix + 1, iy + 1, c);
                p[c] = (a * (1 - tx) + b * tx) * (1 - ty) + (e * (1 - tx) + f * tx) * ty;
            }
        }

    private:
        Box2i box_;
        int n_ = 4;
        std::array<Vec2, maxPoints * maxPoints> offsets_;
        std::array<Vec2, (cells + 1) * (cells + 1)> dest_;
    };
};

} // namespace

void registerLattice(Registry& r) { r.add(std::make_unique<Lattice>()); }

} // namespace kage
