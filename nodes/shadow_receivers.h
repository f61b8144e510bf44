#pragma once
// Receivers beside the virtual ground (docs/shadow-extensions.md): a wall, boxes and steps standing
// on the ground, a background's depth image and the occluder layers themselves. Each output pixel
// takes the nearest receiver its camera ray meets; that point is then tested against the shadow
// map like a ground point (the map is the seam where receivers join).
//
// Primitives are placed in the ground's own frame: a along e_x, b along the receding direction d,
// h along the normal n, measured from the ground line's point O = (0, y_g, 0). On a level ground
// (declination 90) b is the distance behind the layer plane and h the height above the ground.
#include "nodes/shadow_geometry.h"

#include <optional>
#include <vector>

namespace kage::shadow {

struct ReceiverHit {
    glm::dvec3 p{0};
    glm::dvec3 normal{0};  // the face's normal toward the camera; zero for receivers without one
    bool receives = true;  // false: an opaque surface that takes no shadow (the ground's underside)
    bool ground = false;   // on the virtual ground, where `shift` applies
    int layer = -1;        // the occluder layer the point lies on, or -1
};

// A box in the ground frame, [a0, a1] x [b0, b1] x [h0, h1]; bounds may be infinite (a step).
struct Block {
    double a0, a1, b0, b1, h0, h1;
    bool operator==(const Block&) const = default;
};

// A wall: the plane through the line on the ground at distance `distance` along d, turned by
// `angle` degrees about n from e_x, perpendicular to the ground, from h = 0 up to `height`.
struct Wall {
    double distance = 0, angle = 0, height = INFINITY;
    bool operator==(const Wall&) const = default;
};

struct Primitives {
    bool ground = true;
    std::optional<Wall> wall;
    std::vector<Block> blocks;

    // The nearest primitive surface along the ray, or nothing.
    std::optional<ReceiverHit> nearest(const Ray& ray, const Camera& cam, const Ground& g) const;
    // Whether a primitive stands between receiver point p and the light: p is then in the
    // background's own shadow, which the character's cast shadow does not darken further.
    bool shades(const glm::dvec3& p, const Light& light, const Camera& cam, const Ground& g) const;

private:
    std::optional<std::pair<double, ReceiverHit>> first(const Ray& ray, const Camera& cam, const Ground& g) const;
};

// Whether a light is on the side of the receiver's face that the camera sees (always, for a receiver
// without a face).
bool lightsFace(const Light& light, const ReceiverHit& hit);

} // namespace kage::shadow
