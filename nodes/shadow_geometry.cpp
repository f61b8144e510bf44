#include "nodes/shadow_geometry.h"

#include "core/image.h"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace kage::shadow {

AlphaStats measureAlpha(const Image& img)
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
                if (s.topRow < 0) s.topRow = y;
                s.lowestRow = y;
            }
    }
    if (s.count == 0) return s;
    // The median of the sorted u values, counted per column; for an even count the mean of the
    // two middle ones.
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

bool Camera::seesSide(const glm::dvec3& n, const glm::dvec3& origin) const
{
    // A level ground's normal has z = cos 90 degrees, 6e-17 in doubles: it is edge-on to parallel
    // rays, not seen from a hair above.
    return orthographic() ? n.z > 1e-12 : glm::dot(n, position() - origin) > 0;
}

std::optional<glm::dvec2> Camera::project(const glm::dvec3& p) const
{
    if (orthographic()) return glm::dvec2(W / 2 + p.x, H / 2 - p.y);
    const double w = D - p.z;
    if (!(w > 0)) return std::nullopt;
    return glm::dvec2(W / 2 + D * p.x / w, H / 2 - (cy + D * (p.y - cy) / w));
}

Ground Ground::make(double H, double groundRow, double declinationDeg, glm::dvec2 shift)
{
    const double t = glm::radians(declinationDeg);
    Ground g;
    g.yg = H / 2 - groundRow;
    g.d = {0, std::cos(t), -std::sin(t)};
    g.n = {0, std::sin(t), std::cos(t)};
    g.shift = shift;
    return g;
}

double Ground::side(const glm::dvec3& p) const { return glm::dot(n, p - origin()); }

std::optional<glm::dvec3> Ground::receiver(const Camera& cam, double u, double v) const
{
    if (cam.orthographic()) {
        // Parallel rays: every point of the ray is in front of the camera.
        const Ray r = cam.ray(u, v);
        const double denom = glm::dot(n, r.dir);
        if (denom == 0) return std::nullopt;
        return r.origin + (glm::dot(n, origin() - r.origin) / denom) * r.dir;
    }
    const glm::dvec3 c = cam.position();
    const glm::dvec3 dir = cam.layerPoint(u, v) - c;
    const double denom = glm::dot(n, dir);
    if (denom == 0) return std::nullopt;
    const double t = glm::dot(n, origin() - c) / denom;
    if (!(t > 0)) return std::nullopt;
    return c + t * dir;  // t > 0 puts it in front of the camera: its z is D (1 - t) < D
}

glm::dvec3 Light::direction(double azimuthDeg, double elevationDeg)
{
    const double phi = glm::radians(azimuthDeg), eps = glm::radians(elevationDeg);
    return {std::cos(eps) * std::sin(phi), std::sin(eps), std::cos(eps) * std::cos(phi)};
}

bool Light::lights(const Ground& g) const
{
    return directional ? glm::dot(g.n, omega) > 0 : g.side(position) > 0;
}

std::optional<glm::dvec3> Light::layerCrossing(const glm::dvec3& g) const
{
    if (directional) {
        if (omega.z == 0) return std::nullopt;
        const double t = -g.z / omega.z;
        if (!(t > 0)) return std::nullopt;
        return g + t * omega;
    }
    const glm::dvec3 l = position;
    // Strictly between: G and L on opposite sides of z = 0.
    if (!((g.z < 0 && l.z > 0) || (g.z > 0 && l.z < 0))) return std::nullopt;
    const double t = g.z / (g.z - l.z);
    return g + t * (l - g);
}

std::optional<glm::dvec3> castOnGround(const Light& light, const Ground& ground, const glm::dvec3& q)
{
    // Rays leave the light through q: from the light position, or along -omega.
    const glm::dvec3 dir = light.directional ? -light.omega : q - light.position;
    const double denom = glm::dot(ground.n, dir);
    if (denom == 0) return std::nullopt;
    const double s = glm::dot(ground.n, ground.origin() - q) / denom;  // parameter beyond q
    if (!(s > 0)) return std::nullopt;
    return q + s * dir;
}

} // namespace kage::shadow
