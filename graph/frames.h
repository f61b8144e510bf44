#pragma once
// Frame lists and frame-numbered paths, in the syntax oiiotool and Nuke users know.
//   frames:  "1-10", "1-100x2", "5", lists joined by commas: "1-48x2,60". "10-1" counts down.
//   paths:   a run of N '#' or N '@' is the frame number padded to N digits ("####" -> 0007),
//            "%04d" likewise, as printf would.
#include <string>
#include <vector>

namespace kage {

// Throws kage::Error quoting the part of `text` that is wrong.
std::vector<int> parseFrames(const std::string& text);
bool hasFramePattern(const std::string& path);
// Throws kage::Error when a token pads to more than 32 digits ("%040d", a run of 33 '#').
std::string expandFramePattern(const std::string& path, int frame);

} // namespace kage
