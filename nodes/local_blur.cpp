// LocalBlur: a Gaussian blur whose sigma varies over the image (the paper's "local blurring", its
// future work; docs/shadow-extensions.md, "Local blur"). The sigma at a pixel is `sigma`, times the
// alpha of the optional `map` input where it is connected, then blended, region by region, toward
// each enabled ellipse's own sigma: fully inside it, fading to nothing over `falloff` pixels beyond
// it. So a shadow can be soft at the head and crisp under the feet, or softened only where it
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
#include "graph/evaluator.h"
#include "graph/registry.h"

#include <algorithm>
#include <array>
#include <cmath>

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

struct Region {
    Param<bool> enabled;
    Param<Vec2> center, radius;
    Param<double> sigma, falloff;
};

class LocalBlur final : public NodeType {
    const Param<double> sigma_ = add(
        "local blur", inPixels(floatParam("sigma", 0, 0, 1000, "the sigma outside the regions, in pixels (times the map's alpha where the map is connected)")));
    std::array<Region, regionCount> regions_;

public:
    LocalBlur() : NodeType("LocalBlur", 1, "A Gaussian blur whose sigma varies over the image: from a map's alpha, and ellipses with their own sigma and a soft edge.")
    {
        addInput({"in", imagePort, false, "the image to blur"});
        addInput({"map", imagePort, true, "where connected, its alpha scales sigma pixel by pixel (0: sharp, 1: sigma)"});
        addOutput({"out", imagePort, false, "the image blurred by the local sigma"});
        for (int i = 0; i < regionCount; ++i) {
            const std::string n = "region" + std::to_string(i + 1);
            Region& r = regions_[size_t(i)];
            r.enabled = add("local blur", boolParam(n, false, "whether ellipse " + std::to_string(i + 1) + " sets its own sigma"));
            r.center = add("local blur", inPixels(vec2Param(n + "_center", {0, 0}, "the ellipse's centre, in the frame's pixels")));
            r.radius = add("local blur", inPixels(vec2Param(n + "_radius", {100, 100}, "the ellipse's radii in x and y, in pixels")));
            r.sigma = add("local blur", inPixels(floatParam(n + "_sigma", 0, 0, 1000, "the sigma inside the ellipse, in pixels")));
            r.falloff = add("local blur", inPixels(floatParam(n + "_falloff", 20, 0, 10000,
                                                               "pixels beyond the ellipse (along its smaller radius) over which its sigma fades into the one around it")));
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
            const Vec2 c = ctx.get(r.center), rad = ctx.get(r.radius);
            h.append(c[0]).append(c[1]).append(rad[0]).append(rad[1]).append(ctx.get(r.sigma)).append(ctx.get(r.falloff));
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
    // The sigma at every pixel of `win`, row by row.
    PooledVector<double> sigmaField(const Context& ctx, const Box2i& win) const
    {
        PooledVector<double> field(size_t(win.area()));
        const double base = ctx.get(sigma_);
        ImagePtr map = ctx.connected(1) ? ctx.inputImage(1) : nullptr;
        struct Ellipse {
            double cx, cy, rx, ry, sigma, softness;
        };
        std::vector<Ellipse> ellipses;
        for (const Region& r : regions_) {
            if (!ctx.get(r.enabled)) continue;
            const Vec2 c = ctx.get(r.center), rad = ctx.get(r.radius);
            const double rx = std::max(rad[0], 1e-3), ry = std::max(rad[1], 1e-3);
            // The falloff as a distance in the ellipse's normalised radius.
            ellipses.push_back({c[0], c[1], rx, ry, ctx.get(r.sigma), ctx.get(r.falloff) / std::min(rx, ry)});
        }
        kage::parallelFor(win.y0, win.y1, [&](int y) {
            double* f = field.data() + size_t(y - win.y0) * size_t(win.width());
            for (int x = win.x0; x < win.x1; ++x) {
                double s = map ? base * std::clamp(double(map->at(x, y, 3)), 0.0, 1.0) : base;
                for (const Ellipse& e : ellipses) {
                    const double dx = (x + 0.5 - e.cx) / e.rx, dy = (y + 0.5 - e.cy) / e.ry;
                    const double d = std::sqrt(dx * dx + dy * dy);
                    double t = d <= 1 ? 0 : e.softness > 0 ? std::min((d - 1) / e.softness, 1.0) : 1;
                    const double inside = 1 - t * t * (3 - 2 * t);  // smoothstep from the edge out
                    s += inside * (e.sigma - s);
                }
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

void registerLocalBlur(Registry& r) { r.add(std::make_unique<LocalBlur>()); }

} // namespace kage
