#pragma once
// Public (SDK), installed as <kage/core/curve.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// Keyframe curves, as the shadow model's "Keyframes" section defines them. A key's interpolation
// governs the segment from it to the next key; before the first key and after the last the value
// holds. Vectors interpolate per component, so a curve evaluates one component at a time.
#include <string_view>
#include <vector>

namespace kage {

enum class Interp { Constant, Linear, Smooth, Spline };

const char* interpName(Interp i);
bool parseInterp(std::string_view s, Interp& out);

struct Key {
    double frame = 0;
    double value = 0;
    Interp interp = Interp::Linear;
};

// Keys must be sorted by frame with no two on the same frame (the loader checks).
double evaluateCurve(const std::vector<Key>& keys, double frame);

} // namespace kage
