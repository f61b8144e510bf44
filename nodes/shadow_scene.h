#pragma once
// The shadow's scene at one frame (shared/shadow-model.md, docs/shadow-extensions.md): the camera,
// the ground, the character's layer and pivot, the light and its virtual lights, the receivers and
// the cast's softness, resolved from ShadowMapProject's parameters in one place, resolveScene().
// The node casts from it; the viewer's controls draw and solve their handles on it; the tests set
// their scenes up with it. So the handles the viewer draws are where the node casts, for every
// parameter.
//
// The parameters are declared by ShadowMapProject (nodes/shadow_map_project.cpp) into
// SceneParams, and read through a ParamSource: the evaluator's Context in the node, a document's
// values in the viewer.
#include "core/error.h"
#include "graph/node_type.h"
#include "nodes/shadow_geometry.h"
#include "nodes/shadow_map.h"
#include "nodes/shadow_receivers.h"

#include <functional>
#include <vector>

namespace kage::shadow {

// The enums' values are in the order of their parameters' choices.
enum class LightType { Point, Directional };
enum class Overhead { Auto, On, Off };
enum class Combine { Mean, Union };
enum class Track { Auto, On, Off };
enum class Channel { R, G, B, A };
enum class Shape { Silhouette, Ellipse, Contact };

// ShadowMapProject's parameters, as it declares them.
struct SceneParams {
    // camera and ground
    Param<double> cameraDistance, horizonRow, groundRow, declination;
    Param<Vec2> shift;
    // light
    Param<LightType> lightType;
    Param<double> lightAzimuth, lightElevation, lightDistance;
    Param<Vec3> lightPosition;
    Param<int> referenceFrame;
    Param<Overhead> overhead;
    Param<double> overheadThreshold;
    Param<int> overheadLights;
    Param<double> overheadSpread;
    Param<Combine> overheadCombine;
    Param<Track> track;
    Param<double> lightRadius;
    Param<int> softSamples;
    // the shadow map
    Param<int> mapResolution;
    Param<double> bias;
    Param<int> pcfRadius;
    // receivers
    Param<bool> ground, wall, box, step;
    Param<double> wallDistance, wallAngle, wallHeight;
    Param<Vec2> boxCenter;
    Param<Vec3> boxSize;
    Param<double> stepDistance, stepHeight;
    Param<Channel> depthChannel;
    // layers: the character's depth, and each other occluder layer's (nodes/occluder_layers.h)
    Param<double> depth;
    std::vector<Param<double>> otherDepth;
    // softness
    Param<double> fade, range, contactSoftness, softRadius;
    // the casting shape
    Param<Shape> shape;
    Param<double> contactHeight, inflate;
    Param<double> transmission;
};

// The declarations of the registered ShadowMapProject type (the viewer reads a document through
// them); nullptr for any other type.
const SceneParams* sceneParams(const NodeType& type);

// What the scene takes from beside the parameters.
struct SceneInputs {
    double W = 0, H = 0;  // the layer's frame
    // The source's raw alpha measured at the reference frame, and at the current frame; each asked
    // for only when needed (the reference after the declination is checked, the current frame
    // only when the light tracks the character). May throw kage::Error.
    std::function<AlphaStats()> reference, current;
    bool receiverDepth = false, receiverMatte = false;  // those inputs connected
    std::vector<int> otherLayers;  // the other occluder layers connected (indices k)
};

// Everything past the paper's cast: all off (equal to a default Extensions) takes the paper's
// ground-only path. A new extension is a member here, so it cannot be left out of that choice.
struct Extensions {
    bool noGround = false;
    std::optional<Wall> wall;
    std::vector<Block> blocks;  // box, step
    bool receiverDepth = false, receiverMatte = false;
    double depth = 0;  // the character's layer
    std::vector<double> otherDepths;  // each connected other layer's, in the order of SceneInputs
    Falloff falloff;
    double contactSoftness = 0, softRadius = 0, lightRadius = 0;
    double transmission = 0;
    bool operator==(const Extensions&) const = default;
};

struct Scene {
    Camera camera;
    Ground ground;
    double layerScale = 1;  // the character's layer: (D - depth) / D
    glm::dvec3 pivot{0};
    glm::dvec3 top{0};  // the pivot column's top row, in the character's layer: what casts the tip
    AlphaStats reference;
    double groundRowSet = 0;  // ground_row as resolved (auto: below the reference's lowest opaque row)
    Light light;          // as set, tracked
    double distance = 0;  // of the light from the pivot
    glm::dvec3 trackOffset{0};  // how far tracking moved the light
    bool overhead = false;
    Combine combine = Combine::Mean;
    std::vector<Light> lights;  // the light, or the virtual lights in the overhead case
    // The shadow map and its filter.
    int mapResolution = 2048, pcf = 1, softSamples = 32;
    double bias = 0.1;
    Channel depthChannel = Channel::R;
    Extensions ext;

    bool paperPath() const { return ext == Extensions{}; }
    Primitives receivers() const { return {!ext.noGround, ext.wall, ext.blocks}; }
    bool soft() const { return ext.contactSoftness > 0 || ext.softRadius > 0 || ext.lightRadius > 0; }
};

// Values that make no scene: the message names the parameter. Its own type, so that a caller
// can tell it from what SceneInputs' measurements throw (a failed input, a cancelled render).
class SceneError : public Error {
public:
    using Error::Error;
};

// The scene at `p`'s frame. Throws SceneError when the values make no scene (a declination
// outside (0, 180), a layer behind the camera, an odd overhead_lights); what SceneInputs'
// functions throw passes through.
Scene resolveScene(const ParamSource& p, const SceneParams& h, const SceneInputs& in);

// The lights the general path casts from: each light of the scene (each virtual light), or
// soft_samples points of a disc about it for an area light, with the light each belongs to.
struct LightSamples {
    std::vector<Light> lights;
    std::vector<int> group;
    int groups = 0;
};
LightSamples areaSamples(const Scene& scene);

} // namespace kage::shadow
