#pragma once
// The geometry of shared/shadow-model.md, apart from any node: frames and units, the camera, the
// ground and the light. ShadowMapProject computes with it; the viewer's controls (dragging the
// shadow's tip solves for the light) and the tests reuse it.
//
// World space: right-handed, in layer pixels, x right, y up, z toward the viewer; the character
// layer is the plane z = 0 and image point (u, v) lies at (u - W/2, H/2 - v, 0).
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstddef>
#include <optional>

namespace kage {
class Image;
}

namespace kage::shadow {

// Measurements of the raw alpha of a frame, as the model defines them ("Ground", "Light"): the
// pixels of the frame with alpha >= 0.5, the highest and lowest rows holding one, and the median
// of their centres' u (the mean of the two middle ones for an even count). They fix the automatic
// ground row (lowestRow + 1), the light's pivot and the tracked median.
struct AlphaStats {
    int count = 0;       // pixels with alpha >= 0.5
    int topRow = -1;     // j_min
    int lowestRow = -1;  // j_max
    double medianU = 0;  // median pixel-centre u
    size_t bytes() const { return 0; }  // as a cached side result
};
AlphaStats measureAlpha(const Image& image);

// A camera ray: the points origin + t dir for t > tmin. A pinhole's rays leave C (tmin 0); an
// orthographic camera's come from z = +inf along -z, so every t is in front of it (tmin -inf).
struct Ray {
    glm::dvec3 origin, dir;
    double tmin = 0;
};

struct Camera {
    double W = 0, H = 0;
    double D = 0;   // camera_distance; inf for the orthographic camera
    double cy = 0;  // camera height: H/2 - horizon_row

    // camera_distance: inf is the limit D -> inf of the pinhole: parallel rays along -z, each
    // through the layer point it is seen at, so the layer plane still maps onto itself.
    bool orthographic() const { return std::isinf(D); }
    glm::dvec3 position() const { return {0, cy, D}; }
    glm::dvec3 layerPoint(double u, double v) const { return {u - W / 2, H / 2 - v, 0}; }
    // The point at depth z that projects to image (u, v): the layer point scaled by (D - z) / D
    // about the camera axis (x = 0, y = cy), as an occluder layer at depth z is placed.
    glm::dvec3 layerPointAt(double u, double v, double z) const
    {
        if (z == 0) return layerPoint(u, v);
        const double s = scaleAt(z);
        return {s * (u - W / 2), cy + s * (H / 2 - v - cy), z};
    }
    // (D - z) / D, 1 for the orthographic camera.
    double scaleAt(double z) const { return orthographic() ? 1.0 : (D - z) / D; }
    Ray ray(double u, double v) const
    {
        if (orthographic()) return {layerPoint(u, v), {0, 0, -1}, -INFINITY};
        const glm::dvec3 c = position();
        return {c, layerPoint(u, v) - c, 0};
    }
    // World point to image (u, v); nothing for points not in front of the camera (P.z >= D).
    std::optional<glm::dvec2> project(const glm::dvec3& p) const;
    // Whether the camera is on the side `n` points to of the plane through `origin`: it sees that
    // side. An orthographic camera sees the side facing +z.
    bool seesSide(const glm::dvec3& n, const glm::dvec3& origin) const;
};

struct Ground {
    double yg = 0;  // world y of the ground line: H/2 - ground_row
    glm::dvec3 d;   // receding direction (0, cos theta, -sin theta)
    glm::dvec3 n;   // normal (0, sin theta, cos theta)
    glm::dvec2 shift{0, 0};

    static Ground make(double H, double groundRow, double declinationDeg, glm::dvec2 shift);
    glm::dvec3 origin() const { return {0, yg, 0}; }
    double side(const glm::dvec3& p) const;  // > 0 on the side n points to
    // The receiver point seen through image point (u, v), or nothing (no hit at a positive
    // distance in front of the camera).
    std::optional<glm::dvec3> receiver(const Camera& cam, double u, double v) const;
    // Where the shadow at G is looked up: the unshifted shadow at G - s_x e_x - s_d d.
    glm::dvec3 unshift(const glm::dvec3& g) const { return g - shift.x * glm::dvec3(1, 0, 0) - shift.y * d; }
    glm::dvec3 reshift(const glm::dvec3& g) const { return g + shift.x * glm::dvec3(1, 0, 0) + shift.y * d; }
};

struct Light {
    bool directional = false;
    glm::dvec3 position{0};  // point light
    glm::dvec3 omega{0};     // direction toward the light (directional, and the point light's aim)

    // omega = (cos eps sin phi, sin eps, cos eps cos phi) for azimuth phi and elevation eps.
    static glm::dvec3 direction(double azimuthDeg, double elevationDeg);
    // Whether the light is on the ground's lit (upper) side.
    bool lights(const Ground& g) const;
    // Where the segment (or ray) from receiver point g toward the light crosses the layer plane
    // strictly between, or nothing.
    std::optional<glm::dvec3> layerCrossing(const glm::dvec3& g) const;
};

// Where the ray from the light through layer point q meets the ground, or nothing when it does not
// (at a parameter beyond q). For bounding the shadow.
std::optional<glm::dvec3> castOnGround(const Light& light, const Ground& ground, const glm::dvec3& q);

} // namespace kage::shadow
