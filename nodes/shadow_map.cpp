#include "nodes/shadow_map.h"

#include "core/parallel.h"

#include <atomic>

namespace kage::shadow {
namespace {

double bilinear(const Image& img, double u, double v, int channel = 3)
{
    const double x = u - 0.5, y = v - 0.5;
    const int i = int(std::floor(x)), j = int(std::floor(y));
    const double fx = x - i, fy = y - j;
    const auto a = [&](int ii, int jj) { return img.frame().contains(ii, jj) ? double(img.at(ii, jj, channel)) : 0.0; };
    return (1 - fy) * ((1 - fx) * a(i, j) + fx * a(i + 1, j)) + fy * ((1 - fx) * a(i, j + 1) + fx * a(i + 1, j + 1));
}

} // namespace

std::vector<glm::dvec2> vogelDisc(int n)
{
    const double golden = M_PI * (3 - std::sqrt(5.0));
    std::vector<glm::dvec2> d;
    for (int k = 0; k < n; ++k) {
        const double r = std::sqrt((k + 0.5) / n), a = k * golden;
        d.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    return d;
}


ShadowMap ShadowMap::layout(const Camera& cam, Box2i win, int resolution, double z)
{
    ShadowMap m;
    m.halfW = cam.W / 2;
    m.halfH = cam.H / 2;
    m.z = z;
    m.scale = cam.scaleAt(z);
    m.cy = cam.cy;
    m.texel = std::max(cam.W, cam.H) / resolution;
    m.u0 = win.x0 - 1;
    m.v0 = win.y0 - 1;
    m.nx = int(std::ceil((win.width() + 2) / m.texel));
    m.ny = int(std::ceil((win.height() + 2) / m.texel));
    return m;
}

namespace {
std::atomic<long> renderCount{0};
}

long ShadowMap::renders() { return renderCount.load(); }

void ShadowMap::render(const Image& occ, const Camera& cam, const Light& light)
{
    renderCount.fetch_add(1, std::memory_order_relaxed);
    depth.resize(size_t(nx) * size_t(ny));
    alpha.resize(depth.size());
    kage::parallelFor(0, ny, [&](int b) {
        for (int a = 0; a < nx; ++a) {
            const double u = u0 + (a + 0.5) * texel, v = v0 + (b + 0.5) * texel;
            const glm::dvec3 q = cam.layerPointAt(u, v, z);
            const size_t k = size_t(b) * size_t(nx) + size_t(a);
            alpha[k] = float(bilinear(occ, u, v));
            depth[k] = float(light.directional ? glm::dot(light.omega, q) : glm::length(light.position - q));
        }
    });
}

ShadowMap transmitted(const ShadowMap& m, const Image& colour, double tau, int c)
{
    ShadowMap t = m;
    kage::parallelFor(0, m.ny, [&](int b) {
        for (int a = 0; a < m.nx; ++a) {
            const size_t k = size_t(b) * size_t(m.nx) + size_t(a);
            if (t.alpha[k] == 0) continue;
            const double u = m.u0 + (a + 0.5) * m.texel, v = m.v0 + (b + 0.5) * m.texel;
            const double alpha = bilinear(colour, u, v);
            const double kappa = alpha > 0 ? std::clamp(bilinear(colour, u, v, c) / alpha, 0.0, 1.0) : 0.0;
            t.alpha[k] = float(t.alpha[k] * (1 - tau * kappa));
        }
    });
    return t;
}

Box2i shadowBounds(const ShadowMap& m, const Camera& cam, const Ground& ground, const Light& light, Box2i request, int pcf)
{
    const double grow = (pcf + 1) * m.texel;
    // Only layer points above the ground line can shade the ground: the segment from a receiver
    // point to a light on the ground's lit side meets the layer plane on that side, which for the
    // layer is y > y_g. So the footprint is cut at the ground line (a hair above it, where the cast
    // still lands beyond the point); a footprint reaching below it, as the map's padding does
    // under a character standing on the ground, would otherwise cast to no point and leave the
    // whole request as the bound.
    const double groundV = cam.H / 2 - ground.yg - 1e-3;
    const double us[2] = {m.u0 - grow, m.u0 + m.nx * m.texel + grow};
    const double vs[2] = {m.v0 - grow, std::min(m.v0 + m.ny * m.texel + grow, groundV)};
    if (vs[0] >= vs[1]) return Box2i{};
    double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (double u : us)
        for (double v : vs) {
            const auto g = castOnGround(light, ground, cam.layerPoint(u, v));
            if (!g) return request;
            const auto p = cam.project(ground.reshift(*g));
            if (!p) return request;
            x0 = std::min(x0, p->x);
            x1 = std::max(x1, p->x);
            y0 = std::min(y0, p->y);
            y1 = std::max(y1, p->y);
        }
    const auto clampInt = [](double d) { return int(std::clamp(d, -1e8, 1e8)); };
    return Box2i{clampInt(std::floor(x0)) - 1, clampInt(std::floor(y0)) - 1, clampInt(std::ceil(x1)) + 1, clampInt(std::ceil(y1)) + 1};
}

} // namespace kage::shadow
