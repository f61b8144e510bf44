#include "core/gaussian.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace kage;
using namespace kage::testing;

namespace {

constexpr int W = 96, H = 64;

// A soft disc with varying colour, a checker of 4-pixel cells (every amount of blur shows on it)
// or a smooth gradient.
Image drawing(bool checker = true)
{
    Image img(Box2i{0, 0, W, H}, Box2i{10, 6, 86, 58});
    for (int y = 6; y < 58; ++y)
        for (int x = 10; x < 86; ++x) {
            const double d = std::hypot((x + 0.5 - 48) / 30.0, (y + 0.5 - 32) / 20.0);
            const float a = float(std::clamp((1.0 - d) * 6.0, 0.0, 1.0));
            const float g = checker ? float((x / 4 + y / 4) % 2) : float(x) / W;
            float* p = img.pixel(x, y);
            p[0] = a * g, p[1] = a * (1 - g), p[2] = a * 0.5f, p[3] = a;
        }
    return img;
}

// A map whose alpha climbs from 0 at the left edge to 1 at the right.
Image ramp()
{
    Image img(Box2i{0, 0, W, H}, Box2i{0, 0, W, H});
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const float a = float((x + 0.5) / W);
            float* p = img.pixel(x, y);
            p[0] = p[1] = p[2] = p[3] = a;
        }
    return img;
}

// The direct per-pixel Gaussian of the local sigma: out(p) = sum over q of g_s(p)(p - q) in(q),
// the sampled, normalised kernel of core/gaussian.h at that pixel's own sigma.
float direct(const Image& in, int x, int y, int c, double s)
{
    if (s <= 0) return in.at(x, y, c);
    const std::vector<float> k = gaussianKernel(s);
    const int r = int(k.size() / 2);
    double sum = 0;
    for (int j = -r; j <= r; ++j)
        for (int i = -r; i <= r; ++i) sum += double(k[size_t(i + r)]) * k[size_t(j + r)] * in.at(x + i, y + j, c);
    return float(sum);
}

} // namespace

TEST(LocalBlur, OffItPassesTheInputThrough)
{
    NodeHarness n("LocalBlur");
    n.input("in", drawing()).set("sigma", 0.0).set("region1", "true").set("region1_sigma", 0.0);
    EXPECT_EQ(n.hash(), n.inputHash("in"));
    EXPECT_EQ(compare(*n.evaluate(), drawing()).maxAbs, 0.0);
    EXPECT_EQ(n.computeCount(), 0);
}

TEST(LocalBlur, AConstantSigmaIsBlurToTheBit)
{
    NodeHarness blur("Blur");
    blur.input("in", drawing()).set("sigma", 3.0);
    const ImagePtr expected = blur.evaluate();
    NodeHarness plain("LocalBlur");
    plain.input("in", drawing()).set("sigma", 3.0);
    NodeHarness mapped("LocalBlur");  // a map of alpha 1 everywhere
    mapped.input("in", drawing()).input("map", filled(W, H, {0, 0, W, H}, 1, 1, 1, 1)).set("sigma", 3.0);
    for (NodeHarness* n : {&plain, &mapped}) {
        const ImagePtr out = n->evaluate();
        EXPECT_EQ(out->dataWindow(), expected->dataWindow());
        EXPECT_EQ(compare(*out, *expected).maxAbs, 0.0);
    }
}

TEST(LocalBlur, AVaryingSigmaIsHeldToTheDirectGaussianOfTheLocalSigma)
{
    // sigma climbs from 0 to 8 across the frame.
    NodeHarness n("LocalBlur");
    n.input("in", drawing()).input("map", ramp()).set("sigma", 8.0);
    const ImagePtr out = n.evaluate();
    const Image in = drawing();
    double worst = 0, sum = 0;
    long count = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double s = 8.0 * (x + 0.5) / W;
            for (int c = 0; c < 4; ++c) {
                const double e = std::abs(out->at(x, y, c) - direct(in, x, y, c, s));
                worst = std::max(worst, e);
                sum += e;
                ++count;
            }
        }
    // The stated tolerance (nodes/local_blur.cpp): the mix of two rungs 2^(1/4) apart is within
    // 0.008 of the direct Gaussian at any pixel, of an image whose values span 0 to 1.
    EXPECT_LT(worst, 0.008);
    EXPECT_LT(sum / double(count), 0.002);
    std::printf("local blur against the direct Gaussian: max %.5f, mean %.6f\n", worst, sum / double(count));
}

TEST(LocalBlur, AnEllipseSetsItsOwnSigmaAndFadesIntoTheRest)
{
    // Blurred by 4 everywhere but a sharp ellipse about (30, 32), radii 12 x 10, fading over 6 px.
    NodeHarness n("LocalBlur");
    n.input("in", drawing()).set("sigma", 4.0).set("region1", "true").set("region1_center", "[30, 32]");
    n.set("region1_radius", "[12, 10]").set("region1_sigma", 0.0).set("region1_falloff", 6.0);
    NodeHarness blur("Blur");
    blur.input("in", drawing()).set("sigma", 4.0);
    const ImagePtr out = n.evaluate(), blurred = blur.evaluate();
    const Image in = drawing();
    int inside = 0, outside = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double d = std::hypot((x + 0.5 - 30) / 12, (y + 0.5 - 32) / 10);
            for (int c = 0; c < 4; ++c) {
                if (d <= 1) {
                    ASSERT_EQ(out->at(x, y, c), in.at(x, y, c)) << x << ", " << y;  // sigma 0: the input itself
                    ++inside;
                } else if (d > 1 + 6.0 / 10 + 1e-9) {
                    ASSERT_EQ(out->at(x, y, c), blurred->at(x, y, c)) << x << ", " << y;  // the top rung: Blur
                    ++outside;
                }
            }
        }
    EXPECT_GT(inside, 1000);
    EXPECT_GT(outside, 10000);
}

TEST(LocalBlur, TheHashChangesExactlyWhenTheOutputWould)
{
    NodeHarness n("LocalBlur");
    n.input("in", drawing()).set("sigma", 2.0);
    const Hash base = n.hash();
    n.set("region1_sigma", 5.0).set("region1_center", "[10, 10]");  // a disabled region: no change
    EXPECT_EQ(n.hash(), base);
    n.set("region1", "true");
    const Hash region = n.hash();
    EXPECT_NE(region, base);
    n.set("region1_falloff", 3.0);
    EXPECT_NE(n.hash(), region);
    n.set("region1", "false").set("sigma", 0.0);
    n.input("map", ramp());  // sigma 0: the map scales nothing, and the node passes through
    EXPECT_EQ(n.hash(), n.inputHash("in"));
    n.set("sigma", 2.0);
    EXPECT_NE(n.hash(), base);  // now the map counts
    EXPECT_EQ(n.computeCount(), 0);
}

TEST(LocalBlur, KeyedSigmasInterpolate)
{
    NodeHarness keyed("LocalBlur");
    keyed.input("in", drawing()).set("sigma", "{\"keys\": [[1, 0, \"linear\"], [11, 6, \"linear\"]]}");
    NodeHarness constant("LocalBlur");
    constant.input("in", drawing()).set("sigma", 3.0);
    EXPECT_EQ(keyed.hash(6), constant.hash(6));
    EXPECT_EQ(compare(*keyed.evaluate(6), *constant.evaluate(6)).maxAbs, 0.0);
}

TEST(LocalBlur, AtAProxyItIsTheFullRenderBoxFiltered)
{
    NodeHarness full("LocalBlur"), half("LocalBlur");
    for (NodeHarness* n : {&full, &half}) {
        n->input("in", drawing(false)).input("map", ramp()).set("sigma", 6.0).set("region1", "true");
        n->set("region1_center", "[60, 30]").set("region1_radius", "[14, 12]").set("region1_sigma", 1.0).set("region1_falloff", 8.0);
    }
    half.proxy(2);
    const Image expected = downsample(*full.evaluate(), 2);
    const ImagePtr got = half.evaluate();
    EXPECT_EQ(got->frame(), expected.frame());
    // A blur at half the sigma of the box-filtered image is not the box filter of the blur where
    // the sigma is small and the edge hard (Blur's own differ by 0.12 at sigma 0.5 on a 4-pixel
    // checker): on the smooth drawing, within 0.03.
    const double worst = compare(*got, expected).maxAbs;
    EXPECT_LT(worst, 0.03);
    std::printf("local blur at proxy 2 against the full render box-filtered: max %.5f\n", worst);
}

TEST(LocalBlur, APolygonSetsItsOwnSigmaInsideAndFadesOverItsFalloff)
{
    // A triangle crisp inside a 4-pixel blur, fading over 5 pixels.
    NodeHarness n("LocalBlur");
    n.input("in", drawing()).set("sigma", 4.0).set("region2", "true").set("region2_shape", "polygon");
    n.set("region2_points", "20,10 70,14 40,50").set("region2_sigma", 0.0).set("region2_falloff", 5.0);
    NodeHarness blur("Blur");
    blur.input("in", drawing()).set("sigma", 4.0);
    const ImagePtr out = n.evaluate(), blurred = blur.evaluate();
    const Image in = drawing();
    // Inside (barycentric test) and beyond the falloff (distance to the edges, written out).
    const auto edgeDistance = [](double x, double y) {
        const double p[3][2] = {{20, 10}, {70, 14}, {40, 50}};
        double best = 1e9;
        for (int i = 0; i < 3; ++i) {
            const double* a = p[i];
            const double* b = p[(i + 1) % 3];
            const double ex = b[0] - a[0], ey = b[1] - a[1];
            const double t = std::clamp(((x - a[0]) * ex + (y - a[1]) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
            best = std::min(best, std::hypot(x - a[0] - t * ex, y - a[1] - t * ey));
        }
        return best;
    };
    const auto inside = [](double x, double y) {
        const auto side = [&](double ax, double ay, double bx, double by) { return (bx - ax) * (y - ay) - (by - ay) * (x - ax); };
        const double s1 = side(20, 10, 70, 14), s2 = side(70, 14, 40, 50), s3 = side(40, 50, 20, 10);
        return (s1 > 0 && s2 > 0 && s3 > 0) || (s1 < 0 && s2 < 0 && s3 < 0);
    };
    int in_ = 0, out_ = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double px = x + 0.5, py = y + 0.5;
            for (int c = 0; c < 4; ++c) {
                if (inside(px, py) && edgeDistance(px, py) > 1e-6) {
                    ASSERT_EQ(out->at(x, y, c), in.at(x, y, c)) << x << ", " << y;
                    ++in_;
                } else if (!inside(px, py) && edgeDistance(px, py) > 5 + 1e-6) {
                    ASSERT_EQ(out->at(x, y, c), blurred->at(x, y, c)) << x << ", " << y;
                    ++out_;
                }
            }
        }
    EXPECT_GT(in_, 2000);
    EXPECT_GT(out_, 10000);
}

TEST(LocalBlur, ABadPolygonNamesItsParameter)
{
    NodeHarness n("LocalBlur");
    n.input("in", drawing()).set("sigma", 2.0).set("region1", "true").set("region1_shape", "polygon");
    n.set("region1_points", "1,2 3,4");
    EXPECT_NE(errorMessage([&] { n.evaluate(); }).find("parameter 'region1_points': '1,2 3,4' holds 4 numbers: a polygon is 3 to 16 corners"),
              std::string::npos)
        << errorMessage([&] { n.evaluate(); });
    n.set("region1_points", "1,2 3,x 5,6");
    EXPECT_NE(errorMessage([&] { n.evaluate(); }).find("'x' is not a coordinate"), std::string::npos);
}
