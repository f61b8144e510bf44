#include "graph/testing.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace kage;
using namespace kage::testing;

namespace {

constexpr int W = 96, H = 64;

// A soft disc with a smooth colour ramp, its data window offset by (dx, dy).
Image drawing(int dx = 0, int dy = 0)
{
    Image img(Box2i{0, 0, W, H}, Box2i{20 + dx, 12 + dy, 70 + dx, 52 + dy});
    for (int y = 12 + dy; y < 52 + dy; ++y)
        for (int x = 20 + dx; x < 70 + dx; ++x) {
            const double d = std::hypot((x - dx + 0.5 - 45) / 22.0, (y - dy + 0.5 - 32) / 17.0);
            const float a = float(std::clamp((1.0 - d) * 5.0, 0.0, 1.0));
            float* p = img.pixel(x, y);
            p[0] = a * float(x - dx - 20) / 50, p[1] = a * 0.5f, p[2] = a * float(y - dy - 12) / 40, p[3] = a;
        }
    return img;
}

// Degree n - 1, written out from the binomial coefficients.
std::array<double, 6> bernstein(int n, double t)
{
    static const double choose[6][6] = {{1}, {1, 1}, {1, 2, 1}, {1, 3, 3, 1}, {1, 4, 6, 4, 1}, {1, 5, 10, 10, 5, 1}};
    std::array<double, 6> b{};
    for (int k = 0; k < n; ++k) b[size_t(k)] = choose[n - 1][k] * std::pow(t, k) * std::pow(1 - t, n - 1 - k);
    return b;
}

// The deformation written out: a point of `box` at (u, v) moves by sum B_i(v) B_j(u) offset_ij.
struct Ffd {
    Box2i box;
    int n = 4;
    std::array<std::array<double, 2>, 36> offsets{};  // row-major, n a row
    std::array<double, 2> moved(double x, double y) const
    {
        const auto bu = bernstein(n, (x - box.x0) / box.width()), bv = bernstein(n, (y - box.y0) / box.height());
        double dx = 0, dy = 0;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                dx += bv[size_t(i)] * bu[size_t(j)] * offsets[size_t(i * n + j)][0];
                dy += bv[size_t(i)] * bu[size_t(j)] * offsets[size_t(i * n + j)][1];
            }
        return {x + dx, y + dy};
    }
    // The source of output position (px, py), by Newton's method on moved(s) = p; false when it
    // lies outside the box.
    bool source(double px, double py, double& sx, double& sy) const
    {
        sx = px, sy = py;
        for (int it = 0; it < 40; ++it) {
            const auto m = moved(sx, sy);
            const double fx = m[0] - px, fy = m[1] - py;
            const double h = 1e-4;
            const auto mx = moved(sx + h, sy), my = moved(sx, sy + h);
            const double a = (mx[0] - m[0]) / h, b = (my[0] - m[0]) / h, c = (mx[1] - m[1]) / h, d = (my[1] - m[1]) / h;
            const double det = a * d - b * c;
            sx -= (d * fx - b * fy) / det;
            sy -= (-c * fx + a * fy) / det;
        }
        return sx >= box.x0 && sx <= box.x1 && sy >= box.y0 && sy <= box.y1;
    }
};

float bilinear(const Image& in, double x, double y, int c)
{
    const double fx = x - 0.5, fy = y - 0.5;
    const int ix = int(std::floor(fx)), iy = int(std::floor(fy));
    const double tx = fx - ix, ty = fy - iy;
    return float((in.at(ix, iy, c) * (1 - tx) + in.at(ix + 1, iy, c) * tx) * (1 - ty) +
                 (in.at(ix, iy + 1, c) * (1 - tx) + in.at(ix + 1, iy + 1, c) * tx) * ty);
}

void setBox(NodeHarness& n, const Box2i& b)
{
    n.set("placement", "box");
    n.set("box_center", "[" + std::to_string((b.x0 + b.x1) / 2.0) + ", " + std::to_string((b.y0 + b.y1) / 2.0) + "]");
    n.set("box_size", "[" + std::to_string(b.width()) + ", " + std::to_string(b.height()) + "]");
}

} // namespace

TEST(Lattice, NoPointMovedPassesTheInputThrough)
{
    NodeHarness n("Lattice");
    n.input("in", drawing()).set("point_1_2", "[0, 0]");
    EXPECT_EQ(n.hash(), n.inputHash("in"));
    EXPECT_EQ(compare(*n.evaluate(), drawing()).maxAbs, 0.0);
    EXPECT_EQ(n.computeCount(), 0);
}

// The node's warp against the deformation inverted pixel by pixel, for points moved by `moves`
// ((row, column) -> offset) on an n x n lattice over `box`; the largest difference.
double warpError(int n, const std::vector<std::pair<std::array<int, 2>, std::array<double, 2>>>& moves, ImagePtr* result = nullptr)
{
    const Box2i box{16, 8, 76, 56};
    Ffd f{box, n};
    NodeHarness node("Lattice");
    node.input("in", drawing()).set("size", double(n));
    setBox(node, box);
    for (const auto& [at, by] : moves) {
        f.offsets[size_t(at[0] * n + at[1])] = by;
        node.set("point_" + std::to_string(at[0]) + "_" + std::to_string(at[1]), "[" + std::to_string(by[0]) + ", " + std::to_string(by[1]) + "]");
    }
    const ImagePtr out = node.evaluate();
    if (result) *result = out;
    const Image in = drawing();
    double worst = 0, sum = 0;
    long count = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            double sx, sy;
            const bool inside = f.source(x + 0.5, y + 0.5, sx, sy);
            // Centres within a pixel of the moved box's edge go either way: not compared.
            const auto edge = [&](double a, double lo, double hi) { return std::abs(a - lo) < 1 || std::abs(a - hi) < 1; };
            if (edge(sx, box.x0, box.x1) || edge(sy, box.y0, box.y1)) continue;
            for (int c = 0; c < 4; ++c) {
                const float want = inside ? bilinear(in, sx, sy, c) : box.contains(x, y) ? 0.0f : in.at(x, y, c);
                const double e = std::abs(out->at(x, y, c) - want);
                worst = std::max(worst, e);
                sum += e;
                ++count;
            }
        }
    std::printf("lattice %d x %d against the exact inverse: max %.5f, mean %.6f over %ld values\n", n, n, worst, sum / double(count), count);
    return worst;
}

TEST(Lattice, TheWarpIsTheDeformationInvertedPixelByPixel)
{
    // The top-right point out and up (the tip stretched), an inner point, one of the bottom row.
    ImagePtr out;
    // The mesh's cells are under 2 x 2 pixels: within 0.01 of the exact inverse.
    EXPECT_LT(warpError(4, {{{0, 3}, {10, -6}}, {{1, 1}, {-4, 3}}, {{3, 1}, {6, 4}}}, &out), 0.01);
    // The tip went up and right: content past the input's window, and the window grew with it.
    const Image in = drawing();
    EXPECT_GT(out->dataWindow().x1, in.dataWindow().x1);
    EXPECT_LT(out->dataWindow().y0, in.dataWindow().y0);
}

TEST(Lattice, AFinerLatticeIsTheSameDeformationOfHigherDegree)
{
    // Within 0.02: 0.0151 measured, at one pixel centre on the drawing's moved edge, the same with a
    // mesh twice as fine (the exact inverse and the mesh put that centre on either side of the
    // edge); the mean 0.00002.
    EXPECT_LT(warpError(6, {{{0, 5}, {10, -6}}, {{2, 3}, {-4, 3}}, {{5, 1}, {6, 4}}, {{4, 4}, {-3, -5}}}), 0.02);
    EXPECT_LT(warpError(2, {{{0, 1}, {8, -4}}}), 0.01);  // bilinear
    // A point past the size is not part of the lattice: its offset changes nothing.
    NodeHarness n("Lattice");
    n.input("in", drawing()).set("point_4_4", "[9, 9]");
    EXPECT_EQ(n.hash(), n.inputHash("in"));
}

TEST(Lattice, OnTheInputsBoundItFollowsTheShadowFromFrameToFrame)
{
    // The same drawing 9 pixels right and 5 down at frame 2: the same lattice gives the same
    // result moved by as much.
    NodeHarness n("Lattice");
    n.input("in", [](double frame) { return frame < 1.5 ? drawing() : drawing(9, 5); });
    n.set("margin", 4.0).set("point_0_3", "[8, -5]").set("point_2_0", "[-3, 2]");
    const ImagePtr a = n.evaluate(1), b = n.evaluate(2);
    const Box2i wa = a->dataWindow(), wb = b->dataWindow();
    EXPECT_EQ(wb.x0 - wa.x0, 9);
    EXPECT_EQ(wb.y0 - wa.y0, 5);
    double worst = 0;
    for (int y = wa.y0; y < wa.y1; ++y)
        for (int x = wa.x0; x < wa.x1; ++x)
            for (int c = 0; c < 4; ++c) worst = std::max(worst, double(std::abs(a->at(x, y, c) - b->at(x + 9, y + 5, c))));
    EXPECT_LT(worst, 1e-5);
}

TEST(Lattice, TheHashChangesExactlyWhenTheOutputWould)
{
    NodeHarness n("Lattice");
    n.input("in", drawing()).set("point_0_0", "[2, 0]");
    const Hash a = n.hash();
    n.set("box_size", "[10, 10]");  // placement bound: the box parameters count for nothing
    EXPECT_EQ(n.hash(), a);
    n.set("point_0_0", "[3, 0]");
    EXPECT_NE(n.hash(), a);
    n.set("point_0_0", "[2, 0]").set("margin", 12.0);
    EXPECT_NE(n.hash(), a);
}

TEST(Lattice, KeyedPointsInterpolate)
{
    NodeHarness keyed("Lattice"), constant("Lattice");
    keyed.input("in", drawing()).set("point_0_3", "{\"keys\": [[1, [0, 0], \"linear\"], [11, [10, -4], \"linear\"]]}");
    constant.input("in", drawing()).set("point_0_3", "[5, -2]");
    EXPECT_EQ(keyed.hash(6), constant.hash(6));
    EXPECT_EQ(compare(*keyed.evaluate(6), *constant.evaluate(6)).maxAbs, 0.0);
}

TEST(Lattice, AtAProxyItIsTheFullRenderBoxFiltered)
{
    NodeHarness full("Lattice"), half("Lattice");
    for (NodeHarness* n : {&full, &half}) {
        n->input("in", drawing());
        setBox(*n, {16, 8, 76, 56});
        n->set("point_0_3", "[10, -6]").set("point_2_2", "[4, 4]");
    }
    half.proxy(2);
    const Image expected = downsample(*full.evaluate(), 2);
    const double worst = compare(*half.evaluate(), expected).maxAbs;
    // Resampling at half the resolution is not the box filter of the full resampling at the
    // drawing's soft edge (5 pixels wide): within 0.06.
    EXPECT_LT(worst, 0.06);
    std::printf("lattice at proxy 2 against the full render box-filtered: max %.5f\n", worst);
}

TEST(Lattice, APointMovedFarAwayIsAWarpNotAnOverflow)
{
    NodeHarness n("Lattice");
    n.input("in", drawing()).set("point_0_3", "[1e12, -1e12]").set("placement", "box").set("box_size", "[1e15, 1e15]");
    const ImagePtr out = n.evaluate();  // the frame: whatever the lattice does, no more is computed
    EXPECT_TRUE(Box2i({0, 0, W, H}).contains(out->dataWindow()));
}
