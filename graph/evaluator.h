#pragma once
// Public (SDK), installed as <kage/graph/evaluator.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// Pull-based, lazy, cached evaluation of an ExecGraph.
//
// A request names an output, a frame and a region of interest (in the pixels of the output's
// frame): each node says what region of each input that takes (a blur its reach more, a crop
// less), so nodes compute no more than is looked at, and no less than a filter downstream needs.
// The frame (format) of any output is known without computing pixels (NodeType::format): "the
// whole picture" is a request for that, grown by an overscan.
// Asking for one output at one frame hashes the nodes it depends on (memoised for the pull; a
// hash does not depend on the region), looks each result up in the cache by that hash and the
// region (a result kept for a larger region serves a smaller one) and computes only what is
// missing. The memo lives for one top-level call and no longer, so a parameter edited in place
// between two calls is always seen: there is nothing to invalidate.
// Nodes reach their inputs and parameters through a Context, so a node never knows how results
// are cached or scheduled.
#include "core/cache.h"
#include "graph/exec.h"

#include <atomic>
#include <functional>
#include <map>
#include <mutex>

namespace kage {

class Evaluator;
// The hashes one top-level call has worked out (evaluator.cpp).
class HashMemo;

// What a node sees while it hashes or computes one output at one frame, over one region.
class Context final : public ParamSource {
public:
    double frame() const { return frame_; }
    // The region of the output asked for: the node's result must be right over all of it, and
    // may hold more (its data window is the node's to choose, as tight as it can). Empty while
    // the node only hashes, and for an output node (Write), which asks for its inputs' frames.
    const Box2i& region() const { return region_; }
    // The proxy factor: 1 at full resolution, 2 or 4 when images are that many times smaller
    // (Evaluator::setProxy). Parameters marked in pixels come already divided by it.
    int proxy() const;
    const ExecNode& node() const;
    const std::string& path() const { return node().path; }

    // Parameters: a node reads its own through the handles it declared (ParamSource::get, isAuto,
    // unlessAuto). Values are at the frame, keyed values held to the parameter's range, and
    // lengths in pixels divided by the proxy factor.
    const NodeType& type() const override;
    Value value(int index) const override;
    // By name, for code that knows no handles (the testing harness, generic tools); throws
    // kage::Error naming the node when the type has no such parameter.
    Value param(const std::string& name) const;
    // Parameter `index` at another time (a fraction of a frame: a motion blur's shutter sample),
    // held and scaled as value() is. ParamsAt reads every parameter so, with the same handles.
    Value valueAt(int index, double frame) const;

    bool connected(int input) const;
    // An input's hash, frame and result at the frame this node asks it at (NodeType::inputFrame)
    // and over the region it asks of it (NodeType::inputRegion), or at another frame and region.
    Hash inputHash(int input) const;
    Hash inputHash(int input, double frame) const;
    Box2i inputFormat(int input) const;
    Box2i inputFormat(int input, double frame) const;
    ImagePtr inputImage(int input) const;
    ImagePtr inputImage(int input, double frame) const;
    ImagePtr inputImage(int input, double frame, const Box2i& region) const;
    // The input over its whole frame (what measuring a silhouette, or writing a file, needs).
    ImagePtr wholeInputImage(int input, double frame) const;
    std::optional<FrameRange> inputFrameRange(int input) const;
    // The node that feeds `input` (past any pass-through), as it is at the frame this node asks
    // it at, with no region (its parameters and inputs are read; what it takes of its own inputs
    // is asked explicitly); nothing when the input is not connected. For a node that folds that
    // node's work into its own: consecutive Transforms resample the pixels once.
    std::optional<Context> upstream(int input) const;
    // Where an output node puts a relative file: the render's output folder, else the current one.
    std::string outputPath(const std::string& file) const;

    // A side result (statistics of an input, say) cached like any other result under `key`.
    template <class T, class F>
    std::shared_ptr<const T> memo(const Hash& key, F&& make) const
    {
        return std::static_pointer_cast<const T>(memoImpl(key, [&]() {
            auto p = std::make_shared<const T>(make());
            return Result{p, sizeof(T) + p->bytes(), std::nullopt};
        }));
    }

    // Throws kage::Error prefixed with where(): the node's path and the frame.
    [[noreturn]] void fail(const std::string& message) const;
    // The whole frame number `frame` rounds to, checked against limits::frameNumber (graph/frames.h
    // checkedFrame): a node's frame arithmetic past it fails here, naming `what` and the node.
    int frameNumber(double frame, const std::string& what) const;
    // Fails unless `image`, from input `input`, has the frame `frame` of input `reference`:
    // layers of different frame sizes do not line up, and placing one by its top-left corner in
    // the other's frame would hide the mistake. The message names both inputs and both sizes.
    void requireSameFrame(int input, const Image& image, int reference, const Box2i& frame) const;
    std::string where() const;  // "node 'shadow/blur' at frame 12", or "node 'plate' (its frame range)"

private:
    friend class Evaluator;
    Context(const Evaluator& e, HashMemo& memo, int node, double frame, Box2i region)
        : eval_(&e), memo_(&memo), node_(node), frame_(frame), region_(region)
    {
    }
    std::shared_ptr<const void> memoImpl(const Hash& key, const std::function<Result()>& make) const;

    const Evaluator* eval_;
    // The memo of the top-level call this node runs in: its inputs' hashes and pulls join it,
    // also from the threads of a parallel kernel.
    HashMemo* memo_;
    int node_;
    double frame_;
    Box2i region_;
    bool forRange_ = false;  // working out the node's frame range (read at frame 0), at no frame of its own
};

// A node's parameters at another time, read with its handles: ParamsAt(ctx, 12.25).get(h).
class ParamsAt final : public ParamSource {
public:
    ParamsAt(const Context& ctx, double frame) : ctx_(ctx), frame_(frame) {}
    const NodeType& type() const override { return ctx_.type(); }
    Value value(int index) const override { return ctx_.valueAt(index, frame_); }

private:
    const Context& ctx_;
    double frame_;
};

// Every public call below is a top-level call: it hashes with a memo of its own, which the nested
// calls made through the Context share and which is gone when it returns.
class Evaluator {
public:
    Evaluator(const ExecGraph& graph, Cache& cache);

    Hash hash(Source s, double frame) const;
    // The output's frame (format) at a frame, without computing pixels.
    Box2i format(Source s, double frame) const;
    // The output over `region`; the image may hold more than was asked for, and is right over
    // the region.
    Result pull(Source s, double frame, const Box2i& region) const;
    ImagePtr pullImage(Source s, double frame, const Box2i& region) const;
    // The whole picture: the output's frame grown by `overscan` pixels on every side.
    Result pull(Source s, double frame, int overscan = 0) const;
    ImagePtr pullImage(Source s, double frame, int overscan = 0) const;
    // Runs an output node (Write) at a frame: pulls its inputs and writes.
    void execute(int node, double frame) const;
    // The same in two steps (NodeType::prepare): evaluates the node's inputs here and returns the
    // rest (encoding and writing), safe to run on another thread while this evaluator goes on;
    // its errors name the node and frame as execute()'s do.
    std::function<void()> prepare(int node, double frame) const;
    std::optional<FrameRange> frameRange(int node) const;
    // The graph's frames when no frame list is given, for `kage render` and the viewer's timeline
    // alike: the union of the Write nodes' ranges when there are Write nodes, else of every node's.
    std::optional<FrameRange> graphFrameRange() const;
    // The files a node reads or writes at a frame (NodeType::inputFiles, outputFiles).
    std::vector<std::string> inputFiles(int node, double frame) const;
    std::vector<std::string> outputFiles(int node, double frame) const;

    // The folder relative output files go to ("" for the current folder).
    void setOutputDirectory(std::string dir) { outputDirectory_ = std::move(dir); }
    const std::string& outputDirectory() const { return outputDirectory_; }

    // Proxy rendering, as Nuke's proxy mode: every image is `factor` (1, 2 or 4) times smaller
    // than the graph says, Read downsamples what it reads, and each parameter in pixels
    // (ParamSpec::pixels: lengths, positions, frame sizes) is divided by the factor, so the
    // picture is the full one at a lower resolution. The factor is part of every result's key.
    void setProxy(int factor);
    int proxy() const { return proxy_; }

    // While *flag is true, pull() throws kage::Cancelled before it computes a node and after a
    // node it computed returns: another thread stops a render that is no longer wanted (the
    // viewer, when a newer edit arrives) within one node's compute. Results already computed stay
    // cached, so the next render starts from them.
    void setCancel(const std::atomic<bool>* flag) { cancel_ = flag; }

    // The key of every result an output node's inputs need at a frame, from hashing alone (no
    // computing): what a batch render plans its cache with. Side results a node keeps with
    // Context::memo, and inputs a node asks for only while it computes, are not among them.
    std::vector<Hash> hashesAt(int node, double frame) const;

    const ExecGraph& graph() const { return graph_; }
    Cache& cache() const { return cache_; }

    // How often each node (by path) was computed: what the invalidation tests count.
    std::map<std::string, int> computeCounts() const;
    // And the seconds each computed node took itself (its inputs' time not counted), wall clock,
    // summed over its computes: where a render's time goes (kage render --json's node_seconds).
    // Output nodes are not computed but executed, and are not listed.
    std::map<std::string, double> computeSeconds() const;
    void resetCounts() const;

private:
    friend class Context;
    // The same, inside a top-level call.
    Hash hash(HashMemo& memo, Source s, double frame) const;
    Box2i format(HashMemo& memo, Source s, double frame) const;
    Result pull(HashMemo& memo, Source s, double frame, const Box2i& region) const;
    std::optional<FrameRange> frameRange(HashMemo& memo, int node) const;
    // A node that passes through resolves to the source it hands on, at the frame it asks that
    // source at and over the same region.
    struct Leaf {
        Source source;
        double frame;
        Box2i region;
    };
    Leaf passThroughSource(HashMemo& memo, Source s, double frame, const Box2i& region) const;

    const ExecGraph& graph_;
    Cache& cache_;
    std::string outputDirectory_;
    int proxy_ = 1;
    const std::atomic<bool>* cancel_ = nullptr;
    mutable std::mutex countMutex_;
    mutable std::vector<int> counts_;
    mutable std::vector<double> seconds_;
};

} // namespace kage
