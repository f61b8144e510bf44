#pragma once
// Batch rendering of a saved graph over a frame list: what `kage render` does, as a library so
// tests and other front ends drive the same code.
#include "core/hash.h"

#include <atomic>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace kage {

inline constexpr int maxFramesInFlight = 8;

struct RenderOptions {
    std::string graphPath;
    std::vector<std::string> sets;  // NODE.PARAM=VALUE
    std::string frames;             // "" for the graph's settings, else Evaluator::graphFrameRange()
    std::string outputDir;          // "" for the current folder
    size_t cacheBytes = 0;          // 0 for the default budget
    bool skipBadFrames = false;
    // Skip a frame when every file its Write nodes would write already exists (writes are
    // atomic, so an existing file is a complete one): resumes an interrupted render.
    bool skipExisting = false;
    // Skip a frame when the render manifest beside its files (apps/kage/manifest.h) lists each of
    // them with the hash its Write node has at that frame now, at the size it has on disk: after
    // an edit, only the frames it changed render again. It writes the manifest; a render without
    // it keeps up to date a manifest that exists (so that none lists a file it replaced).
    bool incremental = false;
    // Polled before each frame and while the cache is planned: once non-zero (a signal number,
    // set by a signal handler), the render stops, lets the writes in flight finish and reports the
    // signal in RenderSummary::interruptedBy.
    const std::atomic<int>* stop = nullptr;
    // Set together with `stop` (a signal handler sets both): the cache plan stops at once and the
    // frame being evaluated is abandoned at its next node (Evaluator::setCancel), not written.
    const std::atomic<bool>* cancel = nullptr;
    // Work on several frames at once (off: one after another, on this thread). Each frame in
    // flight evaluates, its Reads decoding, and encodes its files on threads of its own, beside
    // the frames before it; its files are renamed into place only after every earlier frame's
    // were, so a failed frame still stops the render before any later file is in place, and the
    // files written are the same with any number of frames in flight. A frame starts only while
    // the pixels in use and one frame more are within the cache budget (or no other frame is in
    // flight); the first frame renders alone, to measure what one takes. A render
    // in which a frame reads a file another frame writes works on one frame at a time.
    bool overlapEncode = true;
    int framesInFlight = 2;  // 1 to maxFramesInFlight, with overlapEncode
    // Proxy render (Evaluator::setProxy): 2 or 4 writes every image that many times smaller.
    int proxy = 1;
    // Planned caching: before the first frame the render hashes every frame's graph (without
    // computing it), and after each frame it drops the results no later frame needs: a drawing
    // held over frames or repeated in a cycle, and a constant background, stay; the rest goes
    // at once, so memory holds about two frames' work and is reused instead of growing to the
    // budget (fresh memory is what costs here: core/pixel_memory.h). Results the plan cannot
    // see (side results, inputs asked for only while computing) stay while the frame or the
    // one before used them. Off: least recently used results go only when the budget is full.
    bool planCache = true;
};

struct FrameReport {
    int frame = 0;
    bool ok = true;
    bool skipped = false;    // --skip-existing found every output file of the frame, or:
    bool unchanged = false;  // --incremental found them as the manifest lists them (skipped too)
    std::string error;
    double seconds = 0;
};

struct RenderSummary {
    std::vector<FrameReport> frames;
    double seconds = 0;
    size_t cacheHits = 0, cacheMisses = 0, cachePeakBytes = 0, cacheBudgetBytes = 0;
    // Seconds each node computed for, its inputs not counted (Evaluator::computeSeconds).
    std::map<std::string, double> nodeSeconds;
    // Seconds each Write node spent encoding and writing its files, summed over the frames; with
    // overlapped encoding this runs beside the next frame's evaluation, so it is not part of the
    // frames' evaluation time.
    std::map<std::string, double> writeSeconds;
    size_t total = 0;       // frames asked for
    // The most frames worked on at once (RenderOptions::framesInFlight, as the budget allowed).
    size_t mostFramesInFlight = 0;
    int interruptedBy = 0;  // the signal that stopped the render early, or 0
    int failed() const;
    int skipped() const;    // unchanged ones included
    int unchanged() const;
};

// What a render of `options` would do, worked out without rendering (hashing only): each frame's
// files with their Write node's hash (as the manifest keeps them) and the files its Reads read.
// Graph, usage and output-path errors throw kage::Error as render() does; a frame that cannot
// say (a missing input, a bad file name) is listed with its error.
struct PlannedFrame {
    int frame = 0;
    std::vector<std::pair<std::string, Hash>> outputs;
    std::vector<std::string> inputs;
    std::string error;  // "" when the frame could be planned
};
std::vector<PlannedFrame> planRender(const RenderOptions& options);

// Throws kage::Error unless `path` is a regular file: a FIFO or a device given as a graph would
// block the loader or never end.
void checkGraphFile(const std::string& path);

// Loads, checks and renders. Graph and usage errors throw kage::Error before any frame is
// rendered, and so does a Write that would overwrite a file a Read reads at the same frame, or a
// file another Write writes (two Write nodes onto one path, or a file without a frame token over
// several frames); a
// failing frame stops the render (or, with skipBadFrames, is reported and skipped).
// `onFrame` is called after each frame with it and the frame count.
RenderSummary render(const RenderOptions& options, const std::function<void(const FrameReport&, size_t done, size_t total)>& onFrame = {});

} // namespace kage
