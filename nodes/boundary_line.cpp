// BoundaryLine: the paper's "boundary emphasis" (its future work): a line drawn along a shadow's
// edge, as cel shadows are often inked. The edge is the alpha's 0.5 level set, measured by exact
// signed distance sd (core/distance.h, negative inside). The line is the band of sd in [lo, hi]:
// inside [-width, 0], centred [-width/2, width/2], outside [0, width]; a pixel's coverage is the
// length of [sd - 1/2, sd + 1/2] within the band, which is a box filter of the band across the
// edge: anti-aliased, exact for a straight edge, and integrating to `width` across it, so a line's
// area is its length times its width at any resolution (width is in pixels, divided under a
// proxy like every pixel parameter).
//
// `where` keeps the line only at the contact, the part of the edge within `contact_distance` of
// the character (its alpha's 0.5 level, by exact distance), or only on the far side, the rest;
// the two are complements (their lines add up to the whole one), with a one-pixel anti-aliased
// seam. The line, (color c s, c s) for coverage c and strength s, goes over the shadow, or comes
// alone (`line_only`).
#include "core/distance.h"
#include "core/parallel.h"
#include "graph/evaluator.h"
#include "graph/registry.h"

#include <algorithm>
#include <cmath>

namespace kage {
namespace {

// In the order of the parameters' choices.
enum class Placement { Inside, Centered, Outside };
enum class Where { All, Contact, Far };

constexpr int kIn = 0, kCharacter = 1;

class BoundaryLine final : public NodeType {
    const Param<double> width_ = add("line", inPixels(floatParam("width", 0, 0, 1000, "the line's width in pixels; 0 draws no line (the input passes through)")));
    const Param<double> strength_ = add("line", floatParam("strength", 1, 0, 1, "the line's opacity: 0 draws no line"));
    const Param<Vec3> color_ = add("line", colorParam("color", {0, 0, 0}, "the line's colour (scene-linear)"));
    const Param<Placement> placement_ =
        add("line", enumParam("placement", {"inside", "centered", "outside"}, Placement::Inside, "where the line lies: inside the edge, centred on it, or outside it"));
    const Param<bool> lineOnly_ = add("line", boolParam("line_only", false, "the line alone, not over the shadow"));
    const Param<Where> where_ = add("contact", enumParam("where", {"all", "contact", "far"}, Where::All,
                                                          "the whole edge, only where the shadow meets the character (within contact_distance "
                                                          "of it), or only its far side (the rest); contact and far need the character input"));
    const Param<double> contact_ = add("contact", inPixels(floatParam("contact_distance", 8, 0, 1000, "how near the character (its alpha's edge) a part of the line counts as the contact, pixels")));

public:
    BoundaryLine()
        : NodeType("BoundaryLine", 1,
                   "Draws a line along a shadow's edge (the paper's boundary emphasis): a width inside, centred on or outside the edge, "
                   "anti-aliased; optionally only where the shadow meets the character, or only away from it.")
    {
        addInput({"in", imagePort, false, "the shadow layer (premultiplied); the line follows its alpha's 0.5 level"});
        addInput({"character", imagePort, true, "the character layer, for where = contact or far (its alpha)"});
        addOutput({"out", imagePort, false, "the line over the shadow, or the line alone"});
    }

    std::optional<int> passThrough(const Context& ctx) const override
    {
        if (!drawn(ctx) && !ctx.get(lineOnly_)) return kIn;
        return std::nullopt;
    }

    // What the line needs around the region, in steps of 16 pixels: a drag of the width asks
    // the shadow for the same region until it passes a step, so the shadow comes from the cache.
    Box2i inputRegion(const Context& ctx, int input) const override
    {
        if (!drawn(ctx)) return input == kIn ? ctx.region() : Box2i{};
        if (input == kIn) return ctx.region().grown(stepped(edgeDistanceReach(range(ctx))));
        return ctx.get(where_) == Where::All ? Box2i{} : ctx.region().grown(stepped(contactReach(ctx)));
    }

    Result compute(const Context& ctx, int) const override
    {
        const ImagePtr in = ctx.inputImage(kIn);
        const bool over = !ctx.get(lineOnly_);
        if (!drawn(ctx)) return Result::image(Image(in->frame(), Box2i{}));  // the line alone, with nothing to draw
        const Where where = ctx.get(where_);
        if (where != Where::All && !ctx.connected(kCharacter))
            ctx.fail("where = " + std::string(where == Where::Contact ? "contact" : "far") + " needs the character input connected");
        // Named copies, not structured bindings: a lambda below uses them, which clang's C++20
        // does not allow of a binding.
        const std::pair<double, double> edges = band(ctx);
        const double lo = edges.first, hi = edges.second;
        // The line covers pixels whose centres lie within hi + 1/2 of the edge, which lies inside
        // the input's data window: up to ceil(hi) pixels beyond it.
        const Box2i win = intersect(in->dataWindow().grown(int(std::ceil(std::max(hi, 0.0)))), ctx.region());
        const Box2i outWin = over ? unite(win, intersect(in->dataWindow(), ctx.region())) : win;
        Image out(in->frame(), outWin);
        if (win.empty()) return Result::image(over ? in->windowed(outWin) : std::move(out));
        const EdgeDistances edge = edgeDistances(*in, win, range(ctx));
        const std::vector<float> near = where == Where::All ? std::vector<float>{} : contactWeights(ctx, win);
        const Vec3 colour = ctx.get(color_);
        const float strength = float(ctx.get(strength_));
        kage::parallelFor(outWin.y0, outWin.y1, [&](int y) {
            for (int x = outWin.x0; x < outWin.x1; ++x) {
                float* p = out.pixel(x, y);
                float c = 0;
                if (win.contains(x, y)) {
                    const size_t i = size_t(y - win.y0) * size_t(win.width()) + size_t(x - win.x0);
                    const double sd = edge.distance[i];
                    c = float(std::clamp(std::min(hi, sd + 0.5) - std::max(lo, sd - 0.5), 0.0, 1.0)) * strength;
                    if (where == Where::Contact) c *= near[i];
                    else if (where == Where::Far) c *= 1 - near[i];
                }
                const float* s = over && in->dataWindow().contains(x, y) ? in->pixel(x, y) : nullptr;
                for (int ch = 0; ch < 3; ++ch) p[ch] = float(colour[size_t(ch)]) * c + (s ? s[ch] * (1 - c) : 0);
                p[3] = c + (s ? s[3] * (1 - c) : 0);
            }
        });
        return Result::image(std::move(out));
    }

private:
    static int stepped(int reach) { return (reach + 15) / 16 * 16; }
    int contactReach(const Context& ctx) const { return int(std::ceil(ctx.get(contact_))) + 2; }

    bool drawn(const Context& ctx) const { return ctx.get(width_) > 0 && ctx.get(strength_) > 0; }

    // The band of signed distance the line covers.
    std::pair<double, double> band(const Context& ctx) const
    {
        const double w = ctx.get(width_);
        switch (ctx.get(placement_)) {
        case Placement::Inside: return {-w, 0.0};
        case Placement::Centered: return {-w / 2, w / 2};
        case Placement::Outside: break;
        }
        return {0.0, w};
    }

    // The distances wanted right: up to the band's far side and the pixel beyond it.
    double range(const Context& ctx) const
    {
        const auto [lo, hi] = band(ctx);
        return std::max(-lo, hi) + 1;
    }

    // Per pixel of `win`: 1 at the contact (within contact_distance of the character's alpha
    // >= 0.5), 0 beyond it, over one pixel between (the distance from pixel centres).
    std::vector<float> contactWeights(const Context& ctx, const Box2i& win) const
    {
        const double reach = ctx.get(contact_);
        const Box2i area = win.grown(contactReach(ctx));
        const ImagePtr character = ctx.inputImage(kCharacter, ctx.frame(), ctx.region().grown(stepped(contactReach(ctx))));
        const int w = area.width(), h = area.height();
        std::vector<char> feature(size_t(w) * size_t(h));
        for (int y = area.y0; y < area.y1; ++y)
            for (int x = area.x0; x < area.x1; ++x) feature[size_t(y - area.y0) * size_t(w) + size_t(x - area.x0)] = character->at(x, y, 3) >= 0.5f;
        const PooledVector<double> d = distanceTransform(feature, w, h);
        std::vector<float> out(size_t(win.width()) * size_t(win.height()));
        for (int y = win.y0; y < win.y1; ++y)
            for (int x = win.x0; x < win.x1; ++x)
                out[size_t(y - win.y0) * size_t(win.width()) + size_t(x - win.x0)] =
                    float(std::clamp(reach + 0.5 - d[size_t(y - area.y0) * size_t(w) + size_t(x - area.x0)], 0.0, 1.0));
        return out;
    }
};

} // namespace

void registerBoundaryLine(Registry& r) { r.add(std::make_unique<BoundaryLine>()); }

} // namespace kage
