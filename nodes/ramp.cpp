// Ramp: a linear or radial gradient between two colours with alpha, over a frame of width x
// height or the frame of the `format` input. Each pixel is sampled at its centre c:
//   linear: t = clamp((c - p0) . (p1 - p0) / |p1 - p0|^2, 0, 1)
//   radial: t = clamp(|c - center| / radius, 0, 1)
//   out = (1 - s) (color0 alpha0, alpha0) + s (color1 alpha1, alpha1),   s = t, or t^2 (3 - 2t) smooth
// The ends are mixed premultiplied, as Nuke's Ramp and Radial mix RGBA, so a ramp to transparent
// fades without darkening. A vertical linear ramp from the centre of the top row to the centre of
// the bottom row is OpenImageIO's ImageBufAlgo::fill(top, bottom). The data window is the area
// asked for, less what a transparent end leaves zero (beyond p0 or p1, outside the radius).
#include "core/parallel.h"
#include "graph/registry.h"
#include "nodes/generator.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kage {
namespace {

// In the order of the type and falloff parameters' choices.
enum class Kind { Linear, Radial };
enum class Falloff { Linear, Smooth };

// The gradient, prepared once from the parameters.
struct Gradient {
    Kind kind = Kind::Linear;
    Falloff falloff = Falloff::Linear;
    double ox = 0, oy = 0;  // p0, or the centre
    double ax = 0, ay = 0;  // linear: (p1 - p0) / |p1 - p0|^2, so that t = (c - p0) . a
    double radius = 0;
    bool flat = false;      // p0 = p1 or a radius of 0: every pixel is at the far end
    float ends[2][4] = {};  // premultiplied

    double t(double x, double y) const
    {
        if (flat) return 1;
        const double u = kind == Kind::Linear ? (x - ox) * ax + (y - oy) * ay : std::hypot(x - ox, y - oy) / radius;
        return std::clamp(u, 0.0, 1.0);
    }
    float mix(double t) const { return float(falloff == Falloff::Smooth ? t * t * (3 - 2 * t) : t); }

    Box2i bounds(const Box2i& area) const;
};

bool zero(const float* v) { return v[0] == 0 && v[1] == 0 && v[2] == 0 && v[3] == 0; }

// The pixels of `area` whose centres c have gx c.x + gy c.y + g0 > 0: the bounding box of the
// rectangle of centres clipped to that half-plane.
Box2i halfPlane(const Box2i& area, double gx, double gy, double g0)
{
    if (area.empty()) return {};
    const double x[4] = {area.x0 + 0.5, area.x1 - 0.5, area.x1 - 0.5, area.x0 + 0.5};
    const double y[4] = {area.y0 + 0.5, area.y0 + 0.5, area.y1 - 0.5, area.y1 - 0.5};
    constexpr double inf = std::numeric_limits<double>::infinity();
    double x0 = inf, y0 = inf, x1 = -inf, y1 = -inf;
    const auto take = [&](double px, double py) {
        x0 = std::min(x0, px), x1 = std::max(x1, px);
        y0 = std::min(y0, py), y1 = std::max(y1, py);
    };
    for (int i = 0; i < 4; ++i) {
        const int j = (i + 1) % 4;
        const double gi = gx * x[i] + gy * y[i] + g0, gj = gx * x[j] + gy * y[j] + g0;
        if (gi > 0) take(x[i], y[i]);
        if ((gi > 0) != (gj > 0)) {
            const double s = gi / (gi - gj);
            take(x[i] + s * (x[j] - x[i]), y[i] + s * (y[j] - y[i]));
        }
    }
    if (x0 > x1) return {};
    return Box2i{int(std::ceil(x0 - 0.5)), int(std::ceil(y0 - 0.5)), int(std::floor(x1 - 0.5)) + 1, int(std::floor(y1 - 0.5)) + 1};
}

// Where a transparent end leaves the ramp zero, the data window leaves it out.
Box2i Gradient::bounds(const Box2i& area) const
{
    const bool zero0 = zero(ends[0]), zero1 = zero(ends[1]);
    if (flat || (zero0 && zero1)) return zero1 ? Box2i{} : area;
    if (kind == Kind::Radial)  // t > 0 everywhere but the centre; t < 1 inside the radius
        return zero1 ? pixelsCentredIn(ox - radius, oy - radius, ox + radius, oy + radius, area) : area;
    const double o = ox * ax + oy * ay;
    if (zero0) return halfPlane(area, ax, ay, -o);     // t > 0
    if (zero1) return halfPlane(area, -ax, -ay, 1 + o); // t < 1
    return area;
}

class Ramp final : public NodeType {
    const Param<Kind> type_ = add(enumParam("type", {"linear", "radial"}, Kind::Linear, "linear: from p0 to p1; radial: from the centre out to the radius"));
    const Param<Vec2> p0_ = add(inPixels(vec2Param("p0", {0, 0}, "linear: where color0 is, in pixels (x right, y down)")));
    const Param<Vec2> p1_ = add(inPixels(vec2Param("p1", {0, 1080}, "linear: where color1 is, in pixels; the ramp runs along p0 to p1")));
    const Param<Vec2> center_ = add(inPixels(vec2Param("center", {960, 540}, "radial: where color0 is, in pixels")));
    const Param<double> radius_ = add(inPixels(floatParam("radius", 540, 0, 1000000, "radial: the distance in pixels where color1 is reached")));
    const Param<Vec3> color0_ = add(colorParam("color0", {0, 0, 0}, "scene-linear RGB at p0 or the centre (unpremultiplied)"));
    const Param<double> alpha0_ = add(floatParam("alpha0", 1, 0, 1, "opacity at p0 or the centre"));
    const Param<Vec3> color1_ = add(colorParam("color1", {1, 1, 1}, "scene-linear RGB at p1 or the radius and beyond (unpremultiplied)"));
    const Param<double> alpha1_ = add(floatParam("alpha1", 1, 0, 1, "opacity at p1 or the radius and beyond"));
    const Param<Falloff> falloff_ = add(enumParam("falloff", {"linear", "smooth"}, Falloff::Linear, "linear, or smooth: t^2 (3 - 2t), flat at both ends"));
    const Param<int> width_ = add(inPixels(intParam("width", 1920, 1, 16384, "frame width in pixels, when no format input is connected")));
    const Param<int> height_ = add(inPixels(intParam("height", 1080, 1, 16384, "frame height in pixels, when no format input is connected")));

public:
    Ramp() : NodeType("Ramp", 1, "A linear or radial gradient between two colours with alpha, premultiplied.")
    {
        addInput({"format", imagePort, true, "gives the frame (its pixels are not used); unconnected, width x height", true});
        addOutput({"out", imagePort, false, "the gradient"});
    }

    // Only the format input's frame is read: its pixels are never asked for.
    Box2i inputRegion(const Context&, int) const override { return {}; }
    Box2i format(const Context& ctx) const override { return generatorFrame(ctx, 0, width_, height_); }

    Result compute(const Context& ctx, int) const override
    {
        const Box2i frame = generatorFrame(ctx, 0, width_, height_);
        const Box2i area = ctx.region();
        const Gradient g = gradient(ctx);
        Image out = Image::uninitialized(frame, g.bounds(area));
        const Box2i win = out.dataWindow();
        kage::parallelFor(win.y0, win.y1, [&](int y) {
            float* o = out.row(y);
            for (int x = win.x0; x < win.x1; ++x, o += 4) {
                const float s = g.mix(g.t(x + 0.5, y + 0.5));
                for (int k = 0; k < 4; ++k) o[k] = (1 - s) * g.ends[0][k] + s * g.ends[1][k];
            }
        });
        return Result::image(std::move(out));
    }

private:
    Gradient gradient(const Context& ctx) const
    {
        Gradient g;
        g.kind = ctx.get(type_);
        g.falloff = ctx.get(falloff_);
        const Vec3 c[2] = {ctx.get(color0_), ctx.get(color1_)};
        const double a[2] = {ctx.get(alpha0_), ctx.get(alpha1_)};
        for (int e = 0; e < 2; ++e) {
            for (int k = 0; k < 3; ++k) g.ends[e][k] = float(c[e][size_t(k)] * a[e]);
            g.ends[e][3] = float(a[e]);
        }
        if (g.kind == Kind::Radial) {
            const Vec2 centre = ctx.get(center_);
            g.ox = centre[0], g.oy = centre[1];
            g.radius = ctx.get(radius_);
            g.flat = g.radius == 0;
            return g;
        }
        const Vec2 p0 = ctx.get(p0_), p1 = ctx.get(p1_);
        const double dx = p1[0] - p0[0], dy = p1[1] - p0[1], len2 = dx * dx + dy * dy;
        g.ox = p0[0], g.oy = p0[1];
        g.flat = len2 == 0;
        if (!g.flat) g.ax = dx / len2, g.ay = dy / len2;
        return g;
    }
};

} // namespace

void registerRamp(Registry& r) { r.add(std::make_unique<Ramp>()); }

} // namespace kage
