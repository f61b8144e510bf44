#pragma once
// LocalBlur's polygon regions as they are written (`regionN_points`: "x,y x,y x,y ..."), read by
// the node and by kage-view's handles alike.
#include "graph/param.h"

#include <string>
#include <vector>

namespace kage {

inline constexpr int localBlurMaxCorners = 16;

// The corners of `text`, in order, or false with `why` saying what is wrong (a word that is no
// coordinate, an odd count, fewer than 3 or more than 16 corners).
bool parsePolygon(const std::string& text, std::vector<Vec2>& corners, std::string& why);

} // namespace kage
