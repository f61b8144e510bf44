// Retime: plays the input at another speed, and holds each drawing for `step` frames (animation
// on twos and threes). The output frame f is first quantised to the start of its hold,
//   q = start + floor((f - start) / step) x step   (q = f when step is 1),
// and shows the input at
//   t = input_start + (q - start) x speed.
// With filter nearest the input frame nearest t is handed on (a pass-through: frames that show
// the same drawing are one result); with blend a fractional t mixes the two input frames around
// it linearly, (1 - w) x in(floor t) + w x in(floor t + 1), w = t - floor t (a frame blend); a
// whole t still passes through. Keyed parameters are read at the output frame f: a keyed speed
// scales (q - start) there, it is not integrated over the frames before.
#include "core/parallel.h"
#include "graph/evaluator.h"
#include "graph/registry.h"

#include <algorithm>
#include <cmath>

namespace kage {
namespace {

// In the order of the filter parameter's choices.
enum class Filter { Nearest, Blend };

// A mapped frame this close to a whole one is that frame: a speed of 1/3 gives 0.9999999999.
constexpr double wholeFrame = 1e-6;

class Retime final : public NodeType {
    const Param<double> speed_ = add(floatParam("speed", 1, -100, 100, "input frames per output frame: 0.5 plays at half speed, -1 backwards"));
    const Param<int> start_ = add(intParam("start", 1, -1000000, 1000000, "the output frame where the retime begins: it shows input_start"));
    const Param<int> inputStart_ = add(intParam("input_start", 1, -1000000, 1000000, "the input frame shown at output frame `start`"));
    const Param<int> step_ = add(intParam("step", 1, 1, 1000, "frames each drawing is held for: 2 animates on twos, 3 on threes"));
    const Param<Filter> filter_ = add(enumParam("filter", {"nearest", "blend"}, Filter::Nearest,
                                                "nearest: the input frame nearest the mapped time; blend: the two around it mixed linearly"));

public:
    Retime() : NodeType("Retime", 1, "Plays the input at another speed and holds each drawing for `step` frames; nearest or blended frames.")
    {
        addInput({"in", imagePort, false, "the image sequence to retime"});
        addOutput({"out", imagePort, false, "the retimed sequence"});
    }

    std::optional<int> passThrough(const Context& ctx) const override
    {
        if (mapping(ctx).weight == 0) return 0;
        return std::nullopt;
    }

    double inputFrame(const Context& ctx, int) const override { return mapping(ctx).frame; }

    // A blend is what it mixes and by how much: the same two input frames at the same weight are
    // one result whatever the output frame and parameters that led there.
    void hash(const Context& ctx, int output, Hasher& h) const override
    {
        const Mapping m = mapping(ctx);
        h.append(name()).append(version()).append(output).append(m.weight);
        h.append(ctx.inputHash(0, m.frame)).append(ctx.inputHash(0, m.frame + 1));
    }

    Result compute(const Context& ctx, int) const override
    {
        const Mapping m = mapping(ctx);
        const ImagePtr a = ctx.inputImage(0, m.frame);
        const ImagePtr b = ctx.inputImage(0, m.frame + 1);
        if (a->frame() != b->frame())
            ctx.fail("input frames " + std::to_string(m.frame) + " and " + std::to_string(m.frame + 1) + " differ in size: they cannot be blended");
        return Result::image(mix(*a, *b, float(m.weight), ctx.region()));
    }

    // Read at frame 0, as every frame range is: the output frames whose mapped time falls inside
    // the input's material, each hold whole.
    std::optional<FrameRange> frameRange(const Context& ctx) const override
    {
        const auto in = ctx.inputFrameRange(0);
        if (!in) return std::nullopt;
        const double d = ctx.get(speed_) * ctx.get(step_);  // input frames per hold
        if (d == 0) return in;  // one input frame shown everywhere
        // Times whose frame is inside the input: rounded for nearest, both neighbours for blend.
        const bool blend = ctx.get(filter_) == Filter::Blend;
        const double lo = blend ? in->first : in->first - 0.5, hi = blend ? in->last : in->last + 0.5 - wholeFrame;
        const double from = (lo - ctx.get(inputStart_)) / d, to = (hi - ctx.get(inputStart_)) / d;
        const double k0 = std::ceil(std::min(from, to) - wholeFrame), k1 = std::floor(std::max(from, to) + wholeFrame);
        if (k0 > k1) return std::nullopt;
        const int step = ctx.get(step_);
        return FrameRange{ctx.frameNumber(ctx.get(start_) + k0 * step, "the retimed range's first frame,"),
                          ctx.frameNumber(ctx.get(start_) + k1 * step + step - 1, "the retimed range's last frame,")};
    }

private:
    // The input frame shown, and the weight of the next one mixed in (0 for none).
    struct Mapping {
        double frame;
        double weight;
    };

    Mapping mapping(const Context& ctx) const
    {
        const double start = ctx.get(start_);
        const int step = ctx.get(step_);
        const double q = step == 1 ? ctx.frame() : start + std::floor((ctx.frame() - start) / step) * step;
        double t = ctx.get(inputStart_) + (q - start) * ctx.get(speed_);
        if (std::abs(t - std::round(t)) < wholeFrame) t = std::round(t);
        if (ctx.get(filter_) == Filter::Nearest) return {std::floor(t + 0.5), 0};
        const double t0 = std::floor(t);
        return {t0, t - t0};
    }

    // (1 - w) a + w b over the union of their data windows, within the region.
    static Image mix(const Image& a, const Image& b, float w, const Box2i& region)
    {
        const Box2i win = intersect(unite(a.dataWindow(), b.dataWindow()), region), wb = intersect(b.dataWindow(), win);
        Image out = Image::uninitialized(a.frame(), win);
        kage::parallelFor(win.y0, win.y1, [&](int y) {
            float* d = out.row(y);
            a.copyRow(y, win.x0, win.x1, d);
            for (size_t i = 0; i < out.rowFloats(); ++i) d[i] *= 1 - w;
            if (y < wb.y0 || y >= wb.y1) return;
            const float* s = b.pixel(wb.x0, y);
            float* db = d + size_t(wb.x0 - win.x0) * 4;
            for (size_t i = 0; i < size_t(wb.width()) * 4; ++i) db[i] += w * s[i];
        });
        return out;
    }
};

} // namespace

void registerRetime(Registry& r) { r.add(std::make_unique<Retime>()); }

} // namespace kage
