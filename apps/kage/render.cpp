#include "apps/kage/render.h"

#include "apps/kage/manifest.h"

#include "core/colour.h"
#include "core/error.h"
#include "core/files.h"
#include "core/image_io.h"
#include "core/pixel_memory.h"
#include "core/text.h"
#include "graph/evaluator.h"
#include "graph/format.h"
#include "graph/frames.h"
#include "graph/registry.h"

#include <algorithm>
#include <chrono>
#include <deque>
#include <filesystem>
#include <future>
#include <map>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <unordered_set>

namespace kage {

int RenderSummary::failed() const
{
    int n = 0;
    for (const auto& f : frames) n += f.ok ? 0 : 1;
    return n;
}

int RenderSummary::skipped() const
{
    int n = 0;
    for (const auto& f : frames) n += f.skipped ? 1 : 0;
    return n;
}

int RenderSummary::unchanged() const
{
    int n = 0;
    for (const auto& f : frames) n += f.unchanged ? 1 : 0;
    return n;
}

namespace {

// Whether RenderOptions::stop has been set (by a signal handler).
bool stopped(const std::atomic<int>* stop) { return stop && stop->load(std::memory_order_relaxed) != 0; }
using clock_type = std::chrono::steady_clock;
double since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

std::string canonical(const std::string& path)
{
    std::error_code ec;
    const std::filesystem::path p = std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
    return ec ? std::filesystem::absolute(path).lexically_normal().string() : p.string();
}

// Every file a Read reads at some frame of the render (canonical paths), and whether some frame's
// could not be resolved (a missing frame: another frame of the render may be what writes it).
struct InputFiles {
    std::unordered_set<std::string> paths;
    bool unresolved = false;
};

// Refuses, before anything is written, a Write that at some frame would replace a file a Read
// reads at that frame: the atomic rename would destroy the input mid-shot. Returns every file
// read at any frame.
InputFiles checkOutputsAreNotInputs(const ExecGraph& exec, const Evaluator& eval, const std::vector<int>& frames, const std::atomic<int>* stop)
{
    InputFiles all;
    std::vector<int> readers;
    for (size_t i = 0; i < exec.nodes.size(); ++i)
        if (!exec.nodes[i].type->isOutput()) readers.push_back(int(i));
    std::string lastIn;
    for (int f : frames) {
        if (stopped(stop)) return all;  // the frame loop reports it
        std::map<std::string, std::string> inputs;  // canonical path -> the node reading it
        for (int r : readers) {
            std::vector<std::string> files;
            try {
                files = eval.inputFiles(r, f);
            } catch (const Error&) {
                all.unresolved = true;  // a missing frame: the render reports it at that frame
                continue;
            }
            for (const std::string& file : files) inputs.emplace(canonical(file), exec.nodes[size_t(r)].path);
        }
        if (inputs.empty()) continue;
        for (const auto& input : inputs) all.paths.insert(input.first);
        for (int w : exec.outputs) {
            std::vector<std::string> files;
            try {
                files = eval.outputFiles(w, f);
            } catch (const Error&) {
                continue;
            }
            for (const std::string& file : files)
                if (auto it = inputs.find(canonical(file)); it != inputs.end())
                    throw Error("node '" + exec.nodes[size_t(w)].path + "' at frame " + std::to_string(f) + ": output file " + file +
                                " is the file node '" + it->second + "' reads at that frame: refusing to overwrite an input");
        }
    }
    return all;
}

// Refuses, before anything is written, two writes onto one file anywhere in the render: two
// Write nodes whose files are one path at a frame would write into it at once (a corrupt file),
// and a Write whose file has no frame token would overwrite it every frame of a range. Returns
// whether a file written at one frame is among `inputs`, read at another (that frame must be in
// place before the next one evaluates), or may be (some input could not be resolved).
bool checkOutputsAreDistinct(const ExecGraph& exec, const Evaluator& eval, const std::vector<int>& frames, const std::atomic<int>* stop,
                             const InputFiles& inputs)
{
    // A frame whose input is missing now may read a file an earlier frame writes; which one is
    // not known, so the render works on one frame at a time.
    bool feeds = inputs.unresolved;
    std::map<std::string, std::pair<int, int>> written;  // canonical path -> the node and frame writing it
    for (int f : frames)
        for (int w : exec.outputs) {
            if (stopped(stop)) return feeds;  // the frame loop reports it
            std::vector<std::string> files;
            try {
                files = eval.outputFiles(w, f);
            } catch (const Error&) {
                continue;  // the frame reports it
            }
            for (const std::string& file : files) {
                const auto [it, fresh] = written.emplace(canonical(file), std::pair{w, f});
                if (fresh) {
                    feeds = feeds || inputs.paths.count(it->first) != 0;
                    continue;
                }
                const auto [other, otherFrame] = it->second;
                if (other == w && otherFrame == f) continue;  // a frame listed twice: written twice, alike
                const std::string where = "node '" + exec.nodes[size_t(w)].path + "' at frame " + std::to_string(f) + ": output file " + file;
                if (other == w)
                    throw Error(where + " is the file it writes at frame " + std::to_string(otherFrame) +
                                ": its file has no frame token (####, @@@@ or %04d), so each frame would overwrite the last; add one, or render one frame");
                throw Error(where + " is also written by node '" + exec.nodes[size_t(other)].path + "' at frame " + std::to_string(otherFrame) +
                            ": two Write nodes onto one file");
            }
        }
    return feeds;
}

bool allOutputsExist(const ExecGraph& exec, const Evaluator& eval, int frame)
{
    for (int w : exec.outputs) {
        std::vector<std::string> files;
        try {
            files = eval.outputFiles(w, frame);
        } catch (const Error&) {
            return false;
        }
        if (files.empty()) return false;
        for (const std::string& file : files) {
            std::error_code ec;
            if (!std::filesystem::is_regular_file(file, ec)) return false;
        }
    }
    return true;
}
} // namespace

void checkGraphFile(const std::string& path)
{
    checkInputFile(path, "cannot open graph file");
}

namespace {

// The graph as the render sees it: loaded, with the --set values applied and its OCIO config in use.
Graph loadForRender(const RenderOptions& options, const Registry& registry)
{
    checkGraphFile(options.graphPath);
    // The graph's settings.plugins go where every type is looked up, Registry::global(); the
    // registry read here must find them (it is global, or its child).
    LoadOptions load;
    load.plugins = &Registry::global();
    Graph graph = loadGraph(options.graphPath, registry, load);
    for (const std::string& s : options.sets) {
        // JSON text is UTF-8; the parameter parser cannot even quote anything else back.
        if (!isValidUtf8(s)) throw Error("--set: the argument is not valid UTF-8 text");
        applySet(graph, registry, s);
    }
    // Loaded now, so that a bad config ($OCIO's too) is an error before any frame.
    std::string config;
    if (!graph.settings.ocioConfig.empty()) {
        const std::filesystem::path p(graph.settings.ocioConfig);
        config = p.is_absolute() ? p.string() : (std::filesystem::path(graph.directory()) / p).string();
    }
    colour::useConfig(config);
    return graph;
}

// --frames, else the graph's settings, else the graph's own range (Evaluator::graphFrameRange).
std::vector<int> frameList(const RenderOptions& options, const Graph& graph, const Evaluator& eval)
{
    if (!options.frames.empty()) return parseFrames(options.frames);
    if (!graph.settings.frames.empty()) return parseFrames(graph.settings.frames);
    const std::optional<FrameRange> range = eval.graphFrameRange();
    if (!range) throw Error(options.graphPath + ": no frame list: give --frames, or \"frames\" in the graph's settings");
    try {
        return frameSpan(range->first, range->last, "the graph's frame range");
    } catch (const Error& e) {
        throw Error(options.graphPath + ": " + e.what() + " (taken from the files its Reads find): give --frames or a \"frames\" setting");
    }
}

void useOutputDir(const RenderOptions& options, Evaluator& eval)
{
    if (options.outputDir.empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(options.outputDir, ec);
    if (ec || !std::filesystem::is_directory(options.outputDir))
        throw Error("--output-dir " + options.outputDir + ": cannot create the folder" + (ec ? ": " + ec.message() : ""));
    eval.setOutputDirectory(options.outputDir);
}

// The cache plan (RenderOptions::planCache): the last frame (by its place in the list) that needs
// each result.
using CachePlan = std::unordered_map<Hash, size_t, HashHasher>;
// Hashing a long range takes minutes: a stop (RenderOptions::stop) ends it, and the frame loop
// then stops before its first frame.
CachePlan planCache(const ExecGraph& exec, const Evaluator& eval, const std::vector<int>& frames, const std::atomic<int>* stop)
{
    CachePlan lastNeed;
    for (size_t i = 0; i < frames.size(); ++i)
        for (int w : exec.outputs) {
            if (stopped(stop)) return lastNeed;
            try {
                for (const Hash& h : eval.hashesAt(w, frames[i])) lastNeed[h] = i;
            } catch (const Error&) {
                // the frame reports its own error when its turn comes
            }
        }
    return lastNeed;
}

using FrameFiles = std::vector<std::pair<std::string, Hash>>;

// The frame loop. Up to RenderOptions::framesInFlight frames are worked on at once, each on a
// thread of its own: a frame's graph evaluates (its Reads decoding) while the frames before it
// evaluate or encode, and its Write nodes then encode into temporary files (WriteStage), all of a
// frame's at once. Frames are committed in order on this thread: a frame's files are renamed into
// place, and the frame reported, only after every earlier frame's were, so a failed frame still
// stops the render before any later file is in place, and what a render writes does not depend
// on how many frames were in flight. A frame starts only while the pixels in use and one frame's
// more are within the budget (or nothing else is in flight; roomForAnother), so frames in flight
// cannot take memory past it.
class FrameLoop {
public:
    FrameLoop(const RenderOptions& options, const ExecGraph& exec, const Evaluator& eval, Cache& cache, const std::vector<int>& frames,
              size_t budget, int framesInFlight, const std::function<void(const FrameReport&, size_t, size_t)>& onFrame, RenderSummary& summary)
        : options_(options), exec_(exec), eval_(eval), cache_(cache), frames_(frames), onFrame_(onFrame), summary_(summary),
          manifest_(options.incremental), budget_(budget),
          inFlight_(options.overlapEncode ? size_t(std::clamp(framesInFlight, 1, maxFramesInFlight)) : 1),
          policy_(options.overlapEncode ? std::launch::async : std::launch::deferred)
    {
        if (options.planCache) lastNeed_ = planCache(exec, eval, frames, options.stop);
    }

    void run()
    {
        size_t next = 0;
        bool launching = true;
        for (;;) {
            while (launching && next < frames_.size() && window_.size() < inFlight_ && roomForAnother()) {
                if (stopped(options_.stop)) {
                    summary_.interruptedBy = options_.stop->load();
                    launching = false;
                    break;
                }
                launch(next++);
            }
            if (window_.empty()) break;
            Slot slot = std::move(window_.front());
            window_.pop_front();
            if (dropping_) {
                drop(slot);
                continue;
            }
            complete(slot);
            if (halt_ || cancelled_) {
                dropping_ = true;  // the frames after it are dropped, as if never begun
                launching = false;
            }
            if (stopped(options_.stop) && launching) {
                summary_.interruptedBy = options_.stop->load();
                launching = false;  // the frames already in flight finish
            }
        }
        manifest_.flush();
    }

private:
    // A frame's work once evaluated and encoded: its files, staged, waiting to be committed.
    struct Pending {
        FrameReport report;
        clock_type::time_point t0;
        std::vector<std::unique_ptr<WriteStage>> stages;  // one a Write node, in order
        bool cancelled = false;  // RenderOptions::cancel came while the frame evaluated
        FrameFiles files;        // for the manifest, once committed
    };
    struct Slot {
        size_t index = 0;
        uint64_t generation = 0;
        // Started alone before any frame's pixels were measured: its peak is the measure, from
        // the pixels in use when it started.
        std::optional<size_t> measureFrom;
        std::optional<Pending> ready;  // a frame skipped at launch
        std::future<Pending> work;
    };

    // Starts frame `index`: skipped at once when its files are there, else evaluated and encoded
    // on a thread of its own (or, without overlap, when it is completed).
    void launch(size_t index)
    {
        Slot slot;
        slot.index = index;
        slot.generation = cache_.nextGeneration();
        const int f = frames_[index];
        Pending p;
        p.report.frame = f;
        p.t0 = clock_type::now();
        if (options_.skipExisting && allOutputsExist(exec_, eval_, f)) {
            p.report.skipped = true;
            slot.ready = std::move(p);
        } else {
            p.files = frameFiles(f);
            if (options_.incremental && !p.files.empty() &&
                std::all_of(p.files.begin(), p.files.end(), [&](const auto& file) { return manifest_.current(file.first, file.second); })) {
                p.report.skipped = p.report.unchanged = true;
                slot.ready = std::move(p);
            } else {
                if (!frameBytes_ && window_.empty()) {
                    pixel_memory::resetPeakInUse();
                    slot.measureFrom = pixel_memory::inUseBytes();
                }
                slot.work = std::async(policy_, [this, p = std::move(p)]() mutable { return work(std::move(p)); });
            }
        }
        window_.push_back(std::move(slot));
        summary_.mostFramesInFlight = std::max(summary_.mostFramesInFlight, window_.size());
    }

    // Evaluates the frame's graph, then encodes its Write nodes' files side by side, staged.
    Pending work(Pending p)
    {
        const int f = p.report.frame;
        std::vector<std::function<void()>> writes;
        try {
            for (int w : exec_.outputs)
                if (std::function<void()> write = eval_.prepare(w, f)) {
                    auto& stage = *p.stages.emplace_back(std::make_unique<WriteStage>());
                    writes.push_back([this, &stage, write = std::move(write), path = exec_.nodes[size_t(w)].path] {
                        const auto t0 = clock_type::now();
                        {
                            const WriteStage::Scope scope(stage);
                            write();
                        }
                        const std::lock_guard lock(writeSecondsMutex_);
                        summary_.writeSeconds[path] += since(t0);
                    });
                }
        } catch (const Cancelled&) {
            p.cancelled = true;
            p.stages.clear();
            return p;
        } catch (const Error& e) {
            p.report.ok = false;
            p.report.error = e.what();
            p.stages.clear();
            return p;
        }
        // The last write runs here; the others beside it.
        std::vector<std::future<void>> running;
        for (size_t i = 0; i + 1 < writes.size(); ++i) running.push_back(std::async(policy_, std::move(writes[i])));
        const auto record = [&](const std::function<void()>& run) {
            try {
                run();
            } catch (const Error& e) {
                if (p.report.ok) p.report.error = e.what();
                p.report.ok = false;
            }
        };
        // Waited for in the graph's order: the error reported is the first failing Write node's.
        for (std::future<void>& r : running) record([&] { r.get(); });
        if (!writes.empty()) record(writes.back());
        return p;
    }

    // Waits for the oldest frame, commits its files and reports it; then drops from the cache
    // what no later frame needs.
    void complete(Slot& slot)
    {
        Pending p = slot.ready ? std::move(*slot.ready) : slot.work.get();
        if (slot.measureFrom && p.report.ok && !p.cancelled) {
            const size_t peak = pixel_memory::peakInUseBytes();
            frameBytes_ = peak > *slot.measureFrom ? peak - *slot.measureFrom : 0;
        }
        if (p.cancelled) {
            // Stopped within the frame: it is dropped, and so is every frame after it.
            cancelled_ = true;
            summary_.interruptedBy = options_.stop ? options_.stop->load() : 0;
            if (summary_.interruptedBy) return;
            p.report.ok = false;
            p.report.error = "cancelled";
        }
        if (p.report.ok && !p.report.skipped) {
            try {
                for (auto& stage : p.stages) stage->commit();
            } catch (const Error& e) {
                p.report.ok = false;
                p.report.error = e.what();
            }
        }
        p.stages.clear();  // what a failed frame staged is removed
        if (!p.report.skipped) p.report.seconds = since(p.t0);
        if (p.report.ok && !p.report.skipped) {
            for (const auto& [file, hash] : p.files) manifest_.record(file, hash);
            // Written every few seconds rather than every frame (each write is the whole
            // folder's manifest): a render killed in between renders those frames again.
            if (since(lastFlush_) > manifestInterval) {
                manifest_.flush();
                lastFlush_ = clock_type::now();
            }
        }
        summary_.frames.push_back(p.report);
        ++done_;
        if (onFrame_) onFrame_(p.report, done_, frames_.size());
        if (!p.report.ok && !options_.skipBadFrames) halt_ = true;
        if (options_.planCache) {
            // The frames after this one that are in flight need results planned for later
            // frames, which stay; a result the plan cannot see stays while this frame or the one
            // before it used it.
            const size_t index = slot.index;
            const uint64_t generation = slot.generation;
            cache_.evictIf([&](const Hash& key, uint64_t used) {
                const auto it = lastNeed_.find(key);
                return it != lastNeed_.end() ? it->second <= index : used + 1 < generation;
            });
        }
    }

    // A frame after a failed or cancelled one: it finishes what it was doing and its staged files
    // are removed, unreported.
    void drop(Slot& slot)
    {
        if (!slot.work.valid() || slot.work.wait_for(std::chrono::seconds(0)) == std::future_status::deferred) return;
        try {
            slot.work.get();
        } catch (...) {
            // the render already stops for an earlier frame; this one's failure is not reported
        }
    }

    // Whether another frame may start: one always, when none is in flight; another only once a
    // frame rendered alone has measured what a frame takes (the most pixels it had in use at
    // once, beyond what was in use before it), and while the pixels in use (cached results and
    // the frames in flight; not the freed blocks kept for reuse) and one frame more would be
    // within the budget. So the first frame renders alone, and a budget smaller than two frames
    // keeps the render to one frame at a time.
    bool roomForAnother() const
    {
        if (window_.empty()) return true;
        return frameBytes_ && pixel_memory::inUseBytes() + *frameBytes_ <= budget_;
    }

    // Each file a frame writes, with its Write node's hash at that frame: what the manifest keeps.
    // Empty when the frame cannot say (its error comes when it renders).
    FrameFiles frameFiles(int f) const
    {
        FrameFiles out;
        try {
            for (int w : exec_.outputs) {
                const Hash h = eval_.hash(Source{w, 0}, f);
                for (std::string& file : eval_.outputFiles(w, f)) out.emplace_back(std::move(file), h);
            }
        } catch (const Error&) {
            return {};
        }
        return out;
    }

    static constexpr double manifestInterval = 2.0;  // seconds
    const RenderOptions& options_;
    const ExecGraph& exec_;
    const Evaluator& eval_;
    Cache& cache_;
    const std::vector<int>& frames_;
    const std::function<void(const FrameReport&, size_t, size_t)>& onFrame_;
    RenderSummary& summary_;
    CachePlan lastNeed_;
    std::mutex writeSecondsMutex_;  // writes run beside the next frame's evaluation
    Manifest manifest_;
    const size_t budget_;
    const size_t inFlight_;
    const std::launch policy_;
    std::deque<Slot> window_;  // the frames in flight, oldest first
    std::optional<size_t> frameBytes_;  // the pixels a frame takes, once measured (roomForAnother)
    clock_type::time_point lastFlush_ = clock_type::now();
    size_t done_ = 0;
    bool halt_ = false;       // a frame failed and bad frames are not skipped
    bool cancelled_ = false;  // a frame was cancelled while it evaluated
    bool dropping_ = false;   // the frames left in flight are dropped
};

} // namespace

std::vector<PlannedFrame> planRender(const RenderOptions& options)
{
    const Registry& registry = Registry::global();
    const Graph graph = loadForRender(options, registry);
    const ExecGraph exec = compile(graph, registry);
    if (exec.outputs.empty()) throw Error(options.graphPath + ": the graph has no Write node: nothing to render");
    Cache cache(Cache::defaultBudget);  // hashing computes nothing: it stays empty
    Evaluator eval(exec, cache);
    eval.setProxy(options.proxy);
    useOutputDir(options, eval);
    const std::vector<int> frames = frameList(options, graph, eval);
    checkOutputsAreDistinct(exec, eval, frames, options.stop, checkOutputsAreNotInputs(exec, eval, frames, options.stop));
    std::vector<PlannedFrame> plan;
    plan.reserve(frames.size());
    for (int f : frames) {
        PlannedFrame p;
        p.frame = f;
        try {
            for (int w : exec.outputs) {
                const Hash h = eval.hash(Source{w, 0}, f);
                for (std::string& file : eval.outputFiles(w, f)) p.outputs.emplace_back(std::move(file), h);
            }
            for (size_t i = 0; i < exec.nodes.size(); ++i)
                if (!exec.nodes[i].type->isOutput())
                    for (std::string& file : eval.inputFiles(int(i), f)) p.inputs.push_back(std::move(file));
        } catch (const Error& e) {
            p.error = e.what();
        }
        plan.push_back(std::move(p));
    }
    return plan;
}

RenderSummary render(const RenderOptions& options, const std::function<void(const FrameReport&, size_t, size_t)>& onFrame)
{
    const auto start = clock_type::now();
    const Registry& registry = Registry::global();
    const Graph graph = loadForRender(options, registry);
    const ExecGraph exec = compile(graph, registry);
    if (exec.outputs.empty()) throw Error(options.graphPath + ": the graph has no Write node: nothing to render");

    // The budget holds the cached results and the freed pixel blocks kept for reuse
    // (core/pixel_memory.h) together: a quarter of it, and at most the pool's default, is the pool's.
    const size_t budget = options.cacheBytes ? options.cacheBytes : Cache::defaultBudget;
    const size_t pool = std::min(pixel_memory::poolLimit(), budget / 4);
    pixel_memory::setPoolLimit(pool);
    Cache cache(budget - pool);
    Evaluator eval(exec, cache);
    eval.setProxy(options.proxy);
    if (options.cancel) eval.setCancel(options.cancel);
    useOutputDir(options, eval);
    const std::vector<int> frames = frameList(options, graph, eval);
    // Both checks and the cache plan take seconds over a million frames: each stops when asked.
    const bool feeds = checkOutputsAreDistinct(exec, eval, frames, options.stop, checkOutputsAreNotInputs(exec, eval, frames, options.stop));

    RenderSummary summary;
    summary.total = frames.size();
    summary.cacheBudgetBytes = budget;  // the whole of it, the pool's part included
    FrameLoop(options, exec, eval, cache, frames, budget, feeds ? 1 : options.framesInFlight, onFrame, summary).run();
    summary.seconds = since(start);
    const Cache::Stats s = cache.stats();
    summary.cacheHits = s.hits;
    summary.cacheMisses = s.misses;
    summary.cachePeakBytes = s.peakBytes;
    summary.nodeSeconds = eval.computeSeconds();
    return summary;
}

} // namespace kage
