// Dilate: grows a matte by `size` pixels (shrinks it for a negative size), by exact Euclidean
// distance, as Nuke's Dilate ("Erode (fast)": positive grows) but with round corners and a sub-pixel
// edge. The edge is the alpha's 0.5 level set (core/distance.h); a pixel at signed distance sd
// from it (negative inside) gets the coverage clamp(size - sd + 0.5, 0, 1), an anti-aliased edge
// `size` pixels out. With channels rgba the premultiplied colour follows: the unpremultiplied
// colour of the pixel (inside) or of the inside pixel at its nearest edge (outside), times the
// coverage, so a grown matte carries its edge colour out. The level set is what moves: a matte of
// alpha 0.8 comes out opaque.
// Erode is the same node with the sign turned: `size` pixels in (negative: out), as the matte
// tools of Nuke and Natron name the two, so a graph says which way it means.
#include "core/distance.h"
#include "core/parallel.h"
#include "graph/evaluator.h"
#include "graph/registry.h"

#include <cmath>

namespace kage {
namespace {

// In the order of the channels parameter's choices.
enum class Channels { Alpha, Rgba };

int reach(double size) { return int(std::ceil(std::abs(size))); }

// Sign +1: Dilate (size moves the edge out); -1: Erode (size moves it in).
template <int Sign>
class MatteDistance final : public NodeType {
    const Param<double> size_ = add(inPixels(floatParam("size", 0, -1000, 1000,
                                                        Sign > 0 ? "pixels the matte's edge moves out (negative: in); 0 passes the input through"
                                                                 : "pixels the matte's edge moves in (negative: out); 0 passes the input through")));
    const Param<Channels> channels_ = add(enumParam("channels", {"alpha", "rgba"}, Channels::Rgba, "alpha alone (RGB as it is), or the premultiplied colour with it"));

public:
    MatteDistance()
        : NodeType(Sign > 0 ? "Dilate" : "Erode", 1,
                   Sign > 0 ? "Grows (or, negative, shrinks) a matte's edge by an exact Euclidean distance, anti-aliased."
                            : "Shrinks (or, negative, grows) a matte's edge by an exact Euclidean distance, anti-aliased.")
    {
        addInput({"in", imagePort, false, "the matte, or a premultiplied image"});
        addOutput({"out", imagePort, false, "the grown or shrunk image"});
    }

    std::optional<int> passThrough(const Context& ctx) const override
    {
        if (ctx.get(size_) == 0) return 0;
        return std::nullopt;
    }

    Box2i inputRegion(const Context& ctx, int) const override { return ctx.region().grown(edgeDistanceReach(std::abs(ctx.get(size_)) + 1)); }

    Result compute(const Context& ctx, int) const override
    {
        const ImagePtr in = ctx.inputImage(0);
        const double size = Sign * ctx.get(size_);  // out from the edge
        const bool rgba = ctx.get(channels_) == Channels::Rgba;
        const Box2i inWin = intersect(in->dataWindow(), ctx.region());
        // Coverage reaches ceil(size) pixels past the data window's edge; RGB kept as it is needs
        // the input's window too.
        const Box2i win = intersect(size > 0 ? in->dataWindow().grown(reach(size)) : in->dataWindow(), ctx.region());
        const Box2i outWin = rgba ? win : unite(win, inWin);
        Image out(in->frame(), outWin);
        if (win.empty()) return Result::image(rgba ? std::move(out) : in->windowed(inWin));
        const EdgeDistances edge = edgeDistances(*in, win, std::abs(size) + 1);
        if (!rgba)
            for (int y = inWin.y0; y < inWin.y1; ++y) std::copy_n(in->pixel(inWin.x0, y), inWin.width() * 4, out.pixel(inWin.x0, y));
        kage::parallelFor(win.y0, win.y1, [&](int y) {
            for (int x = win.x0; x < win.x1; ++x) {
                const size_t i = size_t(y - win.y0) * win.width() + size_t(x - win.x0);
                const float c = float(std::clamp(size - edge.distance[i] + 0.5, 0.0, 1.0));
                float* p = out.pixel(x, y);
                p[3] = c;
                if (!rgba) continue;
                const int sx = edge.insideX[i], sy = edge.insideY[i];
                if (c == 0 || !(in->at(sx, sy, 3) >= 0.5f)) continue;  // no colour to carry
                const float* s = in->pixel(sx, sy);
                for (int ch = 0; ch < 3; ++ch) p[ch] = s[ch] / s[3] * c;
            }
        });
        return Result::image(std::move(out));
    }
};

} // namespace

void registerDilate(Registry& r)
{
    r.add(std::make_unique<MatteDistance<+1>>());
    r.add(std::make_unique<MatteDistance<-1>>());
}

} // namespace kage
