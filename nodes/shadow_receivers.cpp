#include "nodes/shadow_receivers.h"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <cmath>

namespace kage::shadow {
namespace {

// Slab test of a ray (in ground-frame coordinates: o + t v) against a block: the entry parameter and
// the entry face's normal (in the ground frame), when the ray enters it at t > tmin.
std::optional<std::pair<double, glm::dvec3>> enter(const Block& b, glm::dvec3 o, glm::dvec3 v, double tmin)
{
    const double lo[3] = {b.a0, b.b0, b.h0}, hi[3] = {b.a1, b.b1, b.h1};
    double tIn = -INFINITY, tOut = INFINITY;
    int axis = -1;
    double sign = 0;
    for (int k = 0; k < 3; ++k) {
        if (v[k] == 0) {
            if (!(o[k] >= lo[k] && o[k] <= hi[k])) return std::nullopt;
            continue;
        }
        double t0 = (lo[k] - o[k]) / v[k], t1 = (hi[k] - o[k]) / v[k];
        // Entering through the low face when moving up the axis, else the high one.
        double s = -1;
        if (t0 > t1) {
            std::swap(t0, t1);
            s = 1;
        }
        if (t0 > tIn) {
            tIn = t0;
            axis = k;
            sign = s;
        }
        tOut = std::min(tOut, t1);
    }
    if (axis < 0 || !(tIn <= tOut) || !(tIn > tmin) || std::isinf(tIn)) return std::nullopt;
    glm::dvec3 n(0);
    n[axis] = sign;
    return std::make_pair(tIn, n);
}

} // namespace

std::optional<ReceiverHit> Primitives::nearest(const Ray& ray, const Camera& cam, const Ground& g) const
{
    if (auto f = first(ray, cam, g)) return f->second;
    return std::nullopt;
}

bool Primitives::shades(const glm::dvec3& p, const Light& light, const Camera& cam, const Ground& g) const
{
    // Start a ten-thousandth of a pixel off: the surface p lies on must not shade p itself.
    Ray r{p, light.directional ? light.omega : light.position - p, 0};
    const double len = glm::length(r.dir);
    if (!(len > 0)) return false;
    r.tmin = 1e-4 / len;
    const auto f = first(r, cam, g);
    return f && (light.directional || f->first < 1);
}

std::optional<std::pair<double, ReceiverHit>> Primitives::first(const Ray& ray, const Camera& cam, const Ground& g) const
{
    std::optional<ReceiverHit> best;
    double bestT = INFINITY;
    const auto offer = [&](double t, const ReceiverHit& h) {
        if (t < bestT) {
            bestT = t;
            best = h;
        }
    };
    const glm::dvec3 ex(1, 0, 0);
    const glm::dvec3 rel = ray.origin - g.origin();
    if (ground) {
        const double denom = glm::dot(g.n, ray.dir);
        if (denom != 0) {
            const double t = glm::dot(g.n, g.origin() - ray.origin) / denom;
            if (t > ray.tmin) {
                ReceiverHit h;
                h.p = ray.origin + t * ray.dir;
                h.ground = true;
                h.normal = g.n;
                // Seen from below, the ground is opaque and takes no shadow (the model's side rule).
                h.receives = cam.seesSide(g.n, g.origin());
                offer(t, h);
            }
        }
    }
    if (wall) {
        const double a = glm::radians(wall->angle);
        const glm::dvec3 along = std::cos(a) * ex + std::sin(a) * g.d;
        glm::dvec3 w = glm::cross(along, g.n);  // in the ground plane, perpendicular to the wall
        const glm::dvec3 foot = g.origin() + wall->distance * g.d;
        const double denom = glm::dot(w, ray.dir);
        if (denom != 0) {
            const double t = glm::dot(w, foot - ray.origin) / denom;
            const glm::dvec3 p = ray.origin + t * ray.dir;
            const double h = glm::dot(g.n, p - g.origin());
            if (t > ray.tmin && h >= 0 && h <= wall->height) {
                if (denom > 0) w = -w;
                offer(t, ReceiverHit{p, w, true, false, -1});
            }
        }
    }
    if (!blocks.empty()) {
        const glm::dvec3 o(glm::dot(rel, ex), glm::dot(rel, g.d), glm::dot(rel, g.n));
        const glm::dvec3 v(glm::dot(ray.dir, ex), glm::dot(ray.dir, g.d), glm::dot(ray.dir, g.n));
        for (const Block& b : blocks)
            if (const auto e = enter(b, o, v, ray.tmin)) {
                const glm::dvec3 n = e->second.x * ex + e->second.y * g.d + e->second.z * g.n;
                offer(e->first, ReceiverHit{ray.origin + e->first * ray.dir, n, true, false, -1});
            }
    }
    if (!best) return std::nullopt;
    return std::make_pair(bestT, *best);
}

bool lightsFace(const Light& light, const ReceiverHit& hit)
{
    if (hit.normal == glm::dvec3(0)) return true;
    return light.directional ? glm::dot(hit.normal, light.omega) > 0 : glm::dot(hit.normal, light.position - hit.p) > 0;
}

} // namespace kage::shadow
