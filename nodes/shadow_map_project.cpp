// ShadowMapProject: the cast shadow of shared/shadow-model.md, computed with a shadow map as the
// paper does. The occluder (the character's simplified alpha in the layer plane) is rendered from
// the light into a map of depth and alpha; every receiver point on the virtual ground is projected
// into that map and tested against its depth, with percentage-closer filtering. The result is a
// coverage matte (s in all four channels) over the part of the frame, plus the overscan asked for,
// that the shadow can reach.
//
// The map's image plane is the layer plane itself (an off-axis projection from the light), so its
// texels line up with the occluder's pixels and it needs to cover only the occluder's data window;
// `map_resolution` texels span the layer's longer side.
#include "graph/evaluator.h"
#include "graph/registry.h"
#include "nodes/shadow_geometry.h"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include "core/parallel.h"

#include <algorithm>
#include <cmath>

namespace kage {
namespace {

using namespace shadow;

// Measurements of the raw alpha of a frame: what fixes the ground row and the light's pivot.
struct AlphaStats {
    int count = 0;         // pixels with alpha >= 0.5
    int lowestRow = -1;    // j_max
    double medianU = 0;    // median pixel-centre u
    size_t bytes() const { return 0; }
};

AlphaStats measure(const Image& img)
{
    const Box2i win = intersect(img.dataWindow(), img.frame());
    std::vector<int> perColumn(size_t(std::max(0, win.width())), 0);
    AlphaStats s;
    for (int y = win.y0; y < win.y1; ++y) {
        const float* p = img.pixel(win.x0, y);
        for (int x = win.x0; x < win.x1; ++x, p += 4)
            if (p[3] >= 0.5f) {
                ++perColumn[size_t(x - win.x0)];
                ++s.count;
                s.lowestRow = std::max(s.lowestRow, y);
            }
    }
    if (s.count == 0) return s;
    // The median of the sorted u values; for an even count the mean of the two middle ones.
    const auto uAt = [&](long rank) {
        long seen = 0;
        for (size_t i = 0; i < perColumn.size(); ++i) {
            seen += perColumn[i];
            if (seen > rank) return double(win.x0 + int(i)) + 0.5;
        }
        return double(win.x1) - 0.5;
    };
    s.medianU = 0.5 * (uAt((s.count - 1) / 2) + uAt(s.count / 2));
    return s;
}

struct ShadowMap {
    double halfW = 0, halfH = 0;  // to turn world points into image coordinates
    double u0 = 0, v0 = 0, texel = 1;
    int nx = 0, ny = 0;
    std::vector<float> depth, alpha;
};

double bilinear(const Image& img, double u, double v)
{
    const double x = u - 0.5, y = v - 0.5;
    const int i = int(std::floor(x)), j = int(std::floor(y));
    const double fx = x - i, fy = y - j;
    const auto a = [&](int ii, int jj) { return img.frame().contains(ii, jj) ? double(img.at(ii, jj, 3)) : 0.0; };
    return (1 - fy) * ((1 - fx) * a(i, j) + fx * a(i + 1, j)) + fy * ((1 - fx) * a(i, j + 1) + fx * a(i + 1, j + 1));
}

class ShadowMapProject final : public NodeType {
public:
    ShadowMapProject() : NodeType("ShadowMapProject", 1, "Casts the occluder's alpha from a light onto the virtual ground, with a shadow map.")
    {
        addInput({"occluder", imagePort, false, "the occluder matte in the layer plane (after simplification)"});
        addInput({"source", imagePort, true, "the raw character, whose alpha fixes the ground row and the pivot; unconnected: the occluder"});
        addOutput({"out", imagePort, false, "shadow coverage s in all four channels"});
        addParam(autoDefault(floatParam("camera_distance", 0, 1, std::nullopt, "distance D of the camera from the layer plane, pixels; auto: 3 H")));
        addParam(autoDefault(floatParam("horizon_row", 0, std::nullopt, std::nullopt, "output row of the horizon; auto: H / 2")));
        addParam(autoDefault(floatParam("ground_row", 0, std::nullopt, std::nullopt, "image row of the ground line; auto: below the lowest opaque row of the reference frame")));
        addParam(floatParam("declination", 90, 0, 180, "tilt of the ground in degrees, in (0, 180): 90 level, less rises toward a wall, more falls away"));
        addParam(vec2Param("shift", {0, 0}, "lateral shift of the shadow in the ground plane, along x and along the receding direction, pixels"));
        addParam(enumParam("light_type", {"point", "directional"}, "point", "a point light, or parallel rays"));
        addParam(floatParam("light_azimuth", 30, -360, 360, "degrees: 0 on the viewer's side, 90 right, 180 behind the character"));
        addParam(floatParam("light_elevation", 45, -90, 90, "degrees above the horizontal; 90 is straight overhead"));
        addParam(autoDefault(floatParam("light_distance", 0, 0, std::nullopt, "distance of a point light from the pivot, pixels; auto: 2 H")));
        addParam(autoDefault(vec3Param("light_position", {0, 0, 0}, "world position of a point light; overrides azimuth, elevation and distance; auto: from those")));
        addParam(autoDefault(intParam("reference_frame", 0, std::nullopt, std::nullopt, "frame that fixes the automatic ground row and the pivot; auto: the input's first frame")));
        addParam(intParam("map_resolution", 2048, 16, 16384, "shadow map texels across the layer's longer side"));
        addParam(floatParam("bias", 0.1, 0, 1000, "depth bias of the shadow map test, pixels"));
        addParam(intParam("pcf_radius", 1, 0, 16, "percentage-closer filter radius, texels"));
        addParam(enumParam("overhead", {"auto", "on", "off"}, "auto", "virtual lights for a light in or near the layer plane: auto when within overhead_threshold of it"));
        addParam(floatParam("overhead_threshold", 10, 0.01, 89, "degrees from the layer plane within which overhead auto switches to virtual lights"));
        ParamSpec lights = intParam("overhead_lights", 4, 2, 64, "number of virtual lights, even, placed axisymmetrically about the layer plane");
        lights.even = true;
        addParam(lights);
        addParam(autoDefault(floatParam("overhead_spread", 0, 0, std::nullopt, "distance of the virtual lights from the light, pixels; auto: light_distance tan(overhead_threshold)")));
        addParam(enumParam("overhead_combine", {"mean", "union"}, "mean", "how the virtual lights' shadows combine: their mean, or their maximum"));
        addParam(enumParam("track", {"auto", "on", "off"}, "auto", "move the light with the character's median column; auto: when the overhead case is active"));
    }

    void hash(const Context& ctx, int output, Hasher& h) const override
    {
        hashParamsAndInputs(ctx, h);
        h.append(output).append(ctx.overscan());
        const int stats = statsInput(ctx);
        h.append(ctx.inputHash(stats, referenceFrame(ctx), 0));
    }

    Result compute(const Context& ctx, int) const override
    {
        const ImagePtr occ = ctx.inputImage(0);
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
        const double groundRow = ctx.isAuto("ground_row") ? ref.lowestRow + 1 : ctx.getFloat("ground_row");
        const Value shift = ctx.param("shift");
        const Ground ground = Ground::make(H, groundRow, declination, {shift.v[0], shift.v[1]});

        const glm::dvec3 pivot(ref.medianU - W / 2, ground.yg, 0);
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
            if (now.count > 0) light.position.x += now.medianU - ref.medianU;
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
        // The lights that reach the ground's lit side; a single light must, virtual lights each count
        // only where they do.
        std::vector<Light> lit;
        for (const Light& l : lights)
            if (l.lights(ground)) lit.push_back(l);
        // No shadow at all: nothing to occlude, the camera sees the ground's underside, or no light
        // is above it.
        if (occWin.empty() || ground.side(cam.position()) <= 0 || lit.empty())
            return Result::image(Image(frame, Box2i{}));

        const int pcf = ctx.getInt("pcf_radius");
        const double bias = ctx.getFloat("bias");
        std::vector<ShadowMap> maps;
        Box2i reach;
        for (const Light& l : lit) {
            maps.push_back(render(ctx, *occ, occWin, cam, l));
            reach = unite(reach, shadowBounds(maps.back(), cam, ground, l, request, pcf));
        }
        const Box2i region = intersect(request, reach);
        const bool unionCombine = ctx.getString("overhead_combine") == "union";
        Image out(frame, region);
        kage::parallelFor(region.y0, region.y1, [&](int j) {
            float* o = out.row(j);
            for (int i = region.x0; i < region.x1; ++i, o += 4) {
                const auto g = ground.receiver(cam, i + 0.5, j + 0.5);
                float s = 0;
                if (g) {
                    const glm::dvec3 q = ground.unshift(*g);
                    if (!overhead) {
                        s = float(lookup(maps[0], lit[0], q, pcf, bias));
                    } else {
                        // A virtual light counts at G only from the other side of the layer plane.
                        double sum = 0, best = 0;
                        int counted = 0;
                        for (size_t k = 0; k < lit.size(); ++k) {
                            const double side = lit[k].directional ? lit[k].omega.z : lit[k].position.z;
                            if (!(side * q.z < 0)) continue;
                            const double v = lookup(maps[k], lit[k], q, pcf, bias);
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
        return Result::image(bounds == region ? std::move(out) : out.windowed(bounds));
    }

private:
    static int statsInput(const Context& ctx) { return ctx.connected(1) ? 1 : 0; }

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
        return ctx.memo<AlphaStats>(key, [&] { return measure(*ctx.inputImage(input, ctx.frame(), 0)); });
    }

    static std::shared_ptr<const AlphaStats> referenceStats(const Context& ctx)
    {
        const int input = statsInput(ctx);
        const double f = referenceFrame(ctx);
        const Hash key = Hasher().append("AlphaStats").append(ctx.inputHash(input, f, 0)).finish();
        auto stats = ctx.memo<AlphaStats>(key, [&] { return measure(*ctx.inputImage(input, f, 0)); });
        if (stats->count == 0)
            ctx.fail("reference frame " + std::to_string(int(f)) + " has no pixel with alpha >= 0.5: nothing fixes the ground and the pivot (set reference_frame to a frame that shows the character)");
        return stats;
    }

    // Renders the occluder from the light: for each texel of the layer plane, its depth from the
    // light and its alpha.
    static ShadowMap render(const Context& ctx, const Image& occ, Box2i win, const Camera& cam, const Light& light)
    {
        ShadowMap m;
        m.halfW = cam.W / 2;
        m.halfH = cam.H / 2;
        m.texel = std::max(cam.W, cam.H) / ctx.getInt("map_resolution");
        // One pixel more on each side: bilinear sampling reaches half a pixel beyond the window.
        m.u0 = win.x0 - 1;
        m.v0 = win.y0 - 1;
        m.nx = int(std::ceil((win.width() + 2) / m.texel));
        m.ny = int(std::ceil((win.height() + 2) / m.texel));
        if (double(m.nx) * m.ny > double(1 << 26))
            ctx.fail("parameter 'map_resolution' " + std::to_string(ctx.getInt("map_resolution")) + " makes a shadow map of " +
                     std::to_string(m.nx) + " x " + std::to_string(m.ny) + " texels for this occluder; lower it");
        m.depth.resize(size_t(m.nx) * size_t(m.ny));
        m.alpha.resize(m.depth.size());
        kage::parallelFor(0, m.ny, [&](int b) {
            for (int a = 0; a < m.nx; ++a) {
                const double u = m.u0 + (a + 0.5) * m.texel, v = m.v0 + (b + 0.5) * m.texel;
                const glm::dvec3 q = cam.layerPoint(u, v);
                const size_t k = size_t(b) * size_t(m.nx) + size_t(a);
                m.alpha[k] = float(bilinear(occ, u, v));
                m.depth[k] = float(light.directional ? glm::dot(light.omega, q) : glm::length(light.position - q));
            }
        });
        return m;
    }

    // The filtered shadow at receiver point g (already unshifted): g projected into the map along
    // the light's ray, and each texel of the filter footprint that is nearer the light than g (by
    // more than the bias) contributing its alpha.
    static double lookup(const ShadowMap& m, const Light& light, const glm::dvec3& g, int pcf, double bias)
    {
        glm::dvec3 q;
        double depth;
        if (light.directional) {
            if (light.omega.z == 0) return 0;
            q = g - (g.z / light.omega.z) * light.omega;
            depth = glm::dot(light.omega, g);
        } else {
            const glm::dvec3 l = light.position;
            if (l.z == g.z) return 0;
            const double s = l.z / (l.z - g.z);
            if (!(s > 0)) return 0;  // the map's plane is behind the light
            q = l + s * (g - l);
            depth = glm::length(g - l);
        }
        const double fa = (q.x + m.halfW - m.u0) / m.texel - 0.5;
        const double fb = (m.halfH - q.y - m.v0) / m.texel - 0.5;
        const int a0 = int(std::floor(fa)), b0 = int(std::floor(fb));
        if (a0 + pcf + 1 < 0 || b0 + pcf + 1 < 0 || a0 - pcf >= m.nx || b0 - pcf >= m.ny) return 0;
        const double wx = fa - a0, wy = fb - b0;
        const auto occluded = [&](int a, int b) -> double {
            if (a < 0 || b < 0 || a >= m.nx || b >= m.ny) return 0;
            const size_t k = size_t(b) * size_t(m.nx) + size_t(a);
            const bool nearer = light.directional ? m.depth[k] > depth + bias : m.depth[k] < depth - bias;
            return nearer ? m.alpha[k] : 0.0;
        };
        double sum = 0;
        for (int dy = -pcf; dy <= pcf; ++dy)
            for (int dx = -pcf; dx <= pcf; ++dx) {
                const int a = a0 + dx, b = b0 + dy;
                sum += (1 - wy) * ((1 - wx) * occluded(a, b) + wx * occluded(a + 1, b)) +
                       wy * ((1 - wx) * occluded(a, b + 1) + wx * occluded(a + 1, b + 1));
            }
        return sum / double((2 * pcf + 1) * (2 * pcf + 1));
    }

    // The part of the output the shadow can reach: the map's footprint (grown by the filter's
    // reach) cast onto the ground and seen by the camera. Each step is a projective map whose
    // denominator is positive at the four corners, so the convex footprint stays convex and its
    // corners bound it; when a corner casts to no point on the ground (the shadow runs to the
    // horizon), the whole request is the bound.
    static Box2i shadowBounds(const ShadowMap& m, const Camera& cam, const Ground& ground, const Light& light, Box2i request, int pcf)
    {
        const double grow = (pcf + 1) * m.texel;
        const double us[2] = {m.u0 - grow, m.u0 + m.nx * m.texel + grow};
        const double vs[2] = {m.v0 - grow, m.v0 + m.ny * m.texel + grow};
        double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
        for (double u : us)
            for (double v : vs) {
                const auto g = castOnGround(light, ground, cam.layerPoint(u, v));
                if (!g) return request;
                const auto p = cam.project(ground.reshift(*g));
                if (!p) return request;
                x0 = std::min(x0, p->x);
                x1 = std::max(x1, p->x);
                y0 = std::min(y0, p->y);
                y1 = std::max(y1, p->y);
            }
        const auto clampInt = [](double d) { return int(std::clamp(d, -1e8, 1e8)); };
        return Box2i{clampInt(std::floor(x0)) - 1, clampInt(std::floor(y0)) - 1, clampInt(std::ceil(x1)) + 1, clampInt(std::ceil(y1)) + 1};
    }
};

} // namespace

void registerShadowMapProject(Registry& r) { r.add(std::make_unique<ShadowMapProject>()); }

} // namespace kage
