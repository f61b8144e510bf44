#include "apps/kage-view/model/shadow_controls.h"

#include "apps/kage-view/model/document.h"
#include "core/error.h"
#include "core/image.h"
#include "graph/registry.h"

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

namespace {
const NodeType& shadowType(const Registry& registry)
{
    const NodeType* t = registry.find("ShadowMapProject");
    if (!t || !sceneParams(*t)) throw Error("the registry has no ShadowMapProject");
    return *t;
}
} // namespace

ShadowParams::ShadowParams(const Registry& registry) : type_(&shadowType(registry)), handles_(sceneParams(*type_))
{
    for (const ParamSpec& spec : type_->params()) values_.push_back(spec.defaultValue);
}

ShadowParams::ShadowParams(const Document& doc, const std::string& node, double frame) : ShadowParams(doc.registry())
{
    // A parameter the node does not have (one the group does not promote) keeps its default.
    const std::vector<ParamSpec>& specs = type_->params();
    for (size_t i = 0; i < specs.size(); ++i)
        if (doc.paramSpec(node, specs[i].name)) values_[i] = doc.paramAt(node, specs[i].name, frame);
}

Value ShadowParams::value(int index) const
{
    // Keyed values held to the range, as Context::value holds them.
    Value v = values_[size_t(index)];
    const ParamSpec& spec = type_->params()[size_t(index)];
    for (size_t c = 0; c < size_t(componentCount(spec.type)); ++c) {
        if (spec.min) v.v[c] = std::max(v.v[c], *spec.min);
        if (spec.max) v.v[c] = std::min(v.v[c], *spec.max);
    }
    return v;
}

ShadowParams& ShadowParams::set(const std::string& param, Value v)
{
    const int i = type_->paramIndex(param);
    if (i < 0) throw Error("ShadowMapProject has no parameter '" + param + "'");
    values_[size_t(i)] = std::move(v);
    return *this;
}

ShadowParams& ShadowParams::set(const std::string& param, double x, double y, double z) { return set(param, Value{{x, y, z}, {}, false}); }

ShadowParams& ShadowParams::set(const std::string& param, const std::string& choice)
{
    Value v;
    if (choice == "auto") v.automatic = true;
    else v.s = choice;
    return set(param, v);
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

ShadowRig makeRig(const ShadowParams& p, double W, double H, const AlphaStats& ref, const std::optional<AlphaStats>& now)
{
    SceneInputs in;
    in.W = W;
    in.H = H;
    in.reference = [&] { return ref; };
    if (now) in.current = [&] { return *now; };
    ShadowRig rig;
    rig.scene = resolveScene(p, p.handles(), in);
    const Scene& s = rig.scene;
    rig.camera = s.camera;
    rig.ground = s.ground;
    rig.light = s.light;
    rig.pivot = s.pivot;
    // The foot and tip the artist sees are those of the character as drawn at this frame.
    rig.foot = s.pivot;
    rig.top = s.top;
    if (now && now->count > 0) {
        rig.foot.x += s.layerScale * (now->medianU - ref.medianU);
        rig.top = s.camera.layerPointAt(now->medianU, now->topRow + 0.5, s.ext.depth);
    }
    rig.distance = s.distance;
    rig.trackOffset = s.trackOffset;
    rig.directional = s.light.directional;
    rig.placed = !rig.directional && !p.isAuto(p.handles().lightPosition);
    return rig;
}

std::optional<double> effectiveValue(const ShadowRig& rig, const std::string& param)
{
    const double H = rig.camera.H;
    if (param == "ground_row") return rig.scene.groundRowSet;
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

std::optional<glm::dvec2> footPoint(const ShadowRig& rig) { return rig.camera.project(rig.ground.reshift(rig.foot)); }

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
        // L = top + s b with |L - centre| = distance, s > 0: a quadratic in s. The centre is the
        // pivot, moved as tracking moves the light.
        const glm::dvec3 centre = rig.pivot + rig.trackOffset;
        const glm::dvec3 a = rig.top - centre;
        const double A = glm::dot(b, b), B = 2 * glm::dot(a, b), C = glm::dot(a, a) - rig.distance * rig.distance;
        const double disc = B * B - 4 * A * C;
        if (disc < 0) return fail("no light at this light_distance casts the tip there: increase light_distance");
        const double s = (-B + std::sqrt(disc)) / (2 * A);
        if (!(s > 0)) return fail("no light at this light_distance casts the tip there: increase light_distance");
        omega = (rig.top + s * b - centre) / rig.distance;
    }
    LightAngles out;
    out.elevation = glm::degrees(std::asin(std::clamp(omega.y, -1.0, 1.0)));
    out.azimuth = glm::degrees(std::atan2(omega.x, omega.z));
    Light check = rig.light;
    check.omega = Light::direction(out.azimuth, out.elevation);
    check.position = rig.pivot + rig.trackOffset + rig.distance * check.omega;
    if (!check.lights(rig.ground)) return fail("that light would be below the ground");
    return out;
}

std::optional<glm::dvec2> shiftForFoot(const ShadowRig& rig, glm::dvec2 wanted)
{
    const auto g = rig.ground.receiver(rig.camera, wanted.x, wanted.y);
    if (!g) return std::nullopt;
    // The ground plane is spanned by e_x and d (orthonormal), and the feet lie on it.
    const glm::dvec3 off = *g - rig.foot;
    return glm::dvec2(off.x, glm::dot(off, rig.ground.d));
}

} // namespace kage::view
