// Composite: A with B, premultiplied, as Nuke's Merge and the W3C compositing formulas define
// them (multiply is the W3C separable blend with source-over, so transparent areas keep the other
// image). Every operation can be non-zero wherever either input is, so the data window is the
// union of the inputs'.
#include "core/parallel.h"
#include "graph/evaluator.h"
#include "graph/registry.h"

#include <algorithm>
#include <cstring>
#include <iterator>
#include <optional>
#include <string>

namespace kage {
namespace {

// In the order of the operation parameter's choices.
enum class Op { Over, Under, Multiply, Screen, Plus };

template <Op op>
inline void mix(const float* A, const float* B, float* o)
{
    const float aa = A[3], ba = B[3];
    for (int c = 0; c < 4; ++c) {
        if constexpr (op == Op::Over) o[c] = A[c] + B[c] * (1 - aa);
        else if constexpr (op == Op::Under) o[c] = B[c] + A[c] * (1 - ba);
        else if constexpr (op == Op::Plus) o[c] = A[c] + B[c];
        else if constexpr (op == Op::Screen) o[c] = A[c] + B[c] - A[c] * B[c];
        else o[c] = c < 3 ? A[c] * B[c] + A[c] * (1 - ba) + B[c] * (1 - aa) : aa + ba - aa * ba;
    }
}

// Where only one input can be non-zero, every operation gives that input (the other one is
// transparent black), so each output row is cut at the inputs' window edges into spans that are
// copied, zeroed, or mixed; the operation is a template argument so the mixing loop carries no
// branch on it.
template <Op op>
void runRow(const Image& a, const Image& b, Image& out, int y)
{
    const Box2i win = out.dataWindow(), wa = a.dataWindow(), wb = b.dataWindow();
    const bool rowA = y >= wa.y0 && y < wa.y1, rowB = y >= wb.y0 && y < wb.y1;
    const int ax0 = rowA ? wa.x0 : win.x1, ax1 = rowA ? wa.x1 : win.x1;
    const int bx0 = rowB ? wb.x0 : win.x1, bx1 = rowB ? wb.x1 : win.x1;
    int cuts[6] = {win.x0, ax0, ax1, bx0, bx1, win.x1};
    std::sort(std::begin(cuts), std::end(cuts));
    float* o = out.row(y);
    for (int k = 0; k + 1 < 6; ++k) {
        const int x0 = std::max(cuts[k], win.x0), x1 = std::min(cuts[k + 1], win.x1);
        if (x0 >= x1) continue;
        const bool inA = x0 >= ax0 && x0 < ax1, inB = x0 >= bx0 && x0 < bx1;
        float* dst = o + size_t(x0 - win.x0) * 4;
        const size_t n = size_t(x1 - x0) * 4;
        const float* pa = inA ? a.row(y) + size_t(x0 - wa.x0) * 4 : nullptr;
        const float* pb = inB ? b.row(y) + size_t(x0 - wb.x0) * 4 : nullptr;
        if (inA && inB)
            for (size_t i = 0; i < n; i += 4) mix<op>(pa + i, pb + i, dst + i);
        else if (inA)
            std::memcpy(dst, pa, n * sizeof(float));
        else if (inB)
            std::memcpy(dst, pb, n * sizeof(float));
        else
            std::memset(dst, 0, n * sizeof(float));
    }
}

template <Op op>
void run(const Image& a, const Image& b, Image& out)
{
    kage::parallelFor(out.dataWindow().y0, out.dataWindow().y1, [&](int y) { runRow<op>(a, b, out, y); });
}

// A over (S over B) in one pass, a row at a time: the row of S over B written into out, then A
// mixed over it in place while the row is in the cache. Every pixel is what the two Composites
// one after the other give (where A meets no S or B, A over zero is A).
void runOverOver(const Image& a, const Image& s, const Image& b, Image& out)
{
    const Box2i win = out.dataWindow(), wa = a.dataWindow();
    kage::parallelFor(win.y0, win.y1, [&](int y) {
        runRow<Op::Over>(s, b, out, y);
        if (y < wa.y0 || y >= wa.y1) return;
        const int x0 = std::max(wa.x0, win.x0), x1 = std::min(wa.x1, win.x1);
        const float* pa = a.row(y) + size_t(x0 - wa.x0) * 4;
        float* o = out.row(y) + size_t(x0 - win.x0) * 4;
        for (size_t i = 0; i < size_t(std::max(x1 - x0, 0)) * 4; i += 4) mix<Op::Over>(pa + i, o + i, o + i);
    });
}

class Composite final : public NodeType {
    const Param<Op> operation_ = add(enumParam("operation", {"over", "under", "multiply", "screen", "plus"}, Op::Over, "how A combines with B"));

public:
    Composite() : NodeType("Composite", 1, "Combines A with B: over, under, multiply, screen or plus, on premultiplied images.")
    {
        addInput({"A", imagePort, true, "the foreground; unconnected, B passes through"});
        addInput({"B", imagePort, false, "the background; its frame is the output's"});
        addOutput({"out", imagePort, false, "the composite"});
    }

    std::optional<int> passThrough(const Context& ctx) const override
    {
        if (!ctx.connected(0)) return 1;
        return std::nullopt;
    }

    Result compute(const Context& ctx, int) const override
    {
        const Op op = ctx.get(operation_);
        // A layer over a Composite of a layer over its background (a character over its shadow
        // over the plate): both made in one pass, the Composite behind computing nothing. Its
        // result, a frame that would be written once and read once, is not made at all: a light
        // edit at 1080p wrote and read the shadow over the background, 33 MB each way, for the
        // preview alone. (As Transform folds a chain of Transforms.)
        if (op == Op::Over)
            if (const std::optional<Context> up = ctx.upstream(1); up && &up->type() == this && up->get(operation_) == Op::Over)
                return overOver(ctx, *up);
        const ImagePtr a = ctx.inputImage(0);
        const ImagePtr b = ctx.inputImage(1);
        ctx.requireSameFrame(0, *a, 1, b->frame());
        const Box2i win = intersect(unite(a->dataWindow(), b->dataWindow()), ctx.region());
        Image out = Image::uninitialized(b->frame(), win);
        switch (op) {
        case Op::Over: run<Op::Over>(*a, *b, out); break;
        case Op::Under: run<Op::Under>(*a, *b, out); break;
        case Op::Multiply: run<Op::Multiply>(*a, *b, out); break;
        case Op::Screen: run<Op::Screen>(*a, *b, out); break;
        case Op::Plus: run<Op::Plus>(*a, *b, out); break;
        }
        return Result::image(std::move(out));
    }

private:
    // `up`: the Composite (over, its A connected: else it would pass B through) that feeds B.
    Result overOver(const Context& ctx, const Context& up) const
    {
        const ImagePtr a = ctx.inputImage(0);
        const ImagePtr s = up.inputImage(0, up.frame(), ctx.region());
        const ImagePtr b = up.inputImage(1, up.frame(), ctx.region());
        up.requireSameFrame(0, *s, 1, b->frame());
        ctx.requireSameFrame(0, *a, 1, b->frame());
        const Box2i under = intersect(unite(s->dataWindow(), b->dataWindow()), ctx.region());
        const Box2i win = intersect(unite(a->dataWindow(), under), ctx.region());
        Image out = Image::uninitialized(b->frame(), win);
        runOverOver(*a, *s, *b, out);
        return Result::image(std::move(out));
    }
};

} // namespace

void registerComposite(Registry& r) { r.add(std::make_unique<Composite>()); }

} // namespace kage
