#pragma once
// Filtered resampling, for the nodes that scale and move pictures: along the axes (Reformat), and
// through an affine map (Transform, Multiplane).
//
// Conventions: pixel i covers [i, i + 1) and is sampled at its centre, i + 0.5. Along each axis an
// input coordinate u lands at output coordinate scale * u + offset; an output pixel is the
// filter's weighted mean of the input pixels around the point it comes from, the weights
// normalised to sum 1 (a flat picture stays flat). When shrinking, the filter is widened by
// 1 / scale, so every input pixel contributes and a downscale does not alias; an impulse filter
// takes the nearest pixel whatever the scale. Pixels outside the input's data window are zero
// (transparent black), as everywhere in kage.
#include "core/hash.h"
#include "core/image.h"

#include <array>
#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace kage {

enum class Filter { Impulse, Bilinear, Cubic, Lanczos3 };

// The kernel at x pixels from a sample at scale 1: bilinear the triangle 1 - |x|, cubic the
// Catmull-Rom spline (Keys, a = -0.5), lanczos3 sinc(x) sinc(x / 3); zero at filterRadius and
// beyond (and, for cubic and lanczos3, at every other whole x, so a whole-pixel shift is a copy).
double filterWeight(Filter f, double x);
// Where the kernel ends, at scale 1: 0 for impulse (the nearest pixel: 1 within half a pixel), 1, 2, 3.
double filterRadius(Filter f);

// One axis of the mapping: input u lands at scale * u + offset (scale > 0).
struct AxisMap {
    double scale = 1, offset = 0;
};

// The input pixels an output pixel along one axis is made of: first, first + 1, ... with these
// weights (summing to 1; none when nothing contributes).
struct Taps {
    int first = 0;
    std::vector<float> weights;
    int end() const { return first + int(weights.size()); }
};
Taps taps(Filter f, const AxisMap& m, int i);

// The input region the output region `region` reads.
Box2i resampleInputRegion(Filter f, const AxisMap& x, const AxisMap& y, const Box2i& region);
// The output pixels that can be non-zero when the input is non-zero only inside `window`.
Box2i resampledWindow(Filter f, const AxisMap& x, const AxisMap& y, const Box2i& window);

// `in` resampled into an image of frame `frame`, over `region` (its data window is
// resampledWindow(in's) within the region): first along rows, then along columns.
Image resample(const Image& in, Filter f, const AxisMap& x, const AxisMap& y, const Box2i& frame, const Box2i& region);

// ---- Through an affine map ------------------------------------------------------------------
//
// Each output pixel centre is mapped back through the inverse to the input, and the input is
// filtered there with the filter scaled by the inverse's stretch along each input axis (at least
// one pixel; at most kMaxFootprint input pixels an output pixel: a shrink past that aliases a
// little). A move by whole pixels is a copy with every filter.

// The plane mapped affinely: (x, y) goes to (a x + b y + c, d x + e y + f), in pixels (x right,
// y down).
struct Affine {
    double a = 1, b = 0, c = 0;
    double d = 0, e = 1, f = 0;

    std::array<double, 2> operator()(double x, double y) const { return {a * x + b * y + c, d * x + e * y + f}; }
    // This map after `m`: (*this * m)(p) = (*this)(m(p)).
    Affine operator*(const Affine& m) const;
    // The map back (a map whose determinant is zero has none: the result is then not finite).
    Affine inverse() const;
    bool operator==(const Affine&) const = default;

    static Affine translation(double x, double y) { return {1, 0, x, 0, 1, y}; }
    static Affine scaling(double sx, double sy) { return {sx, 0, 0, 0, sy, 0}; }
};

constexpr double kMaxFootprint = 16;

// The input region that the output region `region` reads through m (input pixels to output
// pixels): the region mapped back, grown by the filter's reach.
Box2i affineInputRegion(const Affine& m, Filter f, const Box2i& region);
// `region` widened outward to a grid: along each axis, its edges moved out to multiples of a
// power of two from 32 to 512, at least a quarter of the region's side along that axis. What
// Transform and Multiplane ask of their input (the region mapped back): a pan then asks for the
// same input region step after step (512 pixels of a plate are 21 steps of the pan benchmark's
// 24), which the cache serves as it is, instead of a region a few pixels over, whose stitch
// copies the whole input region again each step and decodes and grades a strip. The price is
// paid when the region is computed anew: up to twice the grid more pixels along each axis (the
// grid on average), about half as much again as the region for a small one.
Box2i snappedToGrid(const Box2i& region);

// The output pixels that can be non-zero when the input is non-zero only inside `window`.
Box2i affineWindow(const Affine& m, Filter f, const Box2i& window);
// Where a resampling may keep what a later one can use again: a map without rotation or shear
// is filtered along columns first, into an intermediate (the input's columns, the output's rows)
// that a move along x alone leaves as it is (a multiplane camera's pan). Given one, the
// resampler asks `keep` for that pass by a key of what it is made of besides `in` itself (the
// filter, the map along y, the rows, the columns, the input's window), with how to make it over
// the columns of `over` within the input's data window (those the caller expects the moves to
// come to read; never fewer than this call reads): the caller adds
// what identifies `in` (its input's hash) and keeps it (Context::memo), or returns null not to
// keep it (the resampler then makes the pass over the columns it reads, for this call alone).
struct KeptPass {
    std::function<std::shared_ptr<const Image>(const Hash& key, const std::function<Image()>& make)> keep;
    Box2i over;
};

// `in` resampled through m into an image of frame `frame`, over `region` (its data window is
// affineWindow(in's) within the region).
Image resampleAffine(const Image& in, const Affine& m, Filter f, const Box2i& frame, const Box2i& region, const KeptPass* keep = nullptr);
// The mean of `in` resampled through each of `samples` (a motion blur's shutter samples; one is a
// plain resampling), each filtered once.
Image resampleAffine(const Image& in, std::span<const Affine> samples, Filter f, const Box2i& frame, const Box2i& region,
                     const KeptPass* keep = nullptr);

} // namespace kage
