#include "exposure.h"

#include <kage/graph/evaluator.h>
#include <kage/graph/node_type.h>

#include <cmath>

namespace {

using namespace kage;

class Exposure final : public NodeType {
    // Declared once: compute() reads it through this handle, typed, never by its name.
    const Param<double> stops_ = add(floatParam("stops", 0, -20, 20, "exposure change in stops"));

public:
    Exposure() : NodeType("Exposure", 1, "Scales scene-linear RGB by 2^stops; alpha is kept.")
    {
        addInput({"in", imagePort, false, "a premultiplied image"});
        addOutput({"out", imagePort, false, "the image, brighter or darker"});
    }

    // At 0 stops the node is its input: same hash, nothing computed or cached twice.
    std::optional<int> passThrough(const Context& ctx) const override
    {
        if (ctx.get(stops_) == 0) return 0;
        return std::nullopt;
    }

    Result compute(const Context& ctx, int) const override
    {
        const ImagePtr in = ctx.inputImage(0);
        const float gain = float(std::exp2(ctx.get(stops_)));
        Image out = in->windowed(in->dataWindow());
        const Box2i w = out.dataWindow();
        for (int y = w.y0; y < w.y1; ++y) {
            float* p = out.row(y);
            for (int x = w.x0; x < w.x1; ++x, p += 4)
                for (int c = 0; c < 3; ++c) p[c] *= gain;
        }
        return Result::image(std::move(out));
    }
};

} // namespace

std::unique_ptr<kage::NodeType> makeExposureNode() { return std::make_unique<Exposure>(); }
