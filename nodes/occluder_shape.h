#pragma once
// Reshaping the occluder before it casts (docs/shadow-extensions.md, "Occluder shape"): inflate or
// deflate its silhouette by a distance, or replace it by the ellipse of its second moments (the
// stylised blob shadow). Both read and write alpha only, over the frame; texels outside the frame
// stay 0 as the model has them.
#include "core/image.h"

namespace kage::shadow {

// The silhouette (alpha >= 0.5) moved outward by r pixels (inward for r < 0): each pixel's alpha is
// clamp(r - sd + 0.5, 0, 1), sd its signed distance to the silhouette's edge, taken as the distance
// from its centre to the nearest pixel centre of the other side less half a pixel (positive outside).
Image inflated(const Image& occluder, double r);

// The ellipse with the centroid and second moments of the alpha (a uniform ellipse with covariance C
// is (x - m)^T C^-1 (x - m) <= 4), anti-aliased by 4 x 4 samples a pixel. Empty alpha: empty.
Image momentEllipse(const Image& occluder);

// The same ellipse fitted to the contact: the moments of the alpha of the rows whose centres lie
// within `height` pixels above the bottom edge of the lowest row holding alpha >= 0.5 (v >= j_max +
// 1 - height), the part of the silhouette near the ground. Nothing with alpha >= 0.5: empty.
Image contactEllipse(const Image& occluder, double height);

} // namespace kage::shadow
