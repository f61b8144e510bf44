#pragma once
// The occluder layers beside the character, as ShadowMapProject casts them and DepthComposite
// stacks them: one list, so a fifth layer is kOtherLayers + 1 here, not a new port in two nodes.
// Layer k's input is "other" (k = 0) or "other_<k + 1>", its depth parameter "<input>_depth",
// the names graph files have used since the layers began.
#include <string>

namespace kage::shadow {

constexpr int kOtherLayers = 3;

inline std::string otherLayerInput(int k) { return k == 0 ? "other" : "other_" + std::to_string(k + 1); }
inline std::string otherLayerDepth(int k) { return otherLayerInput(k) + "_depth"; }
// Each layer 60 pixels behind the one before: apart by default, in the order of the inputs.
inline double otherLayerDefaultDepth(int k) { return -60.0 * (k + 1); }

} // namespace kage::shadow
