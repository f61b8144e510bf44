// Shape: a rectangle or an ellipse of `size` about `center`, turned `rotation` degrees
// counter-clockwise as seen, in `color` at `opacity`, premultiplied: (color o a, o a) for an
// opacity o and a coverage a, or 1 - a inverted. It is drawn over a frame of width x height, or
// the `format` input's frame. The edge is the outline under a box filter w = max(softness, 1)
// pixels wide across it: the coverage goes from 0 to 1 over w pixels centred on the outline, so a
// softness of 0 leaves one pixel of anti-aliasing. In the shape's own axes (u, v), half = size / 2:
//   rectangle: a = overlap(u) overlap(v), overlap(u) = |[u - w/2, u + w/2] n [-half.u, half.u]| / w:
//              separable, area preserving, and exact pixel coverage for an axis-aligned hard edge
//   ellipse:   a = clamp(1/2 - d / w, 0, 1), d = k0 (k0 - 1) / k1 the signed distance estimate of
//              Inigo Quilez ("Ellipse - distance estimation"), k0 = |q / half|, k1 = |q / half^2|,
//              exact for a circle
// The data window is the shape's bounds grown by w / 2, within the area asked for; inverted, the
// whole area.
#include "core/parallel.h"
#include "graph/registry.h"
#include "nodes/generator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace kage {
namespace {

// In the order of the type parameter's choices.
enum class Kind { Rectangle, Ellipse };

// The outline, prepared once from the parameters.
struct Outline {
    Kind kind = Kind::Rectangle;
    double cx = 0, cy = 0;      // centre
    double hu = 0, hv = 0;      // half size, in the shape's axes
    double cos = 1, sin = 0;    // of the rotation
    double w = 1;               // the edge filter's width
    bool empty() const { return !(hu > 0 && hv > 0); }

    // The coverage at a pixel centre.
    double coverage(double x, double y) const
    {
        const double dx = x - cx, dy = y - cy;
        const double u = dx * cos - dy * sin, v = dx * sin + dy * cos;
        if (kind == Kind::Rectangle) return overlap(u, hu) * overlap(v, hv);
        const double k0 = std::hypot(u / hu, v / hv), k1 = std::hypot(u / (hu * hu), v / (hv * hv));
        const double d = k1 > 0 ? k0 * (k0 - 1) / k1 : -std::min(hu, hv);
        return std::clamp(0.5 - d / w, 0.0, 1.0);
    }
    double overlap(double u, double half) const
    {
        return std::max(0.0, std::min(u + w / 2, half) - std::max(u - w / 2, -half)) / w;
    }

    // The pixels of `area` the coverage can reach.
    Box2i bounds(const Box2i& area) const
    {
        if (empty()) return {};
        const double c = std::abs(cos), s = std::abs(sin);
        double eu, ev;
        if (kind == Kind::Rectangle) {
            const double gu = hu + w / 2, gv = hv + w / 2;
            eu = gu * c + gv * s, ev = gu * s + gv * c;
        } else {
            eu = std::hypot(hu * c, hv * s) + w / 2, ev = std::hypot(hu * s, hv * c) + w / 2;
        }
        return pixelsCentredIn(cx - eu, cy - ev, cx + eu, cy + ev, area);
    }
};

class Shape final : public NodeType {
    const Param<Kind> type_ = add(enumParam("type", {"rectangle", "ellipse"}, Kind::Rectangle, "the outline"));
    const Param<Vec2> center_ = add(inPixels(vec2Param("center", {960, 540}, "the shape's centre in pixels (x right, y down)")));
    const Param<Vec2> size_ = add(inPixels(vec2Param("size", {400, 300}, "full width and height in pixels, before rotation")));
    const Param<double> rotation_ = add(floatParam("rotation", 0, -36000, 36000, "degrees, counter-clockwise as seen"));
    const Param<double> softness_ = add(inPixels(floatParam("softness", 0, 0, 100000, "width in pixels of the edge, centred on the outline; 0 anti-aliases over one pixel")));
    const Param<Vec3> color_ = add(colorParam("color", {1, 1, 1}, "scene-linear RGB (unpremultiplied)"));
    const Param<double> opacity_ = add(floatParam("opacity", 1, 0, 1, "the alpha inside the shape"));
    const Param<bool> invert_ = add(boolParam("invert", false, "fill outside the shape instead of inside"));
    const Param<int> width_ = add(inPixels(intParam("width", 1920, 1, 16384, "frame width in pixels, when no format input is connected")));
    const Param<int> height_ = add(inPixels(intParam("height", 1080, 1, 16384, "frame height in pixels, when no format input is connected")));

public:
    Shape() : NodeType("Shape", 1, "A rectangle or an ellipse with an anti-aliased, optionally soft edge, premultiplied; or its inverse.")
    {
        addInput({"format", imagePort, true, "gives the frame (its pixels are not used); unconnected, width x height", true});
        addOutput({"out", imagePort, false, "the shape"});
    }

    // Only the format input's frame is read: its pixels are never asked for.
    Box2i inputRegion(const Context&, int) const override { return {}; }
    Box2i format(const Context& ctx) const override { return generatorFrame(ctx, 0, width_, height_); }

    Result compute(const Context& ctx, int) const override
    {
        const Box2i frame = generatorFrame(ctx, 0, width_, height_);
        const Box2i area = ctx.region();
        const Outline shape = outline(ctx);
        const bool invert = ctx.get(invert_);
        const Vec3 c = ctx.get(color_);
        const float o = float(ctx.get(opacity_));
        const float px[4] = {float(c[0]) * o, float(c[1]) * o, float(c[2]) * o, o};
        Image out = Image::uninitialized(frame, o == 0 ? Box2i{} : invert ? area : shape.bounds(area));
        const Box2i win = out.dataWindow();
        kage::parallelFor(win.y0, win.y1, [&](int y) {
            float* d = out.row(y);
            for (int x = win.x0; x < win.x1; ++x, d += 4) {
                const double a = shape.empty() ? 0 : shape.coverage(x + 0.5, y + 0.5);
                const float k = float(invert ? 1 - a : a);
                for (int i = 0; i < 4; ++i) d[i] = px[i] * k;
            }
        });
        return Result::image(std::move(out));
    }

private:
    Outline outline(const Context& ctx) const
    {
        Outline s;
        s.kind = ctx.get(type_);
        const Vec2 centre = ctx.get(center_), size = ctx.get(size_);
        s.cx = centre[0], s.cy = centre[1];
        s.hu = size[0] / 2, s.hv = size[1] / 2;
        const double r = ctx.get(rotation_) * std::numbers::pi / 180;
        s.cos = std::cos(r), s.sin = std::sin(r);
        s.w = std::max(ctx.get(softness_), 1.0);  // at least a pixel of the image drawn, at any proxy
        return s;
    }
};

} // namespace

void registerShape(Registry& r) { r.add(std::make_unique<Shape>()); }

} // namespace kage
