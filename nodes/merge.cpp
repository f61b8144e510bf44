// Merge: A with B, premultiplied, with Nuke's Merge formulas
// (https://learn.foundry.com/nuke/content/reference_guide/merge_nodes/merge.html; A, B the
// inputs' channels, a, b their alphas, the same formula for all four channels):
//   over A + B(1-a)   under A(1-b) + B   in Ab   out A(1-b)   atop Ab + B(1-a)
//   xor A(1-b) + B(1-a)   plus A + B   minus A - B   difference |A - B|
//   multiply AB (A where A and B are both negative)   screen A + B - AB where A or B <= 1, else max(A, B)
//   min, max   stencil B(1-a)   mask Ba   matte Aa + B(1-a) (for an unpremultiplied A)
// and then out = B + (merge - B) * m, with m = mix times the mask's alpha (1 without a mask).
// A and the mask are placed in B's frame by pixel coordinates, whatever their own frames: the
// output has B's frame. Composite stays as it was, so graphs that use it keep loading.
#include "core/parallel.h"
#include "graph/evaluator.h"
#include "graph/registry.h"

#include <cmath>
#include <vector>

namespace kage {
namespace {

// In the order of the operation parameter's choices.
enum class Op { Over, Under, In, Out, Atop, Xor, Plus, Minus, Difference, Multiply, Screen, Min, Max, Stencil, Mask, Matte };

template <Op op>
inline float merged(float A, float B, float a, float b)
{
    if constexpr (op == Op::Over) return A + B * (1 - a);
    else if constexpr (op == Op::Under) return A * (1 - b) + B;
    else if constexpr (op == Op::In) return A * b;
    else if constexpr (op == Op::Out) return A * (1 - b);
    else if constexpr (op == Op::Atop) return A * b + B * (1 - a);
    else if constexpr (op == Op::Xor) return A * (1 - b) + B * (1 - a);
    else if constexpr (op == Op::Plus) return A + B;
    else if constexpr (op == Op::Minus) return A - B;
    else if constexpr (op == Op::Difference) return std::abs(A - B);
    else if constexpr (op == Op::Multiply) return A < 0 && B < 0 ? A : A * B;
    else if constexpr (op == Op::Screen) return A <= 1 || B <= 1 ? A + B - A * B : std::max(A, B);
    else if constexpr (op == Op::Min) return std::min(A, B);
    else if constexpr (op == Op::Max) return std::max(A, B);
    else if constexpr (op == Op::Stencil) return B * (1 - a);
    else if constexpr (op == Op::Mask) return B * a;
    else return A * a + B * (1 - a);
}

// Where the operation can be non-zero, from the windows where A and B can be: each formula is
// zero where both are, and some are zero wherever one of them is.
Box2i mergedWindow(Op op, const Box2i& a, const Box2i& b)
{
    switch (op) {
    case Op::In:
    case Op::Multiply:
    case Op::Mask: return intersect(a, b);
    case Op::Out: return a;
    case Op::Atop:
    case Op::Stencil: return b;
    default: return unite(a, b);
    }
}

// Row y of `img` over columns [x0, x1): a pointer into the image where its data window covers
// them, else those columns copied into `scratch` (zero outside the window).
const float* span(const Image& img, int y, int x0, int x1, std::vector<float>& scratch)
{
    const Box2i& w = img.dataWindow();
    if (y >= w.y0 && y < w.y1 && x0 >= w.x0 && x1 <= w.x1) return img.pixel(x0, y);
    scratch.resize(size_t(x1 - x0) * 4);
    img.copyRow(y, x0, x1, scratch.data());
    return scratch.data();
}

// The rows of the output: A, B and the mask as rows of the output's width (read in place where
// their windows cover the row, else copied with zeros outside them), merged, and blended back
// towards B by the mix and the mask.
template <Op op>
void run(const Image& a, const Image& b, const Image* mask, float mix, Image& out)
{
    const Box2i win = out.dataWindow();
    const size_t n = size_t(win.width()) * 4;
    kage::parallelFor(win.y0, win.y1, [&](int y) {
        // One row's scratch a thread, kept: a row of a large frame would otherwise be
        // allocated and zeroed three times a row.
        thread_local std::vector<float> sa, sb, sm;
        const float* A = span(a, y, win.x0, win.x1, sa);
        const float* B = span(b, y, win.x0, win.x1, sb);
        float* o = out.row(y);
        if (!mask && mix == 1) {
            for (size_t i = 0; i < n; i += 4)
                for (size_t c = 0; c < 4; ++c) o[i + c] = merged<op>(A[i + c], B[i + c], A[i + 3], B[i + 3]);
            return;
        }
        const float* M = mask ? span(*mask, y, win.x0, win.x1, sm) : nullptr;
        for (size_t i = 0; i < n; i += 4) {
            const float m = mask ? mix * M[i + 3] : mix;
            for (size_t c = 0; c < 4; ++c) {
                const float f = merged<op>(A[i + c], B[i + c], A[i + 3], B[i + 3]);
                o[i + c] = m == 1 ? f : m == 0 ? B[i + c] : B[i + c] + (f - B[i + c]) * m;
            }
        }
    });
}

class Merge final : public NodeType {
    const Param<Op> operation_ = add(enumParam("operation",
                                               {"over", "under", "in", "out", "atop", "xor", "plus", "minus", "difference", "multiply", "screen", "min",
                                                "max", "stencil", "mask", "matte"},
                                               Op::Over, "how A combines with B, as Nuke's Merge: over A+B(1-a), under A(1-b)+B, in Ab, out A(1-b), "
                                                         "atop Ab+B(1-a), xor A(1-b)+B(1-a), plus A+B, minus A-B, difference |A-B|, multiply AB, "
                                                         "screen A+B-AB, min, max, stencil B(1-a), mask Ba, matte Aa+B(1-a) (A unpremultiplied)"));
    const Param<double> mix_ = add(floatParam("mix", 1, 0, 1, "how much of the merge shows: 0 gives B, 1 the merge"));

public:
    Merge()
        : NodeType("Merge", 1,
                   "Merges A with B by one of Nuke's Merge operations, on premultiplied images, scaled by mix and the mask's alpha; "
                   "A and the mask are placed in B's frame by pixel coordinates.")
    {
        // B first, as in Nuke: the default frame and frame range are the first input's.
        addInput({"B", imagePort, false, "the background; its frame is the output's"});
        addInput({"A", imagePort, true, "the foreground; unconnected, B passes through"});
        addInput({"mask", imagePort, true, "its alpha scales the merge's effect; unconnected, the merge applies everywhere"});
        addOutput({"out", imagePort, false, "the merge"});
    }

    std::optional<int> passThrough(const Context& ctx) const override
    {
        if (!ctx.connected(1) || ctx.get(mix_) == 0) return 0;
        return std::nullopt;
    }

    Result compute(const Context& ctx, int) const override
    {
        const ImagePtr b = ctx.inputImage(0);
        const ImagePtr a = ctx.inputImage(1);
        const ImagePtr mask = ctx.connected(2) ? ctx.inputImage(2) : nullptr;
        const Op op = ctx.get(operation_);
        const float mix = float(ctx.get(mix_));
        // Where the blend is partial, B shows through; where the mask is zero, only B does.
        Box2i win = mergedWindow(op, a->dataWindow(), b->dataWindow());
        if (mask) win = unite(b->dataWindow(), intersect(win, mask->dataWindow()));
        else if (mix < 1) win = unite(b->dataWindow(), win);
        win = intersect(win, ctx.region());
        Image out = Image::uninitialized(b->frame(), win);
        const Image* m = mask.get();
        switch (op) {
        case Op::Over: run<Op::Over>(*a, *b, m, mix, out); break;
        case Op::Under: run<Op::Under>(*a, *b, m, mix, out); break;
        case Op::In: run<Op::In>(*a, *b, m, mix, out); break;
        case Op::Out: run<Op::Out>(*a, *b, m, mix, out); break;
        case Op::Atop: run<Op::Atop>(*a, *b, m, mix, out); break;
        case Op::Xor: run<Op::Xor>(*a, *b, m, mix, out); break;
        case Op::Plus: run<Op::Plus>(*a, *b, m, mix, out); break;
        case Op::Minus: run<Op::Minus>(*a, *b, m, mix, out); break;
        case Op::Difference: run<Op::Difference>(*a, *b, m, mix, out); break;
        case Op::Multiply: run<Op::Multiply>(*a, *b, m, mix, out); break;
        case Op::Screen: run<Op::Screen>(*a, *b, m, mix, out); break;
        case Op::Min: run<Op::Min>(*a, *b, m, mix, out); break;
        case Op::Max: run<Op::Max>(*a, *b, m, mix, out); break;
        case Op::Stencil: run<Op::Stencil>(*a, *b, m, mix, out); break;
        case Op::Mask: run<Op::Mask>(*a, *b, m, mix, out); break;
        case Op::Matte: run<Op::Matte>(*a, *b, m, mix, out); break;
        }
        return Result::image(std::move(out));
    }
};

} // namespace

void registerMerge(Registry& r) { r.add(std::make_unique<Merge>()); }

} // namespace kage
