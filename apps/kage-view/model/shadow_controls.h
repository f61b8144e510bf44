#pragma once
// The math behind the viewer's shadow controls (the paper's "intuitive editing"), on the geometry
// of nodes/shadow_geometry.h and the parameter names of shared/shadow-model.md:
// - the light controller: a disc seen from above, the layer plane its horizontal diameter, the
//   viewer's side down; the handle's angle is light_azimuth and its distance from the centre
//   (90 - light_elevation) / 90, so straight overhead is the centre and the horizon the rim;
// - the ground line at image row ground_row;
// - the lateral shift, dragged as the shadow's foot point on the ground;
// - the shadow's tip: where the top of the character casts, and the inverse, the light (azimuth
//   and elevation at the current distance) that puts the tip at a wanted image point.
// No window here: the app draws these, the tests check them.
#include "nodes/shadow_scene.h"

#include <glm/vec2.hpp>

#include <optional>
#include <string>

namespace kage {
class Image;
class Registry;
}

namespace kage::view {

class Document;

// The reference frame's alpha measured as ShadowMapProject measures it (nodes/shadow_geometry.h).
using shadow::AlphaStats;
using shadow::measureAlpha;

// Whether a node of the document is one the controls drive: a ShadowMapProject, or a group that
// promotes light_azimuth and light_elevation (the shadow group).
bool isShadowNode(const Document& doc, const std::string& node);

// The values a shadow node's ShadowMapProject sees at one frame, read through the node type's own
// declarations (nodes/shadow_scene.h): the document's values (a group's promoted parameters),
// else the type's defaults. `set` overrides a value by its user-facing name, for what a control
// tries before it edits and for tests.
class ShadowParams final : public ParamSource {
public:
    explicit ShadowParams(const Registry& registry);  // every parameter at its default
    ShadowParams(const Document& doc, const std::string& node, double frame);

    const NodeType& type() const override { return *type_; }
    Value value(int index) const override;
    const shadow::SceneParams& handles() const { return *handles_; }

    // Throws kage::Error for a name the type does not have.
    ShadowParams& set(const std::string& param, Value v);
    ShadowParams& set(const std::string& param, double x, double y = 0, double z = 0);
    ShadowParams& set(const std::string& param, const std::string& choice);

private:
    const NodeType* type_ = nullptr;
    const shadow::SceneParams* handles_ = nullptr;
    std::vector<Value> values_;
};

// The top-level link feeding the character into a shadow node (its "source" input, else its
// "occluder"): what the reference frame's statistics are measured on. "" when unconnected.
std::string shadowSourceLink(const Document& doc, const std::string& node);

// The scene the controls edit, at one frame of a W x H layer: the one the node casts from
// (shadow::resolveScene), and what the handles need of it.
struct ShadowRig {
    shadow::Scene scene;
    shadow::Camera camera;
    shadow::Ground ground;
    shadow::Light light;  // as set and tracked; its virtual lights are not handles
    glm::dvec3 pivot{0};
    glm::dvec3 foot{0};  // the character's feet as drawn at the frame: the pivot, moved with the median column
    glm::dvec3 top{0};  // the occluder point whose shadow is the tip: the feet's column, on the top row
    double distance = 0;
    glm::dvec3 trackOffset{0};  // tracking moves the light by this from where the angles put it
    bool directional = false;
    bool placed = false;  // light_position places the light: azimuth and elevation do nothing
};
// `now`: the current frame's statistics: a light that tracks the character follows them, and the
// tip is that of the character as drawn at the frame (without them, both as at the reference). Throws kage::Error when the values make no
// scene, with the node's own message.
ShadowRig makeRig(const ShadowParams& p, double W, double H, const AlphaStats& ref, const std::optional<AlphaStats>& now = std::nullopt);

// The value an "auto" parameter of the rig stands for (ground_row, light_distance,
// camera_distance, horizon_row), for turning auto off without the shadow jumping; nothing for
// other parameters.
std::optional<double> effectiveValue(const ShadowRig& rig, const std::string& param);

// The light controller disc, in disc units (radius 1, x right, y down toward the viewer).
glm::dvec2 discFromLight(double azimuthDeg, double elevationDeg);
struct LightAngles {
    double azimuth = 0, elevation = 0;
};
LightAngles lightFromDisc(glm::dvec2 disc);  // clamped to the disc

// Image points of the shadow's tip (the cast of `top`) and foot (the pivot, shifted), or nothing
// when they do not land on the ground in view.
std::optional<glm::dvec2> tipPoint(const ShadowRig& rig);
std::optional<glm::dvec2> footPoint(const ShadowRig& rig);

// The light that casts the tip onto image point `wanted`, at the rig's distance (a point light)
// or as a direction (a directional one). Nothing, with `why`, when no light of that distance can:
// the point is not on the ground, or too far for the light to reach.
std::optional<LightAngles> solveTip(const ShadowRig& rig, glm::dvec2 wanted, std::string* why = nullptr);
// The shift that puts the foot point at image point `wanted`.
std::optional<glm::dvec2> shiftForFoot(const ShadowRig& rig, glm::dvec2 wanted);

} // namespace kage::view
