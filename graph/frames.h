#pragma once
// Frame lists and frame-numbered paths, in the syntax oiiotool and Nuke users know.
//   frames:  "1-10", "1-100x2", "5", lists joined by commas: "1-48x2,60". "10-1" counts down.
//   paths:   a run of N '#' or N '@' is the frame number padded to N digits ("####" -> 0007),
//            "%04d" likewise, as printf would.
#include <string>
#include <vector>

namespace kage {

// Throws kage::Error quoting the part of `text` that is wrong. At most limits::frameCount frames,
// each within limits::frameNumber of 0.
std::vector<int> parseFrames(const std::string& text);

// Frame numbers, wherever they come from, are checked here: within limits::frameNumber of 0
// (graph/limits.h), so that adding an offset to one never leaves int.
bool isFrameNumber(double frame);
// "frames run from -100000000 to 100000000": what a refusal of a frame number says.
std::string frameLimitText();
// The whole frame number `frame` rounds to; throws kage::Error "<what> <frame>, is beyond the
// frames kage renders (frames run from ...)" when it is beyond the limit (or not a number).
int checkedFrame(double frame, const std::string& what);
// A frame as a person writes it: "12", "12.5", "-3.25", never "1.23457e+06".
std::string frameText(double frame);
// first..last as a frame list; throws kage::Error "<what> first-last has more than a million
// frames" past limits::frameCount.
std::vector<int> frameSpan(int first, int last, const std::string& what);
bool hasFramePattern(const std::string& path);
// Throws kage::Error when a token pads to more than 32 digits ("%040d", a run of 33 '#').
std::string expandFramePattern(const std::string& path, int frame);

} // namespace kage
