#include "nodes/shadow_scene.h"

#include "core/error.h"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <cmath>
#include <string>

namespace kage::shadow {

namespace {

[[noreturn]] void fail(const std::string& message) { throw SceneError(message); }

std::string number(double x) { return std::to_string(x); }

// The camera, and the ground row and feet line of the character's layer at its depth
// (docs/shadow-extensions.md): the ground passes under its feet there, through the line at world
// y yFeet, z depth; the pivot stands on that line.
void placeCharacter(Scene& s, const ParamSource& p, const SceneParams& h, const SceneInputs& in)
{
    const double W = in.W, H = in.H;
    const double declination = p.get(h.declination);
    if (!(declination > 0 && declination < 180)) fail("parameter 'declination' must lie in (0, 180), not " + number(declination));
    Camera& cam = s.camera;
    cam.W = W;
    cam.H = H;
    cam.D = p.unlessAuto(h.cameraDistance).value_or(3 * H);
    cam.cy = H / 2 - p.unlessAuto(h.horizonRow).value_or(H / 2);
    s.reference = in.reference();
    const AlphaStats& ref = s.reference;
    double groundRow = p.unlessAuto(h.groundRow).value_or(ref.lowestRow + 1);
    s.groundRowSet = groundRow;
    const double depth = p.get(h.depth);
    if (!cam.orthographic() && !(depth < cam.D))
        fail("parameter 'depth' " + number(depth) + " puts the character's layer behind the camera (camera_distance " + number(cam.D) + ")");
    s.layerScale = cam.scaleAt(depth);
    double yFeet = 0;
    if (depth != 0) {
        yFeet = cam.cy + s.layerScale * (H / 2 - groundRow - cam.cy);
        const double th = glm::radians(declination);
        groundRow = H / 2 - (yFeet + depth * std::cos(th) / std::sin(th));
    }
    const Vec2 shift = p.get(h.shift);
    s.ground = Ground::make(H, groundRow, declination, {shift[0], shift[1]});
    s.pivot = depth == 0 ? glm::dvec3(ref.medianU - W / 2, s.ground.yg, 0) : glm::dvec3(s.layerScale * (ref.medianU - W / 2), yFeet, depth);
    s.top = cam.layerPointAt(ref.medianU, ref.topRow + 0.5, depth);
    s.ext.depth = depth;
}

// The light as set (azimuth and elevation at light_distance from the pivot, or light_position),
// whether the overhead case holds, and the tracking of the character.
void placeLight(Scene& s, const ParamSource& p, const SceneParams& h, const SceneInputs& in)
{
    const double H = in.H;
    Light& light = s.light;
    light.directional = p.get(h.lightType) == LightType::Directional;
    light.omega = Light::direction(p.get(h.lightAzimuth), p.get(h.lightElevation));
    const double r = p.unlessAuto(h.lightDistance).value_or(2 * H);
    s.distance = r;
    const bool placed = !light.directional && !p.isAuto(h.lightPosition);
    if (placed) {
        const Vec3 l = p.get(h.lightPosition);
        light.position = {l[0], l[1], l[2]};
        s.distance = glm::length(light.position - s.pivot);
    } else {
        light.position = s.pivot + r * light.omega;
    }

    // The overhead case, decided per frame from this frame's values: the direction from the pivot
    // to the light lies within the threshold of the layer plane. That direction is omega itself
    // unless light_position places the light (then L - P0, before any tracking), so a
    // light_distance of 0 does not make the light edge-on.
    const double threshold = glm::radians(p.get(h.overheadThreshold));
    const glm::dvec3 toLight = placed ? light.position - s.pivot : light.omega;
    const double len = glm::length(toLight);
    const Overhead mode = p.get(h.overhead);
    s.overhead = mode == Overhead::On || (mode == Overhead::Auto && (len == 0 || std::abs(toLight.z / len) < std::sin(threshold)));
    const Track track = p.get(h.track);
    if (!light.directional && (track == Track::On || (track == Track::Auto && s.overhead)) && in.current) {
        // Follow the character: the light's x moves with the median column since the reference
        // frame. An empty current frame keeps offset 0.
        const AlphaStats now = in.current();
        if (now.count > 0) s.trackOffset.x = s.layerScale * (now.medianU - s.reference.medianU);
        light.position += s.trackOffset;
    }

    s.combine = p.get(h.overheadCombine);
    if (!s.overhead) {
        s.lights.push_back(light);
        return;
    }
    const int n = p.get(h.overheadLights);
    if (n % 2 != 0) fail("parameter 'overhead_lights' must be even, not " + std::to_string(n));
    const double spread = p.unlessAuto(h.overheadSpread).value_or(s.distance * std::tan(threshold));
    for (int k = 0; k < n; ++k) {
        const double a = glm::radians((2 * k + 1) * 180.0 / n);
        const glm::dvec3 offset(std::cos(a), 0, std::sin(a));
        Light v = light;
        if (light.directional) v.omega = glm::normalize(light.omega + std::tan(threshold) * offset);
        else v.position = light.position + spread * offset;
        s.lights.push_back(v);
    }
}

// Receivers beside the ground, the other layers' depths and the cast's softness.
void readExtensions(Scene& s, const ParamSource& p, const SceneParams& h, const SceneInputs& in)
{
    Extensions& e = s.ext;
    e.noGround = !p.get(h.ground);
    if (p.get(h.wall)) e.wall = Wall{p.get(h.wallDistance), p.get(h.wallAngle), p.unlessAuto(h.wallHeight).value_or(INFINITY)};
    if (p.get(h.box)) {
        const Vec2 c = p.get(h.boxCenter);
        const Vec3 sz = p.get(h.boxSize);
        e.blocks.push_back({c[0] - sz[0] / 2, c[0] + sz[0] / 2, c[1] - sz[1] / 2, c[1] + sz[1] / 2, 0, sz[2]});
    }
    if (p.get(h.step)) e.blocks.push_back({-INFINITY, INFINITY, p.get(h.stepDistance), INFINITY, 0, p.get(h.stepHeight)});
    e.receiverDepth = in.receiverDepth;
    e.receiverMatte = in.receiverMatte;
    for (int k : in.otherLayers) {
        const double z = p.get(h.otherDepth[size_t(k)]);
        if (!s.camera.orthographic() && !(z < s.camera.D)) {
            const std::string param = p.type().params()[size_t(h.otherDepth[size_t(k)].index())].name;
            const std::string layer = param.substr(0, param.size() - std::string("_depth").size());
            fail("parameter '" + param + "' " + number(z) + " puts the layer " + layer + " behind the camera (camera_distance " + number(s.camera.D) + ")");
        }
        e.otherDepths.push_back(z);
    }
    if (const auto f = p.unlessAuto(h.fade)) e.falloff.fade = *f;
    if (const auto r = p.unlessAuto(h.range)) e.falloff.range = *r;
    e.contactSoftness = p.get(h.contactSoftness);
    e.softRadius = p.get(h.softRadius);
    e.lightRadius = p.get(h.lightRadius);
    e.transmission = p.get(h.transmission);
}

} // namespace

Scene resolveScene(const ParamSource& p, const SceneParams& h, const SceneInputs& in)
{
    Scene s;
    placeCharacter(s, p, h, in);
    placeLight(s, p, h, in);
    readExtensions(s, p, h, in);
    s.mapResolution = p.get(h.mapResolution);
    s.pcf = p.get(h.pcfRadius);
    s.bias = p.get(h.bias);
    s.softSamples = p.get(h.softSamples);
    s.depthChannel = p.get(h.depthChannel);
    return s;
}

LightSamples areaSamples(const Scene& scene)
{
    LightSamples out;
    out.groups = int(scene.lights.size());
    const double radius = scene.ext.lightRadius;
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        const Light& l = scene.lights[i];
        if (!(radius > 0)) {
            out.lights.push_back(l);
            out.group.push_back(int(i));
            continue;
        }
        // A disc about the light, facing the pivot; a directional light's rays tilt to the same
        // disc seen at light_distance.
        glm::dvec3 w = l.directional ? l.omega : l.position - scene.pivot;
        w = glm::length(w) > 0 ? glm::normalize(w) : l.omega;
        glm::dvec3 e1 = glm::cross(glm::dvec3(0, 1, 0), w);
        e1 = glm::length(e1) > 1e-9 ? glm::normalize(e1) : glm::dvec3(1, 0, 0);
        const glm::dvec3 e2 = glm::cross(w, e1);
        for (const glm::dvec2& o : vogelDisc(scene.softSamples)) {
            const glm::dvec3 offset = radius * (o.x * e1 + o.y * e2);
            Light s = l;
            if (l.directional) s.omega = glm::normalize(scene.distance * l.omega + offset);
            else s.position = l.position + offset;
            out.lights.push_back(s);
            out.group.push_back(int(i));
        }
    }
    return out;
}

} // namespace kage::shadow
