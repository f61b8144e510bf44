#pragma once
// Evaluation off the UI thread. The UI posts a request (a snapshot of the graph, the node to view,
// the frame) whenever what it shows changes, and keeps drawing the last finished picture. The
// worker renders one request at a time through the engine's own evaluator (compile, Evaluator,
// pullImage: the path `kage render` takes) with one cache kept across requests, so an edit
// recomputes only what depends on it. The latest request wins: one posted while another waits
// replaces it, and the replaced one is dropped unrendered, so a drag never queues up work. A
// request already rendering when a newer one arrives is cancelled (Evaluator::setCancel: it stops
// before its next node, and what it computed stays cached for the next), unless no render has
// finished for `patience` seconds: then it runs to its end, so a drag that never pauses still
// shows a new picture every so often instead of cancelling every render it starts.
// A request may ask for a proxy (1/2, 1/4 resolution: Evaluator::setProxy) and for a region of
// the picture (what the viewer shows: only that is computed); the alpha statistics the shadow
// controls use are always measured at full resolution, whole, in the frame's own pixels.
#include "apps/kage-view/model/shadow_controls.h"
#include "core/box.h"
#include "core/image.h"
#include "graph/graph.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace kage {
class Registry;
class Cache;
}

namespace kage::view {

struct RenderRequest {
    std::shared_ptr<const Graph> graph;
    std::string node;      // a top-level node, or "node.output"
    double frame = 1;
    // A top-level link ("character") whose alpha at the reference frame the shadow controls
    // measure, or "". The reference frame is `referenceFrame`, else the first frame it has.
    std::string measure;
    std::optional<int> referenceFrame;
    uint64_t revision = 0;  // the document's revision the graph is a snapshot of
    int proxy = 1;          // 1, 2 or 4: the image comes back that many times smaller
    // The part of the picture wanted, in the frame's own pixels (view_region.h); none: all of it.
    // The image then holds that region (at the proxy: every proxy pixel it touches).
    std::optional<Box2i> region;
    // An inner node's path ("shadow/project") whose non-zero bound at the frame comes back in
    // RenderResult::bound, in the frame's own pixels: where the shadow's lattice lies. "" for none.
    std::string bound;
};

struct RenderResult {
    uint64_t id = 0;  // the request's, as request() returned it
    RenderRequest request;
    ImagePtr image;     // null when the render failed
    std::string error;  // why it failed
    std::optional<AlphaStats> stats;  // of `measure`, when asked and it rendered
    std::optional<AlphaStats> nowStats;  // of `measure` at the request's frame (for tracking)
    Box2i statsFrame;
    // The bound asked for (at the request's proxy, scaled to the frame's pixels), when it rendered.
    std::optional<Box2i> bound;
    double seconds = 0;
};

class RenderWorker {
public:
    explicit RenderWorker(const Registry& registry, size_t cacheBytes = size_t(1) << 30, double patience = 0.25);
    ~RenderWorker();
    RenderWorker(const RenderWorker&) = delete;
    RenderWorker& operator=(const RenderWorker&) = delete;

    // Posts a request, replacing (dropping) one still waiting. Returns its id (increasing).
    uint64_t request(RenderRequest r);
    // The newest result finished since the last take(), if any. Results older than one already
    // taken are never returned.
    std::optional<RenderResult> take();
    // Whether a request is waiting or rendering.
    bool busy() const;
    // Blocks until nothing waits or renders, or `seconds` pass; true when idle.
    bool waitIdle(double seconds) const;

    struct Counts {
        uint64_t requested = 0, rendered = 0, dropped = 0, cancelled = 0;
    };
    Counts counts() const;

private:
    void run();
    RenderResult render(uint64_t id, const RenderRequest& r, bool& cancelled);

    const Registry& registry_;
    std::unique_ptr<Cache> cache_;
    const double patience_;
    std::atomic<bool> cancel_{false};  // the running render is no longer wanted
    std::chrono::steady_clock::time_point lastFinished_;
    mutable std::mutex mutex_;
    mutable std::condition_variable wake_, idle_;
    std::optional<std::pair<uint64_t, RenderRequest>> pending_;
    bool rendering_ = false;
    bool stop_ = false;
    uint64_t nextId_ = 1, takenId_ = 0;
    std::optional<RenderResult> finished_;
    Counts counts_;
    std::thread thread_;
};

} // namespace kage::view
