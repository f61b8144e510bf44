#pragma once
// The shadow's per-pixel arithmetic, apart from the node: what each output pixel of a row range
// is, given the scene and its maps. ShadowMapProject prepares the maps, bounds the region and
// runs these over rows in parallel; the kernels never know how many threads run them.
#include "core/image.h"
#include "nodes/shadow_scene.h"

#include <memory>
#include <optional>
#include <vector>

namespace kage::shadow {

// The paper's ground-only cast: rows [y0, y1) of `out` (its data window's columns), s in all four
// channels. `lit` are the scene's lights that reach the ground's lit side, `maps` theirs.
void castGroundRows(const Scene& scene, const std::vector<Light>& lit, const std::vector<const ShadowMap*>& maps, Image& out, int y0, int y1);

// An occluder layer of the general path: it casts with its shape (img) and receives where it is
// drawn (drawn: before shape and inflate); with transmission its colour tints the light it lets
// through.
struct CastLayer {
    ImagePtr img, drawn;
    double z = 0;
    Box2i win;
    ImagePtr colour;
    Hash key;  // what its casting shape is made of: the cache key of its maps
};

// Everything the general path's pixels read, prepared once for a cast.
struct GeneralCast {
    const Scene* scene = nullptr;
    LightSamples samples;
    std::vector<CastLayer> layers;
    // maps[l][k]: light sample l, layer k (none for a layer with nothing in the frame); with
    // transmission tinted[l][k][c], the map of what layer k stops of channel c.
    std::vector<std::vector<std::shared_ptr<const ShadowMap>>> maps;
    std::vector<std::vector<std::vector<ShadowMap>>> tinted;
    ImagePtr depth, matte;  // receiver_depth and receiver_matte, when connected
    int proxy = 1;          // the depth image's world z is in full-size pixels
    Primitives receivers;
    LookupOptions extras;
    bool transmits = false;
};

// The general path: each pixel's nearest receiver (primitives, the depth image's point, an opaque
// layer) looked up in every light sample's maps of every layer. Rows [y0, y1) of `out`, and of
// `passed` (the light let through) when there is transmission.
void castGeneralRows(const GeneralCast& c, Image& out, Image* passed, int y0, int y1);

} // namespace kage::shadow
