#pragma once
// Exact Euclidean distance transforms (Felzenszwalb and Huttenlocher, "Distance Transforms of
// Sampled Functions", 2012): a lower envelope of parabolas, one pass along the rows and one down
// the columns, linear in the pixels whatever the distance. The shadow's inflate, Dilate and
// EdgeBlur measure with them.
#include "core/image.h"

#include <vector>

namespace kage {

// Their per-pixel vectors come from the pixel pool (core/pixel_memory.h): a large matte's
// intermediates would otherwise take fresh memory from the kernel at every call, which costs
// more than the transform.

// A grid cell's distance to the nearest cell where `feature` holds (centre to centre), for every
// cell of a w x h grid stored row by row; 1e10 where no cell holds.
PooledVector<double> distanceTransform(const std::vector<char>& feature, int w, int h);

// The same, with the nearest feature cell of every cell (its index y * w + x; any index where no
// cell holds).
struct NearestFeature {
    PooledVector<double> distance;
    PooledVector<int> cell;
};
NearestFeature nearestFeature(const std::vector<char>& feature, int w, int h);
NearestFeature nearestFeature(const char* feature, int w, int h);

// The signed distance from pixel centres to the edge of a matte: the 0.5 level set of its alpha
// (held to [0, 1], NaN as 0), negative inside (alpha >= 0.5), to sub-pixel accuracy. The edge
// pixels are those with a 4-neighbour across the level (a pixel of full or no coverage only where
// that neighbour is one too). One of partial coverage places an edge point from its coverage and
// alpha gradient, as Gustavson and Strand's anti-aliased distance transform does ("Anti-aliased
// Euclidean distance transform", 2011): exact for a straight edge. One of full or no coverage has
// its edge along the sides it shares with those neighbours, as a binary matte's is. A pixel's
// distance is the least distance to the edges of the edge pixels whose centres are nearest to it
// and to its 8 neighbours.
struct EdgeDistances {
    Box2i window;
    PooledVector<float> distance;  // per pixel of window, row by row
    // For each pixel of window, an inside pixel next to that edge point (the pixel itself when it
    // is inside): where a grown matte takes its colour from.
    PooledVector<int> insideX, insideY;
};

// How far beyond `window` edgeDistances reads the matte for `range`: the caller's input region.
int edgeDistanceReach(double range);
// Distances over `window`, right where they are within `range` (elsewhere beyond it), reading
// the matte over window grown by edgeDistanceReach(range): a part of the window comes out as it
// is in the whole.
EdgeDistances edgeDistances(const Image& matte, Box2i window, double range);

} // namespace kage
