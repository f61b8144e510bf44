// Blur: a sampled, normalised Gaussian of sigma pixels in screen space (shared/shadow-model.md,
// "Simplification and blur"). It asks its input for its own reach of overscan, so a shadow that
// leaves the frame stays dark to the edge.
#include "core/gaussian.h"
#include "graph/evaluator.h"
#include "graph/registry.h"

namespace kage {
namespace {

class Blur final : public NodeType {
    const Param<double> sigma_ = add(inPixels(floatParam("sigma", 0, 0, 1000, "standard deviation in pixels; 0 passes the input through")));

public:
    Blur() : NodeType("Blur", 1, "Gaussian blur of all four channels; the data window grows by 4 sigma.")
    {
        addInput({"in", imagePort, false, "the image to blur"});
        addOutput({"out", imagePort, false, "the blurred image"});
    }

    std::optional<int> passThrough(const Context& ctx) const override
    {
        if (ctx.get(sigma_) == 0) return 0;
        return std::nullopt;
    }

    // The output is clipped to the frame plus the overscan asked for, so that is part of the key.
    void hash(const Context& ctx, int output, Hasher& h) const override
    {
        NodeType::hash(ctx, output, h);
        h.append(ctx.overscan());
    }

    int inputOverscan(const Context& ctx, int) const override
    {
        return ctx.overscan() + gaussianRadius(ctx.get(sigma_));
    }

    Result compute(const Context& ctx, int) const override
    {
        const ImagePtr in = ctx.inputImage(0);
        return Result::image(gaussianBlur(*in, ctx.get(sigma_), in->frame().grown(ctx.overscan())));
    }
};

} // namespace

void registerBlur(Registry& r) { r.add(std::make_unique<Blur>()); }

} // namespace kage
