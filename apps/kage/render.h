#pragma once
// Batch rendering of a saved graph over a frame list: what `kage render` does, as a library so
// tests and other front ends drive the same code.
#include <functional>
#include <string>
#include <vector>

namespace kage {

struct RenderOptions {
    std::string graphPath;
    std::vector<std::string> sets;  // NODE.PARAM=VALUE
    std::string frames;             // "" for the graph's settings, else its inputs' range
    std::string outputDir;          // "" for the current folder
    size_t cacheBytes = 0;          // 0 for the default budget
    bool skipBadFrames = false;
};

struct FrameReport {
    int frame = 0;
    bool ok = true;
    std::string error;
    double seconds = 0;
};

struct RenderSummary {
    std::vector<FrameReport> frames;
    double seconds = 0;
    size_t cacheHits = 0, cacheMisses = 0, cachePeakBytes = 0;
    int failed() const;
};

// Loads, checks and renders. Graph and usage errors throw kage::Error before any frame is
// rendered; a failing frame stops the render (or, with skipBadFrames, is reported and skipped).
// `onFrame` is called after each frame with it and the frame count.
RenderSummary render(const RenderOptions& options, const std::function<void(const FrameReport&, size_t done, size_t total)>& onFrame = {});

} // namespace kage
