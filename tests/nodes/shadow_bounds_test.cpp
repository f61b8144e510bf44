// The bound ShadowMapProject computes its shadow in (shadow::shadowBounds): it must hold every
// pixel the reference definition shades, and stay small for a character standing on the ground.
// Before it cut the map's footprint at the ground line, the footprint's padding below a standing
// character's feet cast to no ground point and the bound fell back to the whole frame (and the
// node then tested every pixel of it).
#include "core/box.h"
#include "nodes/shadow_geometry.h"
#include "nodes/shadow_map.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace kage;
using namespace kage::shadow;

namespace {

constexpr double W = 320, H = 180;
const Camera cam{W, H, 3 * H, 0};
const Box2i frame{0, 0, int(W), int(H)};

// Counts the pixels of `request` that the reference definition shades from an opaque occluder
// filling `win`, and how many of them fall outside `bounds`.
std::pair<int, int> shadedPixels(const Box2i& win, const Ground& ground, const Light& light, const Box2i& request, const Box2i& bounds)
{
    int shaded = 0, outside = 0;
    for (int j = request.y0; j < request.y1; ++j)
        for (int i = request.x0; i < request.x1; ++i) {
            const auto g = ground.receiver(cam, i + 0.5, j + 0.5);
            if (!g) continue;
            const auto q = light.layerCrossing(ground.unshift(*g));
            if (!q) continue;
            const double u = q->x + W / 2, v = H / 2 - q->y;
            if (u < win.x0 || u > win.x1 || v < win.y0 || v > win.y1) continue;
            ++shaded;
            if (!bounds.contains(i, j)) ++outside;
        }
    return {shaded, outside};
}

} // namespace

TEST(ShadowBounds, AStandingCharactersShadowIsBoundedTightlyAndWhole)
{
    const Box2i win{140, 60, 180, 150};  // feet on the ground row 150
    const Box2i request = frame.grown(8);
    for (double declination : {60.0, 90.0, 120.0})
        for (double azimuth : {-60.0, 30.0, 150.0}) {
            const Ground ground = Ground::make(H, 150, declination, {0, 0});
            Light light;
            light.position = glm::dvec3(0, ground.yg, 0) + 2 * H * Light::direction(azimuth, 45);
            if (!light.lights(ground)) continue;
            const ShadowMap m = ShadowMap::layout(cam, win, 512, 0);
            const Box2i bounds = shadowBounds(m, cam, ground, light, request, 1);
            const auto [shaded, outside] = shadedPixels(win, ground, light, request, bounds);
            SCOPED_TRACE("declination " + std::to_string(declination) + ", azimuth " + std::to_string(azimuth));
            EXPECT_GT(shaded, 0);
            EXPECT_EQ(outside, 0);
            // A light behind the character on a ground rising away (declination < 90) throws the
            // head's shadow toward the viewer and past the camera: there the whole request is the
            // right bound. Everywhere else the bound must be tight.
            const bool pastTheCamera = declination < 90 && std::abs(azimuth) > 90;
            if (!pastTheCamera) EXPECT_LT(bounds.area(), request.area() / 2) << "the bound fell back to the request";
        }
}

TEST(ShadowBounds, AnOccluderBelowTheGroundLineCastsNothingOnIt)
{
    const Ground ground = Ground::make(H, 100, 90, {0, 0});
    Light light;
    light.position = glm::dvec3(0, ground.yg, 0) + 2 * H * Light::direction(30, 45);
    const Box2i win{140, 110, 180, 170};  // wholly below row 100
    const ShadowMap m = ShadowMap::layout(cam, win, 512, 0);
    const Box2i request = frame.grown(8);
    const Box2i bounds = shadowBounds(m, cam, ground, light, request, 1);
    EXPECT_TRUE(bounds.empty());
    EXPECT_EQ(shadedPixels(win, ground, light, request, request).first, 0);
}
