// Checker: an opaque checkerboard background, for judging transparency.
#include "core/parallel.h"
#include "graph/evaluator.h"
#include "graph/registry.h"

namespace kage {
namespace {

class Checker final : public NodeType {
public:
    Checker() : NodeType("Checker", 1, "A checkerboard of two opaque colours, for judging transparency.")
    {
        addOutput({"out", imagePort, false, "the checkerboard"});
        addParam(colorParam("color1", {0.18, 0.18, 0.18}, "scene-linear RGB of the square at the top-left"));
        addParam(colorParam("color2", {0.5, 0.5, 0.5}, "scene-linear RGB of the other squares"));
        addParam(inPixels(intParam("size", 32, 1, 4096, "square size in pixels")));
        addParam(inPixels(intParam("width", 1920, 1, 16384, "frame width in pixels")));
        addParam(inPixels(intParam("height", 1080, 1, 16384, "frame height in pixels")));
    }

    Result compute(const Context& ctx, int) const override
    {
        const Box2i frame{0, 0, ctx.getInt("width"), ctx.getInt("height")};
        const Value c1 = ctx.param("color1"), c2 = ctx.param("color2");
        const int size = ctx.getInt("size");
        Image out = Image::uninitialized(frame, frame);
        kage::parallelFor(0, frame.y1, [&](int y) {
            float* o = out.row(y);
            for (int x = 0; x < frame.x1; ++x, o += 4) {
                const Value& c = ((x / size + y / size) % 2 == 0) ? c1 : c2;
                o[0] = float(c.v[0]);
                o[1] = float(c.v[1]);
                o[2] = float(c.v[2]);
                o[3] = 1;
            }
        });
        return Result::image(std::move(out));
    }
};

} // namespace

void registerChecker(Registry& r) { r.add(std::make_unique<Checker>()); }

} // namespace kage
