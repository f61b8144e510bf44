// TimeOffset: the input moved in time, as Nuke's TimeOffset: the output at frame f is the input at
// f - offset, so an offset of 10 starts a sequence ten frames later. Nothing is computed: the node
// hands on its input at the mapped frame, and shares its result there.
#include "graph/evaluator.h"
#include "graph/registry.h"

namespace kage {
namespace {

class TimeOffset final : public NodeType {
    const Param<int> offset_ = add(intParam("offset", 0, -1000000, 1000000, "frames added to the input's timing: the output at f is the input at f - offset"));

public:
    TimeOffset() : NodeType("TimeOffset", 1, "The input shifted in time: the output at frame f is the input at f - offset.")
    {
        addInput({"in", imagePort, false, "the image sequence to shift"});
        addOutput({"out", imagePort, false, "the input at f - offset"});
    }

    std::optional<int> passThrough(const Context&) const override { return 0; }

    double inputFrame(const Context& ctx, int) const override { return ctx.frame() - ctx.get(offset_); }

    // Read at frame 0, as every frame range is: a keyed offset shifts the range by its value there.
    std::optional<FrameRange> frameRange(const Context& ctx) const override
    {
        const auto in = ctx.inputFrameRange(0);
        if (!in) return std::nullopt;
        const int offset = ctx.get(offset_);
        return FrameRange{ctx.frameNumber(double(in->first) + offset, "the input's first frame plus offset,"),
                          ctx.frameNumber(double(in->last) + offset, "the input's last frame plus offset,")};
    }

    Result compute(const Context& ctx, int) const override { ctx.fail("internal: TimeOffset always passes its input through"); }
};

} // namespace

void registerTimeOffset(Registry& r) { r.add(std::make_unique<TimeOffset>()); }

} // namespace kage
