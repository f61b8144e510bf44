// Shuffle: picks each output channel from an input channel or a constant, as Nuke's Shuffle does
// within RGBA (alpha to all channels to view a matte, say).
#include "core/parallel.h"
#include "graph/evaluator.h"
#include "graph/registry.h"

namespace kage {
namespace {

const std::vector<std::string> sources{"red", "green", "blue", "alpha", "zero", "one"};

int sourceIndex(const std::string& s)
{
    for (size_t i = 0; i < sources.size(); ++i)
        if (sources[i] == s) return int(i);
    return 4;
}

class Shuffle final : public NodeType {
public:
    Shuffle() : NodeType("Shuffle", 1, "Picks each of R, G, B, A from an input channel, zero or one.")
    {
        addInput({"in", imagePort, false, "the image"});
        addOutput({"out", imagePort, false, "the image with its channels rearranged"});
        addParam(enumParam("red", sources, "red", "what the output's R is"));
        addParam(enumParam("green", sources, "green", "what the output's G is"));
        addParam(enumParam("blue", sources, "blue", "what the output's B is"));
        addParam(enumParam("alpha", sources, "alpha", "what the output's A is"));
    }

    std::optional<int> passThrough(const Context& ctx) const override
    {
        if (ctx.getString("red") == "red" && ctx.getString("green") == "green" && ctx.getString("blue") == "blue" &&
            ctx.getString("alpha") == "alpha")
            return 0;
        return std::nullopt;
    }

    Result compute(const Context& ctx, int) const override
    {
        const ImagePtr in = ctx.inputImage(0);
        const int pick[4] = {sourceIndex(ctx.getString("red")), sourceIndex(ctx.getString("green")),
                             sourceIndex(ctx.getString("blue")), sourceIndex(ctx.getString("alpha"))};
        // "one" fills the whole frame; otherwise nothing leaves the input's data window.
        bool fills = false;
        for (int p : pick) fills |= p == 5;
        const Box2i win = fills ? unite(in->frame(), in->dataWindow()) : in->dataWindow();
        Image out = Image::uninitialized(in->frame(), win);
        kage::parallelFor(win.y0, win.y1, [&](int y) {
            float* o = out.row(y);
            for (int x = win.x0; x < win.x1; ++x, o += 4)
                for (int c = 0; c < 4; ++c) o[c] = pick[c] == 5 ? 1.0f : pick[c] == 4 ? 0.0f : in->at(x, y, pick[c]);
        });
        return Result::image(std::move(out));
    }
};

} // namespace

void registerShuffle(Registry& r) { r.add(std::make_unique<Shuffle>()); }

} // namespace kage
