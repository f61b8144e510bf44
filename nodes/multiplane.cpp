// Multiplane: the multiplane camera stand (Disney's, 1937). Up to eight layers of artwork lie on
// planes at distances behind the image plane, and one camera, camera_distance D from the image
// plane, pans over them and zooms. A layer at distance z is seen at k = D / (D + z) of its size
// at the image plane, so with pan p and zoom s a point q of the layer lands at
//   q' = c + s k (q + o - c) - s k p
// c the output frame's centre, o the whole-pixel offset that centres the layer's frame on the
// output frame. A pan moves a layer by s k p: a far layer less than a near one, which is the
// parallax. The layers are composited far to near with over, sorted by distance (equal distances
// keep the input order: layer0 under layer1).
//
// Each layer is resampled once through its map (nodes/resample.h's affine resampler) and takes of
// its input only what the region sees through it, so a pan across a plate far wider than the
// frame reads the part in view. Motion blur as Transform's: each layer the mean of its maps at
// `motion_samples` times across the shutter.
#include "core/parallel.h"
#include "graph/evaluator.h"
#include "graph/registry.h"
#include "nodes/generator.h"
#include "nodes/resample.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace kage {
namespace {

constexpr int kLayers = 8;
constexpr int kFormatInput = kLayers;  // after the layers
constexpr int kMaxMotionSamples = 64;

class Multiplane final : public NodeType {
    const Param<Vec2> pan_ = add(inPixels(vec2Param("pan", {0, 0}, "where the camera looks, in pixels at the image plane from the frame's centre (x right, y down): a layer at distance z moves by -pan zoom D / (D + z)")));
    const Param<double> zoom_ = add(floatParam("zoom", 1, 1e-3, 1e3, "the lens's magnification about the frame's centre: 2 shows every layer twice as large"));
    const Param<double> cameraDistance_ = add(inPixels(floatParam("camera_distance", 1000, 1, 1e7, "D: the camera's distance to the image plane, in pixels; a layer at distance z is seen at D / (D + z) of its size")));
    const std::array<Param<double>, kLayers> distances_ = declareDistances();
    const Param<int> width_ = add(inPixels(intParam("width", 1920, 1, 16384, "the output frame's width in pixels, when no format input is connected")));
    const Param<int> height_ = add(inPixels(intParam("height", 1080, 1, 16384, "the output frame's height in pixels, when no format input is connected")));
    const Param<Filter> filter_ = add(enumParam("filter", {"impulse", "bilinear", "cubic", "lanczos3"}, Filter::Cubic, "how each layer is resampled, as Transform's"));
    const Param<int> samples_ = add("motion blur", intParam("motion_samples", 1, 1, kMaxMotionSamples, "images averaged over the shutter, per layer; 1: no motion blur"));
    const Param<double> shutter_ = add("motion blur", floatParam("shutter", 180, 0, 360, "shutter angle in degrees of a frame, centred on the frame"));

    std::array<Param<double>, kLayers> declareDistances()
    {
        std::array<Param<double>, kLayers> d;
        for (int i = 0; i < kLayers; ++i)
            d[size_t(i)] = add(inPixels(floatParam("distance_" + std::to_string(i), 0, -1e7, 1e7,
                                                   "how far layer" + std::to_string(i) + " lies behind the image plane, in pixels: 0 at it, larger farther, "
                                                   "negative in front (more than -camera_distance)")));
        return d;
    }

public:
    Multiplane()
        : NodeType("Multiplane", 1,
                   "The multiplane camera: up to eight layers at distances behind the image plane, panned and zoomed by one camera with "
                   "parallax (a layer at distance z scaled by zoom D / (D + z) about the frame's centre, moved by -pan zoom D / (D + z)), "
                   "composited far to near with over.")
    {
        for (int i = 0; i < kLayers; ++i)
            addInput({"layer" + std::to_string(i), imagePort, true,
                      "a layer of artwork (premultiplied RGBA), its frame centred on the output's, at distance_" + std::to_string(i)});
        addInput({"format", imagePort, true, "gives the output frame (its pixels are not used); unconnected, width x height", true});
        addOutput({"out", imagePort, false, "the layers as the camera sees them, far to near"});
    }

    // One layer seen as it is: at the image plane, the camera centred on it at zoom 1.
    std::optional<int> passThrough(const Context& ctx) const override
    {
        const std::vector<Layer> ls = layers(ctx);
        if (ls.size() != 1 || ls[0].maps.size() != 1 || ls[0].maps[0] != Affine{} || ctx.inputFormat(ls[0].input) != outputFrame(ctx))
            return std::nullopt;
        return ls[0].input;
    }

    // What compute reads: the frame, the filter, and each layer's maps (at every shutter sample,
    // which the parameters at the frame alone do not say) and input, in compositing order.
    void hash(const Context& ctx, int output, Hasher& h) const override
    {
        const Box2i f = outputFrame(ctx);
        h.append(name()).append(version()).append(output).append(int(ctx.get(filter_)));
        h.append(f.x0).append(f.y0).append(f.x1).append(f.y1);
        for (const Layer& l : layers(ctx)) {
            h.append(l.input);
            for (const Affine& m : l.maps) h.append(m.a).append(m.b).append(m.c).append(m.d).append(m.e).append(m.f);
            h.append(ctx.inputHash(l.input));
        }
    }

    // A layer takes what the region sees of it, mapped back, grown by the filter's reach and out
    // to the grid (resample.h's snappedToGrid: a pan asks for the same region again); the format
    // input only its frame.
    Box2i inputRegion(const Context& ctx, int input) const override
    {
        if (input == kFormatInput || ctx.region().empty()) return {};
        for (const Layer& l : layers(ctx))
            if (l.input == input) return layerRegion(ctx, l);
        return {};
    }

    Box2i format(const Context& ctx) const override { return outputFrame(ctx); }

    // The layers are composited far to near, each over the composite of those behind it, which
    // is kept as a side result (Context::memo) keyed by what it is made of: the layers behind an
    // edited one come from the cache. A drag on the nearest layer (a character's shadow) then
    // resamples and composites that layer alone, not every plate of the stand again.
    Result compute(const Context& ctx, int) const override
    {
        const Box2i frame = outputFrame(ctx);
        const Filter f = ctx.get(filter_);
        const std::vector<Layer> ls = layers(ctx);
        const Box2i region = ctx.region();
        // Layer i resampled over the part of the region its pixels reach. Its pass along columns
        // is kept (resample.h's KeptPass) from the second time the same pass is asked for: a
        // pan, which moves every layer along x, then filters the layers along rows alone, while
        // an edited layer (a character's shadow, new at every step of a drag) takes no room in
        // the cache for a pass nothing will ask for again. The first time leaves a mark, a cache
        // entry of no pixels (as a cache admits on a second request).
        const auto resampled = [&](const Layer& l) {
            const Box2i asked = layerRegion(ctx, l);
            const ImagePtr in = ctx.inputImage(l.input, ctx.frame(), asked);
            Box2i win;
            for (const Affine& m : l.maps) win = unite(win, affineWindow(m, f, in->dataWindow()));
            const auto keepSecond = [&](const Hash& pass, const std::function<Image()>& make) -> std::shared_ptr<const Image> {
                Hasher key;
                key.append("Multiplane: a layer's column pass").append(version()).append(ctx.proxy()).append(ctx.inputHash(l.input)).append(pass);
                bool first = false;
                (void)ctx.memo<AskedBefore>(Hasher(key).append("asked before").finish(), [&] {
                    first = true;
                    return AskedBefore{};
                });
                if (first) return nullptr;
                return ctx.memo<Image>(key.finish(), make);
            };
            // Over the layer's data window as far as the columns asked of it (on the grid) and as
            // many again on either side: a plate decoded whole, far wider than the view, keeps
            // a bounded part about the view, while a result a little wider than what was asked
            // (served from a larger one in the cache) keeps its pass as long as it is served.
            const int reach = asked.width();
            const KeptPass keep{keepSecond, intersect(Box2i{asked.x0 - reach, asked.y0, asked.x1 + reach, asked.y1}, Box2i::everything())};
            return resampleAffine(*in, l.maps, f, frame, intersect(win, region), &keep);
        };
        if (ls.empty()) return Result::image(Image(frame, Box2i{}));
        if (ls.size() == 1) return Result::image(resampled(ls[0]));
        Hasher key;
        key.append("Multiplane: the layers up to one").append(version()).append(int(f)).append(ctx.proxy());
        for (const Box2i& b : {frame, region}) key.append(b.x0).append(b.y0).append(b.x1).append(b.y1);
        std::shared_ptr<const Image> below;
        for (const Layer& l : ls) {
            key.append(l.input).append(ctx.inputHash(l.input));
            for (const Affine& m : l.maps) key.append(m.a).append(m.b).append(m.c).append(m.d).append(m.e).append(m.f);
            // A layer the region does not see (a pan has left it behind) adds nothing: the
            // composite behind it stands for the composite with it, not a copy of it.
            if (below && seesNothingOf(ctx, l, region)) continue;
            below = ctx.memo<Image>(key.finish(), [&] {
                Image layer = resampled(l);
                if (!below) return layer;
                Image out = below->windowed(unite(below->dataWindow(), layer.dataWindow()));
                over(layer, out);
                return out;
            });
        }
        return Result{below, below->bytes(), std::nullopt};
    }

private:
    // The mark of a pass asked for once (see compute): no pixels.
    struct AskedBefore {
        size_t bytes() const { return 0; }
    };

    // A connected layer: its input, and its maps from its pixels to the output's (one per
    // shutter sample).
    struct Layer {
        int input;
        double distance;
        std::vector<Affine> maps;
    };

    Box2i outputFrame(const Context& ctx) const { return generatorFrame(ctx, kFormatInput, width_, height_); }

    bool moving(const Context& ctx) const { return ctx.get(samples_) > 1 && ctx.get(shutter_) > 0; }

    // The sample times across the shutter (the frame alone without motion blur), as Transform's.
    std::vector<double> times(const Context& ctx) const
    {
        if (!moving(ctx)) return {ctx.frame()};
        const int n = ctx.get(samples_);
        const double open = ctx.get(shutter_) / 360.0;
        std::vector<double> t;
        for (int i = 0; i < n; ++i) t.push_back(ctx.frame() + open * ((i + 0.5) / n - 0.5));
        return t;
    }

    // The connected layers, farthest first (a stable sort: equal distances keep the input order).
    std::vector<Layer> layers(const Context& ctx) const
    {
        std::vector<Layer> ls;
        const std::vector<double> t = times(ctx);
        const Box2i frame = outputFrame(ctx);
        for (int i = 0; i < kLayers; ++i) {
            if (!ctx.connected(i)) continue;
            Layer l{i, ctx.get(distances_[size_t(i)]), {}};
            const Box2i in = ctx.inputFormat(i);
            for (double ti : t) l.maps.push_back(map(ctx, ParamsAt(ctx, ti), i, in, frame));
            ls.push_back(std::move(l));
        }
        std::stable_sort(ls.begin(), ls.end(), [](const Layer& a, const Layer& b) { return a.distance > b.distance; });
        return ls;
    }

    // Layer i's pixels to the output's, with the parameters as `p` has them: q' = c + s k (q + o - c) - s k p.
    Affine map(const Context& ctx, const ParamSource& p, int i, const Box2i& in, const Box2i& frame) const
    {
        const double D = p.get(cameraDistance_), z = p.get(distances_[size_t(i)]);
        if (!(D + z > 0))
            ctx.fail("layer" + std::to_string(i) + " is at or behind the camera: distance_" + std::to_string(i) + " " + std::to_string(z) +
                     " is not more than -camera_distance " + std::to_string(-D));
        const double s = p.get(zoom_) * D / (D + z);
        const Vec2 pan = p.get(pan_);
        const double cx = 0.5 * (frame.x0 + frame.x1), cy = 0.5 * (frame.y0 + frame.y1);
        // Whole pixels, so that a layer of the output's frame size at identity is not resampled.
        const double ox = std::floor(0.5 * ((frame.x0 + frame.x1) - (in.x0 + in.x1)));
        const double oy = std::floor(0.5 * ((frame.y0 + frame.y1) - (in.y0 + in.y1)));
        return Affine{s, 0, cx + s * (ox - cx - pan[0]), 0, s, cy + s * (oy - cy - pan[1])};
    }

    // Whether `region` sees none of the layer's pixels: its input is zero over what the region
    // reads of it (Context::inputImage's result, cached, so a layer that is seen is read once).
    bool seesNothingOf(const Context& ctx, const Layer& l, const Box2i& region) const
    {
        const ImagePtr in = ctx.inputImage(l.input, ctx.frame(), layerRegion(ctx, l));
        for (const Affine& m : l.maps)
            if (!intersect(affineWindow(m, ctx.get(filter_), in->dataWindow()), region).empty()) return false;
        return true;
    }

    Box2i layerRegion(const Context& ctx, const Layer& l) const
    {
        Box2i r;
        for (const Affine& m : l.maps) r = unite(r, affineInputRegion(m, ctx.get(filter_), ctx.region()));
        return snappedToGrid(r);
    }

    // out = layer over out, over the layer's data window (outside it the layer is zero).
    static void over(const Image& layer, Image& out)
    {
        const Box2i w = layer.dataWindow();
        kage::parallelFor(w.y0, w.y1, [&](int y) {
            const float* a = layer.row(y);
            float* o = out.pixel(w.x0, y);
            for (int x = w.x0; x < w.x1; ++x, a += 4, o += 4) {
                const float t = 1 - a[3];
                for (int c = 0; c < 4; ++c) o[c] = a[c] + o[c] * t;
            }
        });
    }
};

} // namespace

void registerMultiplane(Registry& r) { r.add(std::make_unique<Multiplane>()); }

} // namespace kage
