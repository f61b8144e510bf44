// Transform: moves, turns, scales and skews an image about a centre, with a choice of filter and
// black outside. As Nuke's, the order is scale, skew, rotate, translate, about `center`, in the
// frame's pixels (x right, y down; a positive rotation is counter-clockwise as seen).
//
// Consecutive Transforms concatenate: a Transform fed by Transforms multiplies their matrices into
// its own and resamples the first one's input once, with its own filter, so a chain of moves
// filters the pixels once (the Transforms inside the chain compute nothing). The hash is of that
// combined matrix and the source, so a chain and the one Transform it amounts to share a result.
//
// Motion blur: `motion_samples` copies of the image, each transformed by the keyed parameters at a
// time across the shutter (`shutter` degrees of a frame, centred on the frame), averaged.
//
// The resampling is nodes/resample.h's affine one: each output pixel centre mapped back to the
// source, filtered there with the filter scaled by the inverse's stretch.
#include "core/parallel.h"
#include "graph/evaluator.h"
#include "graph/registry.h"
#include "nodes/resample.h"

#include <cmath>
#include <numbers>
#include <vector>

namespace kage {
namespace {

constexpr int kMaxMotionSamples = 64;

class Transform final : public NodeType {
    const Param<Vec2> translate_ = add(inPixels(vec2Param("translate", {0, 0}, "move in pixels: x right, y down")));
    const Param<double> rotate_ = add(floatParam("rotate", 0, -36000, 36000, "degrees, counter-clockwise as seen, about center"));
    const Param<double> scale_ = add(floatParam("scale", 1, 1e-4, 1e4, "uniform scale about center"));
    const Param<Vec2> scaleXY_ = add(vec2Param("scale_xy", {1, 1}, "scale along x and y, times scale"));
    const Param<Vec2> skew_ = add(vec2Param("skew", {0, 0}, "shear: x moves by skew.x times y, then y by skew.y times x (about center)"));
    const Param<Vec2> center_ = add(inPixels(autoDefault(vec2Param("center", {0, 0}, "the point scaled, skewed and rotated about, in pixels; auto: the frame's centre"))));
    const Param<Filter> filter_ = add(enumParam("filter", {"impulse", "bilinear", "cubic", "lanczos3"}, Filter::Cubic, "how pixels are resampled"));
    const Param<int> samples_ = add("motion blur", intParam("motion_samples", 1, 1, kMaxMotionSamples, "images averaged over the shutter; 1: no motion blur"));
    const Param<double> shutter_ = add("motion blur", floatParam("shutter", 180, 0, 360, "shutter angle in degrees of a frame, centred on the frame"));

public:
    Transform() : NodeType("Transform", 1, "Translates, rotates, scales and skews about a centre; consecutive Transforms concatenate into one resampling.")
    {
        addInput({"in", imagePort, false, "the image to move"});
        addOutput({"out", imagePort, false, "the moved image, black outside"});
    }

    // Nothing moves (whatever the centre): the input as it is.
    std::optional<int> passThrough(const Context& ctx) const override
    {
        const Vec2 sxy = ctx.get(scaleXY_);
        const double s = ctx.get(scale_);
        if (ctx.get(translate_) != Vec2{0, 0} || ctx.get(rotate_) != 0 || ctx.get(skew_) != Vec2{0, 0} || s * sxy[0] != 1 || s * sxy[1] != 1 || moving(ctx))
            return std::nullopt;
        return 0;
    }

    void hash(const Context& ctx, int output, Hasher& h) const override
    {
        const Chain c = chain(ctx);
        h.append(name()).append(version()).append(output).append(int(ctx.get(filter_)));
        for (const Affine& m : c.matrices) h.append(m.a).append(m.b).append(m.c).append(m.d).append(m.e).append(m.f);
        h.append(c.source.inputHash(0));
    }

    // What this node's own input takes (a pass-through: the region itself). compute() pulls the
    // chain's source itself, over the region mapped back through the whole chain.
    Box2i inputRegion(const Context& ctx, int) const override
    {
        if (passThrough(ctx)) return ctx.region();
        Box2i r;
        for (double t : times(ctx)) r = unite(r, affineInputRegion(matrix(ctx, ParamsAt(ctx, t)), ctx.get(filter_), ctx.region()));
        return snappedToGrid(r);
    }

    Result compute(const Context& ctx, int) const override
    {
        const Chain c = chain(ctx);
        const ImagePtr in = c.source.inputImage(0, c.source.frame(), sourceRegion(ctx, c));
        // With motion blur, the mean of the samples, each filtered once.
        return Result::image(resampleAffine(*in, c.matrices, ctx.get(filter_), in->frame(), ctx.region()));
    }

private:
    // The matrices (one per shutter sample) from the source's pixels to the output's, and the
    // Transform whose input is the source: this one, or the first of a chain.
    struct Chain {
        std::vector<Affine> matrices;
        Context source;
    };

    bool moving(const Context& ctx) const { return ctx.get(samples_) > 1 && ctx.get(shutter_) > 0; }

    // The sample times across the shutter (the frame alone without motion blur).
    std::vector<double> times(const Context& ctx) const
    {
        if (!moving(ctx)) return {ctx.frame()};
        const int n = ctx.get(samples_);
        const double open = ctx.get(shutter_) / 360.0;
        std::vector<double> t;
        for (int i = 0; i < n; ++i) t.push_back(ctx.frame() + open * ((i + 0.5) / n - 0.5));
        return t;
    }

    // This node's matrix with its parameters as `p` has them (ctx gives the frame for auto centre).
    Affine matrix(const Context& ctx, const ParamSource& p) const
    {
        const Vec2 t = p.get(translate_);
        Vec2 c;
        if (const auto given = p.unlessAuto(center_)) c = *given;
        else {
            const Box2i f = ctx.inputFormat(0);
            c = {0.5 * (f.x0 + f.x1), 0.5 * (f.y0 + f.y1)};
        }
        const double s = p.get(scale_);
        const Vec2 sxy = p.get(scaleXY_), k = p.get(skew_);
        // Counter-clockwise as seen with y down is a negative angle in these coordinates.
        const double a = -p.get(rotate_) * std::numbers::pi / 180.0;
        const Affine shear = Affine{1, 0, 0, k[1], 1, 0} * Affine{1, k[0], 0, 0, 1, 0};
        const Affine rotation{std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0};
        const Affine scale = Affine::scaling(s * sxy[0], s * sxy[1]);
        return Affine::translation(t[0] + c[0], t[1] + c[1]) * rotation * shear * scale * Affine::translation(-c[0], -c[1]);
    }

    // Walks up through the Transforms feeding this one (none motion-blurred, which would need
    // its own samples), multiplying their matrices in at each sample time.
    Chain chain(const Context& ctx) const
    {
        Chain c{{}, ctx};
        const std::vector<double> t = times(ctx);
        for (double ti : t) c.matrices.push_back(matrix(ctx, ParamsAt(ctx, ti)));
        for (auto up = ctx.upstream(0); up && dynamic_cast<const Transform*>(&up->type()) && !moving(*up); up = up->upstream(0)) {
            for (size_t i = 0; i < t.size(); ++i) c.matrices[i] = c.matrices[i] * matrix(*up, ParamsAt(*up, t[i] - ctx.frame() + up->frame()));
            c.source = *up;
        }
        return c;
    }

    // What of the source the region takes: the region mapped back, grown by the filter's reach,
    // out to the grid (resample.h's snappedToGrid: a pan asks for the same region again).
    Box2i sourceRegion(const Context& ctx, const Chain& c) const
    {
        Box2i r;
        for (const Affine& m : c.matrices) r = unite(r, affineInputRegion(m, ctx.get(filter_), ctx.region()));
        return snappedToGrid(r);
    }
};

} // namespace

void registerTransform(Registry& r) { r.add(std::make_unique<Transform>()); }

} // namespace kage
