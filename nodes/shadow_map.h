#pragma once
// The shadow map of shared/shadow-model.md: an occluder layer rendered from a light into depth and
// alpha, in the occluder's own plane (an off-axis projection from the light), so that its texels line
// up with the occluder's pixels and it needs to cover only the occluder's data window. Receiver
// points are projected into it along the light's rays and tested against its depth: the seam where
// the ground and every other receiver (docs/shadow-extensions.md) join.
#include "core/box.h"
#include "core/image.h"
#include "nodes/shadow_geometry.h"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace kage::shadow {

struct ShadowMap {
    // The grid of texels for an occluder whose data window (within the frame) is `win`, in its
    // plane at depth z: `resolution` texels across the layer's longer side, one pixel more on each
    // side of the window (bilinear sampling reaches half a pixel beyond it). Nothing rendered yet.
    static ShadowMap layout(const Camera& cam, Box2i win, int resolution, double z);
    double texels() const { return double(nx) * double(ny); }
    // Renders the occluder from the light: for each texel, its depth from the light and its alpha.
    void render(const Image& occ, const Camera& cam, const Light& light);
    // How many maps render() has made in this process: what the tests of reused maps count.
    static long renders();
    size_t bytes() const { return (depth.size() + alpha.size()) * sizeof(float); }  // as a cached side result

    double halfW = 0, halfH = 0;  // to turn world points into image coordinates
    double z = 0, scale = 1, cy = 0;  // the occluder's plane z, its scale (D - z) / D, the camera axis
    double u0 = 0, v0 = 0, texel = 1;
    int nx = 0, ny = 0;
    PixelVector depth, alpha;
};

// Light transmission (docs/shadow-extensions.md): the map with each texel's alpha a scaled to
// a (1 - tau kappa_c), what the occluder stops of channel c, kappa_c the unpremultiplied colour of
// `colour` at the texel's point (its bilinear premultiplied channel over its bilinear alpha,
// clamped to [0, 1]; 0 where that alpha is 0, so a texel with no colour stops all it covers).
ShadowMap transmitted(const ShadowMap& m, const Image& colour, double tau, int c);

// fade and range: an occluder point Q at distance t from its receiver point G casts with weight
// max(0, 1 - t / fade), and not at all beyond range (either infinite when not set).
struct Falloff {
    double fade = INFINITY, range = INFINITY;
    double weight(double t) const
    {
        if (t > range) return 0;
        return std::isinf(fade) ? 1.0 : std::max(0.0, 1 - t / fade);
    }
    bool operator==(const Falloff&) const = default;
};

// What the general receiver path adds to a lookup.
struct LookupOptions {
    Falloff falloff;
    double contactSoftness = 0, softRadius = 0;  // the disc's radius: softRadius + contactSoftness |G - Q|
    std::vector<glm::dvec2> disc;  // sample points in the unit disc
};

// n points spread evenly over the unit disc (Vogel's spiral: radius sqrt((k + 0.5) / n), the golden
// angle apart): the samples of an area light and of the contact-hardening footprint.
std::vector<glm::dvec2> vogelDisc(int n);

// The filtered shadow at receiver point g (already unshifted): g projected into the map along
// the light's ray, and each texel of the filter footprint that is nearer the light than g (by
// more than the bias) contributing its alpha.
//
// Extended (docs/shadow-extensions.md): each occluding texel's alpha is weighted by the falloff
// of its distance from g (fade and range; along the light's ray that distance is the difference
// of the depths), and with contact_softness or soft_radius the footprint is a disc of radius
// soft_radius + contact_softness |G - Q| about Q, sampled at the options' disc points, instead of
// the PCF square.
template <bool Extended>
inline double lookup(const ShadowMap& m, const Light& light, const glm::dvec3& g, int pcf, double bias, const LookupOptions* extras = nullptr)
{
    // The paper's path has its map in the layer plane (z 0, scale 1) and keeps the plain
    // arithmetic; the general path's maps may lie at any depth.
    const double mz = Extended ? m.z : 0.0;
    glm::dvec3 q;
    double depth;
    if (light.directional) {
        if (light.omega.z == 0) return 0;
        q = g - ((g.z - mz) / light.omega.z) * light.omega;
        depth = glm::dot(light.omega, g);
    } else {
        const glm::dvec3 l = light.position;
        if (l.z == g.z) return 0;
        const double s = (l.z - mz) / (l.z - g.z);
        if (!(s > 0)) return 0;  // the map's plane is behind the light
        q = l + s * (g - l);
        depth = glm::length(g - l);
    }
    double fa, fb;
    if (Extended && m.scale != 1) {
        // The map's texel grid is the occluder's image grid: undo the layer's scale about the
        // camera axis.
        fa = (q.x / m.scale + m.halfW - m.u0) / m.texel - 0.5;
        fb = (m.halfH - m.cy - (q.y - m.cy) / m.scale - m.v0) / m.texel - 0.5;
    } else {
        fa = (q.x + m.halfW - m.u0) / m.texel - 0.5;
        fb = (m.halfH - q.y - m.v0) / m.texel - 0.5;
    }
    const auto occluded = [&](int a, int b) -> double {
        if (a < 0 || b < 0 || a >= m.nx || b >= m.ny) return 0;
        const size_t k = size_t(b) * size_t(m.nx) + size_t(a);
        const bool nearer = light.directional ? m.depth[k] > depth + bias : m.depth[k] < depth - bias;
        if constexpr (Extended) {
            if (!nearer) return 0.0;
            return m.alpha[k] * extras->falloff.weight(std::abs(double(m.depth[k]) - depth));
        }
        return nearer ? m.alpha[k] : 0.0;
    };
    if constexpr (Extended) {
        if (extras->contactSoftness > 0 || extras->softRadius > 0) {
            // The disc's radius in texels: world pixels on the occluder's plane, over its scale.
            const double r = (extras->softRadius + extras->contactSoftness * glm::length(g - q)) / (m.scale * m.texel);
            double sum = 0;
            for (const glm::dvec2& o : extras->disc) {
                const double sa = fa + r * o.x, sb = fb - r * o.y;
                const int a = int(std::floor(sa)), b = int(std::floor(sb));
                const double wx = sa - a, wy = sb - b;
                sum += (1 - wy) * ((1 - wx) * occluded(a, b) + wx * occluded(a + 1, b)) +
                       wy * ((1 - wx) * occluded(a, b + 1) + wx * occluded(a + 1, b + 1));
            }
            return sum / double(extras->disc.size());
        }
    }
    const int a0 = int(std::floor(fa)), b0 = int(std::floor(fb));
    if (a0 + pcf + 1 < 0 || b0 + pcf + 1 < 0 || a0 - pcf >= m.nx || b0 - pcf >= m.ny) return 0;
    const double wx = fa - a0, wy = fb - b0;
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
Box2i shadowBounds(const ShadowMap& m, const Camera& cam, const Ground& ground, const Light& light, Box2i request, int pcf);

} // namespace kage::shadow
