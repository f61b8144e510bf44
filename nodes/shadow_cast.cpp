#include "nodes/shadow_cast.h"

#include <algorithm>
#include <cmath>

namespace kage::shadow {

void castGroundRows(const Scene& scene, const std::vector<Light>& lit, const std::vector<const ShadowMap*>& maps, Image& out, int y0, int y1)
{
    const Box2i region = out.dataWindow();
    const bool unionCombine = scene.combine == Combine::Union;
    const int pcf = scene.pcf;
    const double bias = scene.bias;
    for (int j = y0; j < y1; ++j) {
        float* o = out.row(j);
        for (int i = region.x0; i < region.x1; ++i, o += 4) {
            const auto g = scene.ground.receiver(scene.camera, i + 0.5, j + 0.5);
            float s = 0;
            if (g) {
                const glm::dvec3 q = scene.ground.unshift(*g);
                if (!scene.overhead) {
                    s = float(lookup<false>(*maps[0], lit[0], q, pcf, bias));
                } else {
                    // A virtual light counts at G only from the other side of the layer plane.
                    double sum = 0, best = 0;
                    int counted = 0;
                    for (size_t k = 0; k < lit.size(); ++k) {
                        const double side = lit[k].directional ? lit[k].omega.z : lit[k].position.z;
                        if (!(side * q.z < 0)) continue;
                        const double v = lookup<false>(*maps[k], lit[k], q, pcf, bias);
                        ++counted;
                        sum += v;
                        best = std::max(best, v);
                    }
                    if (counted) s = float(unionCombine ? best : sum / counted);
                }
            }
            o[0] = o[1] = o[2] = o[3] = s;
        }
    }
}

namespace {

// The nearest receiver seen through pixel (i, j): the primitives, the depth image's point, the
// opaque layers.
std::optional<ReceiverHit> nearestReceiver(const GeneralCast& c, int i, int j)
{
    const Scene& scene = *c.scene;
    const Camera& cam = scene.camera;
    const double u = i + 0.5, v = j + 0.5;
    std::optional<ReceiverHit> hit = c.receivers.nearest(cam.ray(u, v), cam, scene.ground);
    const auto offer = [&](const glm::dvec3& p, int layer) {
        if (!hit || p.z > hit->p.z) hit = ReceiverHit{p, glm::dvec3(0), true, false, layer};
    };
    if (c.depth && c.depth->dataWindow().contains(i, j)) {
        // World z in pixels, as drawn: a proxy render sees it at its own scale.
        const double z = c.depth->at(i, j, int(scene.depthChannel)) / c.proxy;
        if (std::isfinite(z) && (cam.orthographic() || z < cam.D)) offer(cam.layerPointAt(u, v, z), -1);
    }
    if (c.layers.size() > 1)
        for (size_t k = 0; k < c.layers.size(); ++k)
            if (c.layers[k].drawn->at(i, j, 3) >= 0.5f) offer(cam.layerPointAt(u, v, c.layers[k].z), int(k));
    return hit;
}

// Per light group (a light, or a virtual light): the sums over its samples that count, of the
// shadow and, with transmission, of each channel's.
struct GroupSums {
    std::vector<double> sum, sumC;
    std::vector<int> count;
    GroupSums(int groups, bool transmits) : sum(size_t(groups)), sumC(transmits ? 3 * size_t(groups) : 0), count(size_t(groups)) {}
    void clear()
    {
        std::fill(sum.begin(), sum.end(), 0.0);
        std::fill(sumC.begin(), sumC.end(), 0.0);
        std::fill(count.begin(), count.end(), 0);
    }
};

// The shadow s (and s_c) at a receiver point: each group the mean of its samples, the groups
// combined by their mean (or, overhead with union, their maximum).
void shadeReceiver(const GeneralCast& c, const ReceiverHit& hit, GroupSums& sums, float& s, float sc[3])
{
    const Scene& scene = *c.scene;
    const bool transmits = c.transmits;
    const bool occluding = c.receivers.wall || !c.receivers.blocks.empty();
    const glm::dvec3 g = hit.ground ? scene.ground.unshift(hit.p) : hit.p;
    const std::vector<Light>& lights = c.samples.lights;
    sums.clear();
    for (size_t l = 0; l < lights.size(); ++l) {
        const Light& light = lights[l];
        // The ground alone shades nothing it receives on; a wall, box or step can.
        if (!lightsFace(light, hit) || (occluding && c.receivers.shades(hit.p, light, scene.camera, scene.ground))) continue;
        // Light passes each layer in turn; a layer casts nothing on itself.
        double through = 1, throughC[3] = {1, 1, 1};
        bool across = false;
        for (size_t k = 0; k < c.layers.size(); ++k) {
            if (int(k) == hit.layer || !c.maps[l][k]) continue;
            const double side = light.directional ? light.omega.z : light.position.z - c.layers[k].z;
            across = across || side * (g.z - c.layers[k].z) < 0;
            through *= 1 - lookup<true>(*c.maps[l][k], light, g, scene.pcf, scene.bias, &c.extras);
            if (transmits)
                for (int ch = 0; ch < 3; ++ch) throughC[ch] *= 1 - lookup<true>(c.tinted[l][k][size_t(ch)], light, g, scene.pcf, scene.bias, &c.extras);
        }
        // A virtual light counts only from the other side of an occluder's plane.
        if (scene.overhead && !across) continue;
        const size_t group = size_t(c.samples.group[l]);
        sums.sum[group] += 1 - through;
        ++sums.count[group];
        if (transmits)
            for (int ch = 0; ch < 3; ++ch) sums.sumC[3 * group + size_t(ch)] += 1 - throughC[ch];
    }
    const bool unionCombine = scene.overhead && scene.combine == Combine::Union;
    double sum = 0, best = 0, sumC[3] = {0, 0, 0}, bestC[3] = {0, 0, 0};
    int counted = 0;
    for (size_t k = 0; k < size_t(c.samples.groups); ++k) {
        if (!sums.count[k]) continue;
        const double v = sums.sum[k] / sums.count[k];
        ++counted;
        sum += v;
        best = std::max(best, v);
        if (transmits)
            for (int ch = 0; ch < 3; ++ch) {
                const double vc = sums.sumC[3 * k + size_t(ch)] / sums.count[k];
                sumC[ch] += vc;
                bestC[ch] = std::max(bestC[ch], vc);
            }
    }
    if (!counted) return;
    s = float(unionCombine ? best : sum / counted);
    for (int ch = 0; ch < 3; ++ch) sc[ch] = float(unionCombine ? bestC[ch] : sumC[ch] / counted);
}

} // namespace

void castGeneralRows(const GeneralCast& c, Image& out, Image* passed, int y0, int y1)
{
    const Box2i region = out.dataWindow();
    GroupSums sums(c.samples.groups, c.transmits);
    for (int j = y0; j < y1; ++j) {
        float* o = out.row(j);
        float* t = passed ? passed->row(j) : nullptr;
        for (int i = region.x0; i < region.x1; ++i, o += 4) {
            const std::optional<ReceiverHit> hit = nearestReceiver(c, i, j);
            float s = 0;
            float sc[3] = {0, 0, 0};
            if (hit && hit->receives) shadeReceiver(c, *hit, sums, s, sc);
            if (c.matte) {
                const float m = std::clamp(c.matte->at(i, j, 3), 0.0f, 1.0f);
                s *= m;
                for (float& v : sc) v *= m;
            }
            o[0] = o[1] = o[2] = o[3] = s;
            if (t) {
                for (int ch = 0; ch < 3; ++ch) t[ch] = std::max(0.0f, s - sc[ch]);
                t[3] = 0;
                t += 4;
            }
        }
    }
}

} // namespace kage::shadow
