// LocalBlur: a Gaussian blur whose sigma varies over the image (the paper's "local blurring", its
// future work; docs/shadow-extensions.md, "Local blur"). The sigma at a pixel is `sigma`, times the
// alpha of the optional `map` input where it is connected, then blended, region by region, toward
// each enabled region's own sigma (an ellipse, or a polygon of up to 16 corners): fully inside it,
// fading to nothing over `falloff` pixels beyond it. So a shadow can be soft at the head and crisp under the feet, or softened only where it
// crosses a prop.
//
// How: the image is blurred at a ladder of sigmas (the largest the parameters allow, and each
// 2^(1/4) times smaller, down to 0.3, then 0: the image itself) and each pixel takes the two rungs about
// its own sigma, mixed linearly in sigma. That is the layered approach of compositors' variable
// blurs (a stack of uniform blurs, each a constant cost per pixel: core/gaussian.h), and it is held
// to a direct per-pixel Gaussian of the local sigma in tests/nodes/local_blur_test.cpp. A
// field equal to `sigma` everywhere (no region, or a map of alpha 1) is the top rung alone:
// Blur's result to the bit.
#include "core/gaussian.h"
#include "core/hash.h"
#include "core/parallel.h"
#include "nodes/local_blur.h"
#include "graph/evaluator.h"
#include "graph/registry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace kage {
namespace {

constexpr int regionCount = 4;
// Rungs 2^(1/4) apart: the mix of two rungs is then within 0.8 % of the image's range of the
// direct Gaussian (local_blur_test measured 0.43 %); rungs 2^(1/2) apart, half as many, measured
// 1.5 %.
const double rungRatio = std::pow(2.0, 0.25);
// Below this sigma a blur moves a pixel by less than a hundredth of its neighbours' difference: the
// ladder ends at 0 (the image itself) there.
constexpr double smallestRung = 0.3;

enum class Outline { Ellipse, Polygon };

struct Region {
    Param<bool> enabled;
    Param<Outline> shape;
    Param<Vec2> center, radius;
    Param<std::string> points;
    Param<double> sigma, falloff;
};

// Where a region sets its sigma: 1 inside it, falling by a smoothstep to 0 `falloff` pixels
// outside (an ellipse's falloff measured along its smaller radius).
struct RegionShape {
    Outline outline = Outline::Ellipse;
    double cx = 0, cy = 0, rx = 1, ry = 1;
    std::vector<Vec2> corners;
    double sigma = 0, falloff = 0;

    double weight(double x, double y) const
    {
        double outside;  // how far outside, in falloffs
        if (outline == Outline::Ellipse) {
            const double dx = (x - cx) / rx, dy = (y - cy) / ry;
            const double d = std::sqrt(dx * dx + dy * dy);
            const double soft = falloff / std::min(rx, ry);
            outside = d <= 1 ? 0 : soft > 0 ? (d - 1) / soft : 1;
        } else {
            // The distance to the nearest edge, and the crossing rule for inside.
            double best = 1e300;
            bool in = false;
            for (size_t i = 0, j = corners.size() - 1; i < corners.size(); j = i++) {
                const Vec2 &a = corners[j], &b = corners[i];
                const double ex = b[0] - a[0], ey = b[1] - a[1];
                const double len = ex * ex + ey * ey;
                const double t = len > 0 ? std::clamp(((x - a[0]) * ex + (y - a[1]) * ey) / len, 0.0, 1.0) : 0;
                best = std::min(best, std::hypot(x - a[0] - t * ex, y - a[1] - t * ey));
                if ((a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) / (b[1] - a[1]) * ex) in = !in;
            }
            outside = in ? 0 : falloff > 0 ? best / falloff : 1;
        }
        const double t = std::min(outside, 1.0);
        return 1 - t * t * (3 - 2 * t);
    }
};

class LocalBlur final : public NodeType {
    const Param<double> sigma_ = add(
        "local blur", inPixels(floatParam("sigma", 0, 0, 1000, "the sigma outside the regions, in pixels (times the map's alpha where the map is connected)")));
    std::array<Region, regionCount> regions_;

public:
    LocalBlur() : NodeType("LocalBlur", 1, "A Gaussian blur whose sigma varies over the image: from a map's alpha, and ellipses or polygons with their own sigma and a soft edge.")
    {
        addInput({"in", imagePort, false, "the image to blur"});
        addInput({"map", imagePort, true, "where connected, its alpha scales sigma pixel by pixel (0: sharp, 1: sigma)"});
        addOutput({"out", imagePort, false, "the image blurred by the local sigma"});
        for (int i = 0; i < regionCount; ++i) {
            const std::string n = "region" + std::to_string(i + 1);
            Region& r = regions_[size_t(i)];
            r.enabled = add("local blur", boolParam(n, false, "whether region " + std::to_string(i + 1) + " sets its own sigma"));
            r.shape = add("local blur", enumParam(n + "_shape", {"ellipse", "polygon"}, Outline::Ellipse,
                                                  "the region's outline: an ellipse (center, radius) or a polygon (points)"));
            r.center = add("local blur", inPixels(vec2Param(n + "_center", {0, 0}, "the ellipse's centre, in the frame's pixels")));
            r.radius = add("local blur", inPixels(vec2Param(n + "_radius", {100, 100}, "the ellipse's radii in x and y, in pixels")));
            r.points = add("local blur", stringParam(n + "_points", "",
                                                     "the polygon's corners in the frame's pixels, in order: x,y x,y x,y ... (3 to 16 corners)"));
            r.sigma = add("local blur", inPixels(floatParam(n + "_sigma", 0, 0, 1000, "the sigma inside the region, in pixels")));
            r.falloff = add("local blur", inPixels(floatParam(n + "_falloff", 20, 0, 10000,
                                                               "pixels beyond the region (an ellipse's along its smaller radius) over which its sigma fades into the one around it")));
        }
    }

    // The largest sigma any pixel can take: what the input is asked for around a region.
    double reach(const Context& ctx) const
    {
        double s = ctx.get(sigma_);
        for (const Region& r : regions_)
            if (ctx.get(r.enabled)) s = std::max(s, ctx.get(r.sigma));
        return s;
    }

    // What compute reads: a disabled region's values, and the map while sigma is 0, change nothing.
    void hash(const Context& ctx, int output, Hasher& h) const override
    {
        const double sigma = ctx.get(sigma_);
        h.append(name()).append(version()).append(output).append(sigma);
        h.append(ctx.inputHash(0));
        if (sigma > 0 && ctx.connected(1)) h.append("map").append(ctx.inputHash(1));
        for (const Region& r : regions_) {
            if (!ctx.get(r.enabled)) {
                h.append("off");
                continue;
            }
            const RegionShape shape = regionShape(ctx, r);
            h.append(int(shape.outline)).append(shape.sigma).append(shape.falloff);
            if (shape.outline == Outline::Ellipse) h.append(shape.cx).append(shape.cy).append(shape.rx).append(shape.ry);
            for (const Vec2& c : shape.corners) h.append(c[0]).append(c[1]);
        }
    }

    std::optional<int> passThrough(const Context& ctx) const override
    {
        if (reach(ctx) == 0) return 0;
        return std::nullopt;
    }

    Box2i inputRegion(const Context& ctx, int input) const override
    {
        return input == 0 ? ctx.region().grown(gaussianRadius(reach(ctx))) : ctx.region();
    }

    Result compute(const Context& ctx, int) const override
    {
        const ImagePtr in = ctx.inputImage(0);
        const Box2i win = intersect(in->dataWindow().grown(gaussianRadius(reach(ctx))), ctx.region());
        if (win.empty()) return Result::image(Image(in->frame(), Box2i{}));
        const PooledVector<double> field = sigmaField(ctx, win);
        const std::vector<double> rungs = ladder(reach(ctx));

        Image out(in->frame(), win);
        const size_t w = size_t(win.width());
        for (size_t k = 0; k < rungs.size(); ++k) {
            const double below = k > 0 ? rungs[k - 1] : rungs[k], at = rungs[k], above = k + 1 < rungs.size() ? rungs[k + 1] : rungs[k];
            // This rung's weight at a pixel of sigma s: rising from the rung below, falling to the
            // one above (a tent in sigma), 1 at the rung.
            auto weight = [&](double s) -> float {
                if (s < below || s > above) return 0;
                if (s == at) return 1;
                return s < at ? float((s - below) / (at - below)) : float((above - s) / (above - at));
            };
            // The pixels that take this rung: only their box is blurred at its sigma (a rung between
            // two others is needed only where the sigma passes through it, a soft edge's band).
            Box2i used{win.x1, win.y1, win.x0, win.y0};
            for (int y = win.y0; y < win.y1; ++y) {
                const double* s = field.data() + size_t(y - win.y0) * w;
                for (int x = win.x0; x < win.x1; ++x)
                    if (weight(s[x - win.x0]) > 0)
                        used = {std::min(used.x0, x), std::min(used.y0, y), std::max(used.x1, x + 1), std::max(used.y1, y + 1)};
            }
            if (used.empty()) continue;
            Image blurred = at == 0 ? Image() : gaussianBlur(*in, at, used);
            const Image& b = at == 0 ? *in : blurred;
            kage::parallelFor(used.y0, used.y1, [&](int y) {
                const double* s = field.data() + size_t(y - win.y0) * w;
                float* o = out.row(y);
                for (int x = used.x0; x < used.x1; ++x) {
                    const float wt = weight(s[x - win.x0]);
                    if (wt == 0) continue;
                    float* p = o + size_t(x - win.x0) * 4;
                    for (int c = 0; c < 4; ++c) p[c] += wt * b.at(x, y, c);
                }
            });
        }
        return Result::image(std::move(out));
    }

private:
    // A region's outline at this frame, in the pixels of the images (a polygon's corners, written
    // in the frame's pixels, divided by the proxy factor as the other lengths are).
    RegionShape regionShape(const Context& ctx, const Region& r) const
    {
        RegionShape s;
        s.outline = ctx.get(r.shape);
        s.sigma = ctx.get(r.sigma);
        s.falloff = ctx.get(r.falloff);
        if (s.outline == Outline::Ellipse) {
            const Vec2 c = ctx.get(r.center), rad = ctx.get(r.radius);
            s.cx = c[0], s.cy = c[1], s.rx = std::max(std::abs(rad[0]), 1e-3), s.ry = std::max(std::abs(rad[1]), 1e-3);
            return s;
        }
        const std::string name = ctx.type().params()[size_t(r.points.index())].name;
        std::string why;
        if (!parsePolygon(ctx.get(r.points), s.corners, why)) ctx.fail("parameter '" + name + "': " + why);
        for (Vec2& c : s.corners) c = {c[0] / ctx.proxy(), c[1] / ctx.proxy()};
        return s;
    }

    // The sigma at every pixel of `win`, row by row.
    PooledVector<double> sigmaField(const Context& ctx, const Box2i& win) const
    {
        PooledVector<double> field(size_t(win.area()));
        const double base = ctx.get(sigma_);
        ImagePtr map = ctx.connected(1) ? ctx.inputImage(1) : nullptr;
        std::vector<RegionShape> shapes;
        for (const Region& r : regions_)
            if (ctx.get(r.enabled)) shapes.push_back(regionShape(ctx, r));
        kage::parallelFor(win.y0, win.y1, [&](int y) {
            double* f = field.data() + size_t(y - win.y0) * size_t(win.width());
            for (int x = win.x0; x < win.x1; ++x) {
                double s = map ? base * std::clamp(double(map->at(x, y, 3)), 0.0, 1.0) : base;
                for (const RegionShape& e : shapes) s += e.weight(x + 0.5, y + 0.5) * (e.sigma - s);
                f[x - win.x0] = s;
            }
        });
        return field;
    }

    // The rungs, ascending: 0, then from the largest sigma any pixel can take down by rungRatio
    // to smallestRung. They depend on the parameters only, never on the pixels asked for, so a
    // part of the picture is computed as the whole one is there; only the rungs some pixel of
    // the part needs are blurred.
    static std::vector<double> ladder(double top)
    {
        std::vector<double> rungs{top};
        while (rungs.back() / rungRatio >= smallestRung) rungs.push_back(rungs.back() / rungRatio);
        rungs.push_back(0);
        std::reverse(rungs.begin(), rungs.end());
        return rungs;
    }
};

} // namespace

bool parsePolygon(const std::string& text, std::vector<Vec2>& corners, std::string& why)
{
    std::string spaced = text;
    std::replace(spaced.begin(), spaced.end(), ',', ' ');
    std::istringstream in(spaced);
    std::vector<double> v;
    std::string word;
    while (in >> word) {
        char* end = nullptr;
        const double x = std::strtod(word.c_str(), &end);
        if (end == word.c_str() || *end != 0 || !std::isfinite(x) || std::abs(x) > 1e9) {
            why = "'" + word + "' is not a coordinate (the corners are written x,y x,y x,y ...)";
            return false;
        }
        v.push_back(x);
    }
    if (v.size() % 2 != 0 || v.size() < 6 || v.size() > 2 * localBlurMaxCorners) {
        why = "'" + text + "' holds " + std::to_string(v.size()) + " numbers: a polygon is 3 to 16 corners, each x,y (\"x,y x,y x,y\")";
        return false;
    }
    corners.clear();
    for (size_t i = 0; i < v.size(); i += 2) corners.push_back({v[i], v[i + 1]});
    return true;
}

void registerLocalBlur(Registry& r) { r.add(std::make_unique<LocalBlur>()); }

} // namespace kage
