#include "apps/kage-view/model/shadow_controls.h"

#include "apps/kage-view/model/document.h"
#include "core/image.h"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace kage::view {

using namespace shadow;

bool isShadowNode(const Document& doc, const std::string& node)
{
    const NodeDesc* n = doc.graph().find(node);
    if (!n) return false;
    if (n->type == "ShadowMapProject") return true;
    return n->group && n->group->param("light_azimuth") && n->group->param("light_elevation");
}

ShadowParams readShadowParams(const Document& doc, const std::string& node, double frame)
{
    ShadowParams p;
    const auto value = [&](const char* name) -> std::optional<Value> {
        if (!doc.paramSpec(node, name)) return std::nullopt;
        return doc.paramAt(node, name, frame);
    };
    const auto number = [&](const char* name, double fallback) {
        const auto v = value(name);
        return v && !v->automatic ? v->v[0] : fallback;
    };
    const auto autoOr = [&](const char* name) -> std::optional<double> {
        const auto v = value(name);
        if (!v || v->automatic) return std::nullopt;
        return v->v[0];
    };
    p.azimuth = number("light_azimuth", 30);
    p.elevation = number("light_elevation", 45);
    p.distance = autoOr("light_distance");
    p.groundRow = autoOr("ground_row");
    p.declination = number("declination", 90);
    if (const auto s = value("shift")) p.shift = {s->v[0], s->v[1]};
    p.cameraDistance = autoOr("camera_distance");
    p.horizonRow = autoOr("horizon_row");
    if (const auto t = value("light_type")) p.directional = t->s == "directional";
    if (const auto l = value("light_position")) p.placed = !l->automatic && !p.directional;
    return p;
}

std::string shadowSourceLink(const Document& doc, const std::string& node)
{
    const NodeDesc* n = doc.graph().find(node);
    if (!n) return "";
    for (const char* port : {"source", "occluder"}) {
        auto it = n->inputs.find(port);
        if (it != n->inputs.end()) return it->second.text();
    }
    return "";
}

ShadowRig makeRig(const ShadowParams& p, double W, double H, const AlphaStats& ref)
{
    // The same scene ShadowMapProject builds from the same values (nodes/shadow_map_project.cpp).
    ShadowRig rig;
    rig.camera.W = W;
    rig.camera.H = H;
    rig.camera.D = p.cameraDistance.value_or(3 * H);
    rig.camera.cy = H / 2 - p.horizonRow.value_or(H / 2);
    const double groundRow = p.groundRow.value_or(ref.lowestRow + 1);
    rig.ground = Ground::make(H, groundRow, p.declination, p.shift);
    rig.pivot = {ref.medianU - W / 2, rig.ground.yg, 0};
    rig.top = rig.camera.layerPoint(ref.medianU, ref.topRow + 0.5);
    rig.distance = p.distance.value_or(2 * H);
    rig.directional = p.directional;
    rig.light.directional = p.directional;
    rig.light.omega = Light::direction(p.azimuth, p.elevation);
    rig.light.position = rig.pivot + rig.distance * rig.light.omega;
    return rig;
}

std::optional<double> effectiveValue(const ShadowRig& rig, const std::string& param)
{
    const double H = rig.camera.H;
    if (param == "ground_row") return H / 2 - rig.ground.yg;
    if (param == "light_distance") return rig.distance;
    if (param == "camera_distance") return rig.camera.D;
    if (param == "horizon_row") return H / 2 - rig.camera.cy;
    return std::nullopt;
}

glm::dvec2 discFromLight(double azimuthDeg, double elevationDeg)
{
    const double rho = std::clamp((90 - elevationDeg) / 90, 0.0, 1.0);
    const double phi = glm::radians(azimuthDeg);
    return {rho * std::sin(phi), rho * std::cos(phi)};
}

LightAngles lightFromDisc(glm::dvec2 d)
{
    const double rho = std::min(1.0, glm::length(d));
    LightAngles a;
    a.elevation = 90 * (1 - rho);
    // At the centre the azimuth is undefined; straight overhead needs none.
    a.azimuth = rho > 0 ? glm::degrees(std::atan2(d.x, d.y)) : 0;
    return a;
}

std::optional<glm::dvec2> tipPoint(const ShadowRig& rig)
{
    if (!rig.light.lights(rig.ground)) return std::nullopt;
    const auto t = castOnGround(rig.light, rig.ground, rig.top);
    if (!t) return std::nullopt;
    return rig.camera.project(rig.ground.reshift(*t));
}

std::optional<glm::dvec2> footPoint(const ShadowRig& rig) { return rig.camera.project(rig.ground.reshift(rig.pivot)); }

std::optional<LightAngles> solveTip(const ShadowRig& rig, glm::dvec2 wanted, std::string* why)
{
    const auto fail = [&](const char* w) -> std::optional<LightAngles> {
        if (why) *why = w;
        return std::nullopt;
    };
    const auto g = rig.ground.receiver(rig.camera, wanted.x, wanted.y);
    if (!g) return fail("that point is not on the ground");
    // The tip at G is the unshifted shadow at G - shift: the light lies on the line from that
    // point through the top of the character, beyond it.
    const glm::dvec3 t = rig.ground.unshift(*g);
    const glm::dvec3 b = rig.top - t;
    if (glm::length(b) == 0) return fail("the tip cannot be the character's own top");
    glm::dvec3 omega;
    if (rig.directional) {
        omega = glm::normalize(b);
    } else {
        // L = top + s b with |L - pivot| = distance, s > 0: a quadratic in s.
        const glm::dvec3 a = rig.top - rig.pivot;
        const double A = glm::dot(b, b), B = 2 * glm::dot(a, b), C = glm::dot(a, a) - rig.distance * rig.distance;
        const double disc = B * B - 4 * A * C;
        if (disc < 0) return fail("no light at this light_distance casts the tip there: increase light_distance");
        const double s = (-B + std::sqrt(disc)) / (2 * A);
        if (!(s > 0)) return fail("no light at this light_distance casts the tip there: increase light_distance");
        omega = (rig.top + s * b - rig.pivot) / rig.distance;
    }
    LightAngles out;
    out.elevation = glm::degrees(std::asin(std::clamp(omega.y, -1.0, 1.0)));
    out.azimuth = glm::degrees(std::atan2(omega.x, omega.z));
    Light check = rig.light;
    check.omega = Light::direction(out.azimuth, out.elevation);
    check.position = rig.pivot + rig.distance * check.omega;
    if (!check.lights(rig.ground)) return fail("that light would be below the ground");
    return out;
}

std::optional<glm::dvec2> shiftForFoot(const ShadowRig& rig, glm::dvec2 wanted)
{
    const auto g = rig.ground.receiver(rig.camera, wanted.x, wanted.y);
    if (!g) return std::nullopt;
    // The ground plane is spanned by e_x and d (orthonormal), and the pivot lies on it.
    const glm::dvec3 off = *g - rig.pivot;
    return glm::dvec2(off.x, glm::dot(off, rig.ground.d));
}

} // namespace kage::view
