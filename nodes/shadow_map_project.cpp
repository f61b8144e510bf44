// ShadowMapProject: the cast shadow of shared/shadow-model.md, computed with a shadow map as the
// paper does. The occluder (the character's simplified alpha in the layer plane) is rendered from
// the light into a map of depth and alpha; every receiver point on the virtual ground is projected
// into that map and tested against its depth, with percentage-closer filtering. The result is a
// coverage matte (s in all four channels) over the part of the frame, plus the overscan asked for,
// that the shadow can reach.
//
// The map (nodes/shadow_map.h) lies in the occluder's plane; `map_resolution` texels span the
// layer's longer side.
//
// Past the paper (docs/shadow-extensions.md) the same maps serve other receivers and occluders: a
// wall, a box, a step, a depth image and more occluder layers each at its own depth, with fade, range,
// contact hardening, an area light and a reshaped occluder. Those take a general path that finds
// each pixel's nearest receiver; the paper's ground-only cast keeps its own, unchanged path.
#include "core/parallel.h"
#include "graph/evaluator.h"
#include "graph/registry.h"
#include "nodes/occluder_shape.h"
#include "nodes/shadow_geometry.h"
#include "nodes/shadow_map.h"
#include "nodes/shadow_receivers.h"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>

namespace kage {
namespace {

using namespace shadow;

// Input ports past the paper's two.
constexpr int kReceiverDepth = 2, kOther = 3, kReceiverMatte = 4, kOther2 = 5, kOther3 = 6;

// The occluder layers beside the character: each input with the parameter of its depth.
struct OtherLayer {
    int input;
    const char *name, *depth;
};
constexpr OtherLayer kOtherLayers[] = {{kOther, "other", "other_depth"}, {kOther2, "other_2", "other_2_depth"}, {kOther3, "other_3", "other_3_depth"}};

class ShadowMapProject final : public NodeType {
public:
    ShadowMapProject() : NodeType("ShadowMapProject", 1, "Casts the occluder's alpha from a light onto the virtual ground, with a shadow map.")
    {
        addInput({"occluder", imagePort, false, "the occluder matte in the layer plane (after simplification)"});
        addInput({"source", imagePort, true, "the raw character, whose alpha fixes the ground row and the pivot; unconnected: the occluder"});
        addInput({"receiver_depth", imagePort, true, "a background's depth: world z (toward the viewer, the layer plane 0) in the channel depth_channel, per output pixel; unprojected through the camera into receiver points"});
        addInput({"other", imagePort, true, "a second occluder layer (its alpha) at depth other_depth; with more than one layer every layer's opaque pixels receive shadow too"});
        addInput({"receiver_matte", imagePort, true, "the shadow is multiplied by this image's alpha: where the background's floor really is"});
        addInput({"other_2", imagePort, true, "a third occluder layer (its alpha) at depth other_2_depth; it casts and receives as other does"});
        addInput({"other_3", imagePort, true, "a fourth occluder layer (its alpha) at depth other_3_depth; it casts and receives as other does"});
        addOutput({"out", imagePort, false, "shadow coverage s in all four channels"});
        addOutput({"light", imagePort, false, "with transmission, the light the occluders let through, s - s_c per channel c, in RGB (alpha 0); empty without"});
        ParamSpec distanceSpec = autoDefault(inPixels(floatParam("camera_distance", 0, 1, std::nullopt, "distance D of the camera from the layer plane, pixels; inf: an orthographic camera (parallel rays along -z; a level ground is then edge-on and shows nothing); auto: 3 H")));
        distanceSpec.allowInfinity = true;
        addParam(distanceSpec);
        addParam(autoDefault(inPixels(floatParam("horizon_row", 0, std::nullopt, std::nullopt, "output row of the horizon; auto: H / 2"))));
        addParam(autoDefault(inPixels(floatParam("ground_row", 0, std::nullopt, std::nullopt, "image row of the ground line; auto: below the lowest opaque row of the reference frame"))));
        addParam(floatParam("declination", 90, 0, 180, "tilt of the ground in degrees, in (0, 180): 90 level, less rises toward a wall, more falls away"));
        addParam(inPixels(vec2Param("shift", {0, 0}, "lateral shift of the shadow in the ground plane, along x and along the receding direction, pixels")));
        addParam(enumParam("light_type", {"point", "directional"}, "point", "a point light, or parallel rays"));
        addParam(floatParam("light_azimuth", 30, -360, 360, "degrees: 0 on the viewer's side, 90 right, 180 behind the character"));
        addParam(floatParam("light_elevation", 45, -90, 90, "degrees above the horizontal; 90 is straight overhead"));
        addParam(autoDefault(inPixels(floatParam("light_distance", 0, 0, std::nullopt, "distance of a point light from the pivot, pixels; auto: 2 H"))));
        addParam(autoDefault(inPixels(vec3Param("light_position", {0, 0, 0}, "world position of a point light; overrides azimuth, elevation and distance; auto: from those"))));
        addParam(autoDefault(intParam("reference_frame", 0, std::nullopt, std::nullopt, "frame that fixes the automatic ground row and the pivot; auto: the input's first frame")));
        addParam(inPixels(intParam("map_resolution", 2048, 16, 16384, "shadow map texels across the layer's longer side")));
        addParam(inPixels(floatParam("bias", 0.1, 0, 1000, "depth bias of the shadow map test, pixels")));
        addParam(intParam("pcf_radius", 1, 0, 16, "percentage-closer filter radius, texels"));
        addParam(enumParam("overhead", {"auto", "on", "off"}, "auto", "virtual lights for a light in or near the layer plane: auto when within overhead_threshold of it"));
        addParam(floatParam("overhead_threshold", 10, 0.01, 89, "degrees from the layer plane within which overhead auto switches to virtual lights"));
        ParamSpec lights = intParam("overhead_lights", 4, 2, 64, "number of virtual lights, even, placed axisymmetrically about the layer plane");
        lights.even = true;
        addParam(lights);
        addParam(autoDefault(inPixels(floatParam("overhead_spread", 0, 0, std::nullopt, "distance of the virtual lights from the light, pixels; auto: light_distance tan(overhead_threshold)"))));
        addParam(enumParam("overhead_combine", {"mean", "union"}, "mean", "how the virtual lights' shadows combine: their mean, or their maximum"));
        addParam(enumParam("track", {"auto", "on", "off"}, "auto", "move the light with the character's median column; auto: when the overhead case is active"));
        addExtensionParams();
    }

    void hash(const Context& ctx, int output, Hasher& h) const override
    {
        hashParamsAndInputs(ctx, h);
        h.append(output).append(ctx.overscan());
        const int stats = statsInput(ctx);
        h.append(ctx.inputHash(stats, referenceFrame(ctx), 0));
    }

    Result compute(const Context& ctx, int output) const override
    {
        if (ctx.getFloat("transmission") > 0) {
            // One cast makes both outputs: the second one asked finds it cached.
            Hasher h;
            hash(ctx, -1, h);
            const std::shared_ptr<const Cast> both = ctx.memo<Cast>(h.finish(), [&] { return cast(ctx); });
            return Result::image(output == 0 ? both->shadow : both->light);
        }
        if (output == 1) return Result::image(Image(ctx.inputImage(0)->frame(), Box2i{}));
        return Result::image(cast(ctx).shadow);
    }

private:
    // The two outputs: the coverage, and (with transmission) the light let through.
    struct Cast {
        Image shadow, light;
        size_t bytes() const { return shadow.bytes() + light.bytes(); }
    };

    Cast cast(const Context& ctx) const
    {
        const ImagePtr occ = shaped(ctx, ctx.inputImage(0));
        const double W = occ->frameWidth(), H = occ->frameHeight();
        const double declination = ctx.getFloat("declination");
        if (!(declination > 0 && declination < 180)) ctx.fail("parameter 'declination' must lie in (0, 180), not " + std::to_string(declination));

        // Held by pointer: with a small cache the memo may not keep the statistics alive.
        const std::shared_ptr<const AlphaStats> refStats = referenceStats(ctx);
        const AlphaStats& ref = *refStats;
        Camera cam;
        cam.W = W;
        cam.H = H;
        cam.D = ctx.isAuto("camera_distance") ? 3 * H : ctx.getFloat("camera_distance");
        cam.cy = H / 2 - (ctx.isAuto("horizon_row") ? H / 2 : ctx.getFloat("horizon_row"));
        double groundRow = ctx.isAuto("ground_row") ? ref.lowestRow + 1 : ctx.getFloat("ground_row");
        // The character at its own depth (docs/shadow-extensions.md): the ground passes under its
        // feet there, through the line at world y yFeet, z `depth`; the pivot stands on that line.
        const double depth = ctx.getFloat("depth");
        if (!cam.orthographic() && !(depth < cam.D))
            ctx.fail("parameter 'depth' " + std::to_string(depth) + " puts the character's layer behind the camera (camera_distance " + std::to_string(cam.D) + ")");
        const double layerScale = cam.scaleAt(depth);
        double yFeet = 0;
        if (depth != 0) {
            yFeet = cam.cy + layerScale * (H / 2 - groundRow - cam.cy);
            const double th = glm::radians(declination);
            groundRow = H / 2 - (yFeet + depth * std::cos(th) / std::sin(th));
        }
        const Value shift = ctx.param("shift");
        const Ground ground = Ground::make(H, groundRow, declination, {shift.v[0], shift.v[1]});

        const glm::dvec3 pivot = depth == 0 ? glm::dvec3(ref.medianU - W / 2, ground.yg, 0) : glm::dvec3(layerScale * (ref.medianU - W / 2), yFeet, depth);
        Light light;
        light.directional = ctx.getString("light_type") == "directional";
        light.omega = Light::direction(ctx.getFloat("light_azimuth"), ctx.getFloat("light_elevation"));
        const double r = ctx.isAuto("light_distance") ? 2 * H : ctx.getFloat("light_distance");
        double distance = r;
        if (!light.directional && !ctx.isAuto("light_position")) {
            const Value p = ctx.param("light_position");
            light.position = {p.v[0], p.v[1], p.v[2]};
            distance = glm::length(light.position - pivot);
        } else {
            light.position = pivot + r * light.omega;
        }

        // The overhead case, decided per frame from this frame's values: the direction from the
        // pivot to the light lies within the threshold of the layer plane. That direction is omega
        // itself unless light_position places the light (then L - P0, before any tracking), so a
        // light_distance of 0 does not make the light edge-on.
        const double threshold = glm::radians(ctx.getFloat("overhead_threshold"));
        const bool placed = !light.directional && !ctx.isAuto("light_position");
        const glm::dvec3 toLight = placed ? light.position - pivot : light.omega;
        const double len = glm::length(toLight);
        const std::string overheadMode = ctx.getString("overhead");
        const bool overhead = overheadMode == "on" || (overheadMode == "auto" && (len == 0 || std::abs(toLight.z / len) < std::sin(threshold)));
        const std::string trackMode = ctx.getString("track");
        if (!light.directional && (trackMode == "on" || (trackMode == "auto" && overhead))) {
            // Follow the character: the light's x moves with the median column since the reference
            // frame. An empty current frame keeps offset 0.
            const std::shared_ptr<const AlphaStats> nowStats = currentStats(ctx);
            const AlphaStats& now = *nowStats;
            if (now.count > 0) light.position.x += layerScale * (now.medianU - ref.medianU);
        }

        std::vector<Light> lights;
        if (!overhead) {
            lights.push_back(light);
        } else {
            const int n = ctx.getInt("overhead_lights");
            if (n % 2 != 0) ctx.fail("parameter 'overhead_lights' must be even, not " + std::to_string(n));
            const double spread = ctx.isAuto("overhead_spread") ? distance * std::tan(threshold) : ctx.getFloat("overhead_spread");
            for (int k = 0; k < n; ++k) {
                const double a = glm::radians((2 * k + 1) * 180.0 / n);
                const glm::dvec3 offset(std::cos(a), 0, std::sin(a));
                Light v = light;
                if (light.directional) v.omega = glm::normalize(light.omega + std::tan(threshold) * offset);
                else v.position = light.position + spread * offset;
                lights.push_back(v);
            }
        }

        const Box2i frame = occ->frame();
        const Box2i request = frame.grown(ctx.overscan());
        const Box2i occWin = intersect(occ->dataWindow(), frame);
        if (extended(ctx)) return extendedShadow(ctx, occ, cam, ground, areaSamples(ctx, lights, pivot, distance), overhead, depth);
        // The lights that reach the ground's lit side; a single light must, virtual lights each count
        // only where they do.
        std::vector<Light> lit;
        for (const Light& l : lights)
            if (l.lights(ground)) lit.push_back(l);
        // No shadow at all: nothing to occlude, the camera sees the ground's underside, or no light
        // is above it.
        if (occWin.empty() || !cam.seesSide(ground.n, ground.origin()) || lit.empty()) return {Image(frame, Box2i{}), Image(frame, Box2i{})};

        const int pcf = ctx.getInt("pcf_radius");
        const double bias = ctx.getFloat("bias");
        std::vector<ShadowMap> maps;
        Box2i reach;
        for (const Light& l : lit) {
            maps.push_back(render(ctx, *occ, occWin, cam, l, 0));
            reach = unite(reach, shadowBounds(maps.back(), cam, ground, l, request, pcf));
        }
        const Box2i region = intersect(request, reach);
        const bool unionCombine = ctx.getString("overhead_combine") == "union";
        Image out = Image::uninitialized(frame, region);  // every pixel is written below
        kage::parallelFor(region.y0, region.y1, [&](int j) {
            float* o = out.row(j);
            for (int i = region.x0; i < region.x1; ++i, o += 4) {
                const auto g = ground.receiver(cam, i + 0.5, j + 0.5);
                float s = 0;
                if (g) {
                    const glm::dvec3 q = ground.unshift(*g);
                    if (!overhead) {
                        s = float(lookup<false>(maps[0], lit[0], q, pcf, bias));
                    } else {
                        // A virtual light counts at G only from the other side of the layer plane.
                        double sum = 0, best = 0;
                        int counted = 0;
                        for (size_t k = 0; k < lit.size(); ++k) {
                            const double side = lit[k].directional ? lit[k].omega.z : lit[k].position.z;
                            if (!(side * q.z < 0)) continue;
                            const double v = lookup<false>(maps[k], lit[k], q, pcf, bias);
                            ++counted;
                            sum += v;
                            best = std::max(best, v);
                        }
                        if (counted) s = float(unionCombine ? best : sum / counted);
                    }
                }
                o[0] = o[1] = o[2] = o[3] = s;
            }
        });
        const Box2i bounds = out.nonZeroBounds();
        return {bounds == region ? std::move(out) : out.windowed(bounds), Image(frame, Box2i{})};
    }

    static int statsInput(const Context& ctx) { return ctx.connected(1) ? 1 : 0; }

    // Past the paper (docs/shadow-extensions.md): receivers beside the ground, occluder layers each at
    // its own depth, a receiver matte, and the fade and range of the cast.
    void addExtensionParams()
    {
        addParam(boolParam("ground", true, "the virtual ground receives the shadow; off: only the other receivers do"));
        addParam(boolParam("wall", false, "a wall receives the shadow: perpendicular to the ground, standing on the line wall_distance along the receding direction, turned by wall_angle"));
        addParam(inPixels(floatParam("wall_distance", 60, std::nullopt, std::nullopt, "distance of the wall's foot from the ground line along the ground's receding direction, pixels (behind the layer when positive)")));
        addParam(floatParam("wall_angle", 0, -89, 89, "degrees the wall's foot is turned in the ground plane from the layer's x axis toward the receding direction"));
        addParam(autoDefault(inPixels(floatParam("wall_height", 0, 0, std::nullopt, "height of the wall above the ground, pixels; auto: unbounded"))));
        addParam(boolParam("box", false, "a box standing on the ground receives the shadow"));
        addParam(inPixels(vec2Param("box_center", {0, 40}, "centre of the box's footprint in the ground: world x, and distance from the ground line along the receding direction, pixels")));
        ParamSpec size = inPixels(vec3Param("box_size", {60, 40, 30}, "the box's width (along x), depth (along the receding direction) and height (above the ground), pixels"));
        size.min = 0;
        addParam(size);
        addParam(boolParam("step", false, "a step receives the shadow: the ground raised by step_height beyond the line step_distance along the receding direction, with its riser"));
        addParam(inPixels(floatParam("step_distance", 30, std::nullopt, std::nullopt, "distance of the step's riser from the ground line along the receding direction, pixels")));
        addParam(inPixels(floatParam("step_height", 20, 0, std::nullopt, "height of the step above the ground, pixels")));
        addParam(enumParam("depth_channel", {"r", "g", "b", "a"}, "r", "the channel of receiver_depth that holds world z"));
        addParam(inPixels(floatParam("depth", 0, std::nullopt, std::nullopt, "world z of the character's layer (the occluder and source), pixels; the layer is scaled by (D - z) / D so it projects as drawn, and the ground passes under its feet at that depth; 0: the layer plane")));
        addParam(inPixels(floatParam("other_depth", -60, std::nullopt, std::nullopt, "world z of the other occluder layer (negative: behind the character), pixels; the layer is scaled by (D - z) / D so it projects as drawn")));
        addParam(inPixels(floatParam("other_2_depth", -120, std::nullopt, std::nullopt, "world z of the occluder layer other_2, pixels; scaled as other is")));
        addParam(inPixels(floatParam("other_3_depth", -180, std::nullopt, std::nullopt, "world z of the occluder layer other_3, pixels; scaled as other is")));
        addParam(autoDefault(inPixels(floatParam("fade", 0, 0.001, std::nullopt, "the shadow thins linearly to nothing at this distance from the occluder point that casts it, pixels; auto: no fade"))));
        addParam(autoDefault(inPixels(floatParam("range", 0, 0, std::nullopt, "occluder points further than this from the receiver point cast nothing, pixels; auto: unlimited"))));
        addParam(floatParam("contact_softness", 0, 0, 10, "contact hardening: the shadow at G is the occluder's alpha averaged over a disc of radius soft_radius + contact_softness |G - Q| about the point Q that casts it, so it is sharp at the contact and soft far from it; 0: off"));
        addParam(inPixels(floatParam("soft_radius", 0, 0, 1000, "the uniform part of that disc's radius, pixels in the occluder's plane: alone a uniform blur, with contact_softness a blend of the two; 0: none")));
        addParam(inPixels(floatParam("light_radius", 0, 0, std::nullopt, "an area light: a disc of this radius, pixels, facing the pivot, sampled at soft_samples points (a directional light: the same disc seen at light_distance); 0: a point")));
        addParam(intParam("soft_samples", 32, 1, 1024, "samples of the area light's disc and of the contact-hardening disc"));
        addParam(enumParam("shape", {"silhouette", "ellipse", "contact"}, "silhouette", "what casts: the occluder's silhouette, the ellipse of its centroid and second moments, or that ellipse fitted to the contact, the rows within contact_height above its lowest opaque row (stylised blobs that follow the same light and ground)"));
        addParam(autoDefault(inPixels(floatParam("contact_height", 0, 0.5, std::nullopt, "with shape contact, the height above the bottom of the lowest opaque row of the rows the ellipse is fitted to, pixels; auto: a fifth of the silhouette's height"))));
        addParam(floatParam("transmission", 0, 0, 1, "light transmission: how much of the occluders' own colour lets light through, in [0, 1]; the light let through comes out at the output light (the Shadow group's light: that times opacity, blurred, to composite over the picture with the shadow); 0: none"));
        addParam(inPixels(floatParam("inflate", 0, -1000, 1000, "pixels by which the casting shape grows before it casts (negative: shrinks); 0 leaves it as it is")));
    }

    // Whether anything past the ground-only cast of the paper is asked for.
    static bool extended(const Context& ctx)
    {
        return !ctx.getBool("ground") || ctx.getBool("wall") || ctx.getBool("box") || ctx.getBool("step") || ctx.connected(kReceiverDepth) ||
               ctx.connected(kOther) || ctx.connected(kOther2) || ctx.connected(kOther3) || ctx.getFloat("depth") != 0 ||
               ctx.connected(kReceiverMatte) || !ctx.isAuto("fade") || !ctx.isAuto("range") || ctx.getFloat("contact_softness") > 0 ||
               ctx.getFloat("soft_radius") > 0 || ctx.getFloat("light_radius") > 0 || ctx.getFloat("transmission") > 0;
    }

    // The occluder as it casts: as given, or its moment ellipse (of all of it or of its contact),
    // inflated or deflated.
    static ImagePtr shaped(const Context& ctx, ImagePtr occ)
    {
        const std::string shape = ctx.getString("shape");
        if (shape == "ellipse") occ = std::make_shared<const Image>(momentEllipse(*occ));
        if (shape == "contact") {
            const double height = ctx.isAuto("contact_height") ? autoContactHeight(*occ) : ctx.getFloat("contact_height");
            occ = std::make_shared<const Image>(contactEllipse(*occ, height));
        }
        const double grow = ctx.getFloat("inflate");
        if (grow != 0) occ = std::make_shared<const Image>(inflated(*occ, grow));
        return occ;
    }

    // A fifth of the silhouette's height (its rows holding alpha >= 0.5, highest to lowest).
    static double autoContactHeight(const Image& occ)
    {
        const AlphaStats stats = measureAlpha(occ);
        return (stats.lowestRow + 1 - stats.topRow) / 5.0;
    }

    // An input that must have the occluder's frame. (The message takes the port's name from the
    // type; `name` stays only so that the call sites, amid parameter code being rewritten, do not
    // change with it.)
    static ImagePtr frameInput(const Context& ctx, int input, const char* /*name*/, Box2i frame)
    {
        ImagePtr img = ctx.inputImage(input);
        ctx.requireSameFrame(input, *img, 0, frame);
        return img;
    }

    // The lights of the general path: each light (each virtual light in the overhead case) with
    // the group it belongs to. An area light (light_radius > 0) is soft_samples points of a disc
    // about the light, facing the pivot; a directional light's rays tilt to the same disc seen at
    // light_distance.
    struct LightSamples {
        std::vector<Light> lights;
        std::vector<int> group;
        int groups = 0;
    };

    static LightSamples areaSamples(const Context& ctx, const std::vector<Light>& lights, const glm::dvec3& pivot, double distance)
    {
        LightSamples out;
        out.groups = int(lights.size());
        const double radius = ctx.getFloat("light_radius");
        for (size_t i = 0; i < lights.size(); ++i) {
            const Light& l = lights[i];
            if (!(radius > 0)) {
                out.lights.push_back(l);
                out.group.push_back(int(i));
                continue;
            }
            glm::dvec3 w = l.directional ? l.omega : l.position - pivot;
            w = glm::length(w) > 0 ? glm::normalize(w) : l.omega;
            glm::dvec3 e1 = glm::cross(glm::dvec3(0, 1, 0), w);
            e1 = glm::length(e1) > 1e-9 ? glm::normalize(e1) : glm::dvec3(1, 0, 0);
            const glm::dvec3 e2 = glm::cross(w, e1);
            for (const glm::dvec2& o : vogelDisc(ctx.getInt("soft_samples"))) {
                const glm::dvec3 offset = radius * (o.x * e1 + o.y * e2);
                Light s = l;
                if (l.directional) s.omega = glm::normalize(distance * l.omega + offset);
                else s.position = l.position + offset;
                out.lights.push_back(s);
                out.group.push_back(int(i));
            }
        }
        return out;
    }

    Cast extendedShadow(const Context& ctx, const ImagePtr& occ, const Camera& cam, const Ground& ground, const LightSamples& sampled, bool overhead,
                        double depth) const
    {
        const std::vector<Light>& lights = sampled.lights;
        const Box2i frame = occ->frame();
        const Box2i request = frame.grown(ctx.overscan());

        // The occluder layers: the character at `depth`, and each other layer at its own. Each
        // casts with its shape (img) and receives where it is drawn (drawn: before shape and inflate).
        // With transmission a layer's colour (the character's: the source's for the first, the
        // layer as drawn for the others) tints the light it lets through.
        struct Layer {
            ImagePtr img, drawn;
            double z = 0;
            Box2i win;
            ImagePtr colour;
        };
        std::vector<Layer> layers{{occ, ctx.inputImage(0), depth, intersect(occ->dataWindow(), frame), ctx.inputImage(statsInput(ctx))}};
        for (const OtherLayer& o : kOtherLayers) {
            if (!ctx.connected(o.input)) continue;
            const double z = ctx.getFloat(o.depth);
            if (!cam.orthographic() && !(z < cam.D))
                ctx.fail(std::string("parameter '") + o.depth + "' " + std::to_string(z) + " puts the layer " + o.name + " behind the camera (camera_distance " +
                         std::to_string(cam.D) + ")");
            const ImagePtr drawn = frameInput(ctx, o.input, o.name, frame);
            const ImagePtr other = shaped(ctx, drawn);
            layers.push_back({other, drawn, z, intersect(other->dataWindow(), frame), drawn});
        }
        const bool layersReceive = layers.size() > 1;

        Primitives prims;
        prims.ground = ctx.getBool("ground");
        if (ctx.getBool("wall"))
            prims.wall = Wall{ctx.getFloat("wall_distance"), ctx.getFloat("wall_angle"), ctx.isAuto("wall_height") ? INFINITY : ctx.getFloat("wall_height")};
        if (ctx.getBool("box")) {
            const Value c = ctx.param("box_center"), sz = ctx.param("box_size");
            prims.blocks.push_back({c.v[0] - sz.v[0] / 2, c.v[0] + sz.v[0] / 2, c.v[1] - sz.v[1] / 2, c.v[1] + sz.v[1] / 2, 0, sz.v[2]});
        }
        if (ctx.getBool("step")) prims.blocks.push_back({-INFINITY, INFINITY, ctx.getFloat("step_distance"), INFINITY, 0, ctx.getFloat("step_height")});
        const ImagePtr depthImg = ctx.connected(kReceiverDepth) ? frameInput(ctx, kReceiverDepth, "receiver_depth", frame) : nullptr;
        const std::string channelName = ctx.getString("depth_channel");
        const int depthChannel = int(std::string("rgba").find(channelName[0]));
        const ImagePtr matte = ctx.connected(kReceiverMatte) ? frameInput(ctx, kReceiverMatte, "receiver_matte", frame) : nullptr;
        LookupOptions extras;
        if (!ctx.isAuto("fade")) extras.falloff.fade = ctx.getFloat("fade");
        if (!ctx.isAuto("range")) extras.falloff.range = ctx.getFloat("range");
        extras.contactSoftness = ctx.getFloat("contact_softness");
        extras.softRadius = ctx.getFloat("soft_radius");
        const int samples = ctx.getInt("soft_samples");
        extras.disc = vogelDisc(samples);

        const int pcf = ctx.getInt("pcf_radius");
        const double bias = ctx.getFloat("bias");
        // maps[l][k]: light l, layer k; a layer with nothing in the frame has no map. Every light
        // sample has its own maps, so their total is bounded (a gibibyte of texels) before any is made.
        double texels = 0;
        const double transmission = ctx.getFloat("transmission");
        const bool transmits = transmission > 0;
        for (const Layer& layer : layers)
            if (!layer.win.empty()) texels += ShadowMap::layout(cam, layer.win, ctx.getInt("map_resolution"), layer.z).texels() * (transmits ? 4 : 1);
        if (texels * double(lights.size()) > double(1 << 27))
            ctx.fail("parameter 'soft_samples' " + std::to_string(ctx.getInt("soft_samples")) + " with " + std::to_string(lights.size()) +
                     " light samples in all makes " + std::to_string(long(texels * double(lights.size()))) +
                     " shadow map texels; lower soft_samples, overhead_lights or map_resolution");
        std::vector<std::vector<std::optional<ShadowMap>>> maps(lights.size());
        // With transmission, tinted[l][k][c]: the map of what layer k stops of channel c.
        std::vector<std::vector<std::vector<ShadowMap>>> tinted(lights.size());
        bool anything = false;
        for (size_t l = 0; l < lights.size(); ++l)
            for (const Layer& layer : layers) {
                tinted[l].emplace_back();
                if (layer.win.empty()) {
                    maps[l].emplace_back();
                    continue;
                }
                maps[l].push_back(render(ctx, *layer.img, layer.win, cam, lights[l], layer.z));
                if (transmits)
                    for (int c = 0; c < 3; ++c) tinted[l].back().push_back(transmitted(*maps[l].back(), *layer.colour, transmission, c));
                anything = true;
            }
        if (!anything) return {Image(frame, Box2i{}), Image(frame, Box2i{})};

        // The ground alone is bounded by the cast of the maps' footprints, as in the paper's case;
        // other receivers may be anywhere in the request.
        Box2i region = request;
        // A soft shadow reaches past the hard one's footprint.
        const bool soft = extras.contactSoftness > 0 || extras.softRadius > 0 || ctx.getFloat("light_radius") > 0;
        // (The bound casts from the layer plane: a character at another depth takes the whole request.)
        if (prims.ground && !prims.wall && prims.blocks.empty() && !depthImg && !layersReceive && !soft && layers[0].z == 0) {
            Box2i reach;
            for (size_t l = 0; l < lights.size(); ++l)
                if (maps[l][0]) reach = unite(reach, shadowBounds(*maps[l][0], cam, ground, lights[l], request, pcf));
            region = intersect(request, reach);
        }

        const bool unionCombine = ctx.getString("overhead_combine") == "union";
        // The ground alone shades nothing it receives on; a wall, box or step can.
        const bool occluding = prims.wall || !prims.blocks.empty();
        Image out(frame, region);
        Image passed(frame, transmits ? region : Box2i{});  // the light let through
        kage::parallelFor(region.y0, region.y1, [&](int j) {
            float* o = out.row(j);
            float* t = transmits ? passed.row(j) : nullptr;
            std::vector<double> groupSum(size_t(sampled.groups));
            std::vector<int> groupCount(size_t(sampled.groups));
            // Per channel and group, with transmission: the shadow s_c of what the layers stop.
            std::vector<double> groupSumC(transmits ? 3 * size_t(sampled.groups) : 0);
            for (int i = region.x0; i < region.x1; ++i, o += 4) {
                const double u = i + 0.5, v = j + 0.5;
                // The nearest receiver: the primitives, the depth image's point, the opaque layers.
                std::optional<ReceiverHit> hit = prims.nearest(cam.ray(u, v), cam, ground);
                const auto offer = [&](const glm::dvec3& p, int layer) {
                    if (!hit || p.z > hit->p.z) hit = ReceiverHit{p, glm::dvec3(0), true, false, layer};
                };
                if (depthImg && depthImg->dataWindow().contains(i, j)) {
                    // World z in pixels, as drawn: a proxy render sees it at its own scale.
                    const double z = depthImg->at(i, j, depthChannel) / ctx.proxy();
                    if (std::isfinite(z) && (cam.orthographic() || z < cam.D)) offer(cam.layerPointAt(u, v, z), -1);
                }
                if (layersReceive)
                    for (size_t k = 0; k < layers.size(); ++k)
                        if (layers[k].drawn->at(i, j, 3) >= 0.5f) offer(cam.layerPointAt(u, v, layers[k].z), int(k));
                float s = 0;
                float sc[3] = {0, 0, 0};
                if (hit && hit->receives) {
                    const glm::dvec3 g = hit->ground ? ground.unshift(hit->p) : hit->p;
                    // Per group (a light, or a virtual light): the mean of its samples that count.
                    std::fill(groupSum.begin(), groupSum.end(), 0.0);
                    std::fill(groupCount.begin(), groupCount.end(), 0);
                    std::fill(groupSumC.begin(), groupSumC.end(), 0.0);
                    for (size_t l = 0; l < lights.size(); ++l) {
                        const Light& light = lights[l];
                        if (!lightsFace(light, *hit) || (occluding && prims.shades(hit->p, light, cam, ground))) continue;
                        // Light passes each layer in turn; a layer casts nothing on itself.
                        double through = 1, throughC[3] = {1, 1, 1};
                        bool across = false;
                        for (size_t k = 0; k < layers.size(); ++k) {
                            if (int(k) == hit->layer || !maps[l][k]) continue;
                            const double side = light.directional ? light.omega.z : light.position.z - layers[k].z;
                            across = across || side * (g.z - layers[k].z) < 0;
                            through *= 1 - lookup<true>(*maps[l][k], light, g, pcf, bias, &extras);
                            if (transmits)
                                for (int c = 0; c < 3; ++c) throughC[c] *= 1 - lookup<true>(tinted[l][k][size_t(c)], light, g, pcf, bias, &extras);
                        }
                        // A virtual light counts only from the other side of an occluder's plane.
                        if (overhead && !across) continue;
                        groupSum[size_t(sampled.group[l])] += 1 - through;
                        ++groupCount[size_t(sampled.group[l])];
                        if (transmits)
                            for (int c = 0; c < 3; ++c) groupSumC[3 * size_t(sampled.group[l]) + size_t(c)] += 1 - throughC[c];
                    }
                    double sum = 0, best = 0, sumC[3] = {0, 0, 0}, bestC[3] = {0, 0, 0};
                    int counted = 0;
                    for (int k = 0; k < sampled.groups; ++k) {
                        if (!groupCount[size_t(k)]) continue;
                        const double v = groupSum[size_t(k)] / groupCount[size_t(k)];
                        ++counted;
                        sum += v;
                        best = std::max(best, v);
                        if (transmits)
                            for (int c = 0; c < 3; ++c) {
                                const double vc = groupSumC[3 * size_t(k) + size_t(c)] / groupCount[size_t(k)];
                                sumC[c] += vc;
                                bestC[c] = std::max(bestC[c], vc);
                            }
                    }
                    if (counted) {
                        s = float(overhead && unionCombine ? best : sum / counted);
                        for (int c = 0; c < 3; ++c) sc[c] = float(overhead && unionCombine ? bestC[c] : sumC[c] / counted);
                    }
                }
                if (matte) {
                    const float m = std::clamp(matte->at(i, j, 3), 0.0f, 1.0f);
                    s *= m;
                    for (float& v : sc) v *= m;
                }
                o[0] = o[1] = o[2] = o[3] = s;
                if (t) {
                    for (int c = 0; c < 3; ++c) t[c] = std::max(0.0f, s - sc[c]);
                    t[3] = 0;
                    t += 4;
                }
            }
        });
        const Box2i bounds = out.nonZeroBounds();
        Image shadow = bounds == region ? std::move(out) : out.windowed(bounds);
        if (!transmits) return {std::move(shadow), Image(frame, Box2i{})};
        const Box2i lit = passed.nonZeroBounds();
        return {std::move(shadow), lit == region ? std::move(passed) : passed.windowed(lit)};
    }

    static double referenceFrame(const Context& ctx)
    {
        if (!ctx.isAuto("reference_frame")) return ctx.getInt("reference_frame");
        if (auto r = ctx.inputFrameRange(statsInput(ctx))) return r->first;
        return ctx.frame();
    }

    // The raw alpha's statistics at the current frame, for tracking: one pass a frame, cached.
    static std::shared_ptr<const AlphaStats> currentStats(const Context& ctx)
    {
        const int input = statsInput(ctx);
        const Hash key = Hasher().append("AlphaStats").append(ctx.inputHash(input, ctx.frame(), 0)).finish();
        return ctx.memo<AlphaStats>(key, [&] { return measureAlpha(*ctx.inputImage(input, ctx.frame(), 0)); });
    }

    static std::shared_ptr<const AlphaStats> referenceStats(const Context& ctx)
    {
        const int input = statsInput(ctx);
        const double f = referenceFrame(ctx);
        const Hash key = Hasher().append("AlphaStats").append(ctx.inputHash(input, f, 0)).finish();
        auto stats = ctx.memo<AlphaStats>(key, [&] { return measureAlpha(*ctx.inputImage(input, f, 0)); });
        if (stats->count == 0)
            ctx.fail("reference frame " + std::to_string(int(f)) + " has no pixel with alpha >= 0.5: nothing fixes the ground and the pivot (set reference_frame to a frame that shows the character)");
        return stats;
    }

    // The occluder's map for a light, at map_resolution, refused when it would be too large.
    static ShadowMap render(const Context& ctx, const Image& occ, Box2i win, const Camera& cam, const Light& light, double z)
    {
        ShadowMap m = ShadowMap::layout(cam, win, ctx.getInt("map_resolution"), z);
        if (m.texels() > double(1 << 26))
            ctx.fail("parameter 'map_resolution' " + std::to_string(ctx.getInt("map_resolution")) + " makes a shadow map of " +
                     std::to_string(m.nx) + " x " + std::to_string(m.ny) + " texels for this occluder; lower it");
        m.render(occ, cam, light);
        return m;
    }
};

} // namespace

void registerShadowMapProject(Registry& r) { r.add(std::make_unique<ShadowMapProject>()); }

} // namespace kage
