#include "apps/kage/render.h"

#include "core/colour.h"
#include "core/error.h"
#include "core/pixel_memory.h"
#include "core/text.h"
#include "graph/evaluator.h"
#include "graph/format.h"
#include "graph/frames.h"
#include "graph/registry.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <future>
#include <map>
#include <mutex>
#include <optional>
#include <unordered_map>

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

namespace {
using clock_type = std::chrono::steady_clock;
double since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

std::string canonical(const std::string& path)
{
    std::error_code ec;
    const std::filesystem::path p = std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
    return ec ? std::filesystem::absolute(path).lexically_normal().string() : p.string();
}

// Refuses, before anything is written, a Write that at some frame would replace a file a Read
// reads at that frame: the atomic rename would destroy the input mid-shot.
void checkOutputsAreNotInputs(const ExecGraph& exec, const Evaluator& eval, const std::vector<int>& frames)
{
    std::vector<int> readers;
    for (size_t i = 0; i < exec.nodes.size(); ++i)
        if (!exec.nodes[i].type->isOutput()) readers.push_back(int(i));
    std::string lastIn;
    for (int f : frames) {
        std::map<std::string, std::string> inputs;  // canonical path -> the node reading it
        for (int r : readers) {
            std::vector<std::string> files;
            try {
                files = eval.inputFiles(r, f);
            } catch (const Error&) {
                continue;  // a missing frame: the render reports it at that frame
            }
            for (const std::string& file : files) inputs.emplace(canonical(file), exec.nodes[size_t(r)].path);
        }
        if (inputs.empty()) continue;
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
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) throw Error(path + ": cannot open graph file: no such file");
    if (std::filesystem::is_directory(status)) throw Error(path + ": cannot open graph file: it is a folder");
    if (!std::filesystem::is_regular_file(status)) throw Error(path + ": cannot open graph file: not a regular file");
}

RenderSummary render(const RenderOptions& options, const std::function<void(const FrameReport&, size_t, size_t)>& onFrame)
{
    const auto start = clock_type::now();
    const Registry& registry = Registry::global();
    checkGraphFile(options.graphPath);
    Graph graph = loadGraph(options.graphPath, registry);
    for (const std::string& s : options.sets) {
        // JSON text is UTF-8; the parameter parser cannot even quote anything else back.
        if (!isValidUtf8(s)) throw Error("--set: the argument is not valid UTF-8 text");
        applySet(graph, registry, s);
    }
    if (!graph.settings.ocioConfig.empty()) {
        const std::filesystem::path p(graph.settings.ocioConfig);
        colour::useConfig(p.is_absolute() ? p.string() : (std::filesystem::path(graph.directory()) / p).string());
    }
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
    if (!options.outputDir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(options.outputDir, ec);
        if (ec || !std::filesystem::is_directory(options.outputDir))
            throw Error("--output-dir " + options.outputDir + ": cannot create the folder" + (ec ? ": " + ec.message() : ""));
        eval.setOutputDirectory(options.outputDir);
    }

    std::vector<int> frames;
    if (!options.frames.empty()) frames = parseFrames(options.frames);
    else if (!graph.settings.frames.empty()) frames = parseFrames(graph.settings.frames);
    else {
        const std::optional<FrameRange> range = eval.graphFrameRange();
        if (!range) throw Error(options.graphPath + ": no frame list: give --frames, or \"frames\" in the graph's settings");
        for (int f = range->first; f <= range->last; ++f) frames.push_back(f);
    }

    checkOutputsAreNotInputs(exec, eval, frames);

    // The cache plan (RenderOptions::planCache): the last frame (by its place in the list) that
    // needs each result.
    std::unordered_map<Hash, size_t, HashHasher> lastNeed;
    if (options.planCache) {
        for (size_t i = 0; i < frames.size(); ++i)
            for (int w : exec.outputs) {
                try {
                    for (const Hash& h : eval.hashesAt(w, frames[i])) lastNeed[h] = i;
                } catch (const Error&) {
                    // the frame reports its own error when its turn comes
                }
            }
    }

    RenderSummary summary;
    std::mutex writeSecondsMutex;  // writes run beside the next frame's evaluation
    summary.total = frames.size();
    summary.cacheBudgetBytes = budget;  // the whole of it, the pool's part included
    size_t done = 0;
    // A frame whose writes may still be running.
    struct Pending {
        FrameReport report;
        clock_type::time_point t0;
        std::vector<std::function<void()>> writes;
        std::vector<std::future<void>> running;
    };
    std::optional<Pending> inFlight;
    bool halt = false;  // a frame failed and bad frames are not skipped
    const auto finish = [&](Pending& p) {
        for (std::future<void>& w : p.running) {
            try {
                w.get();
            } catch (const Error& e) {
                if (p.report.ok) p.report.error = e.what();
                p.report.ok = false;
            }
        }
        if (!p.report.skipped) p.report.seconds = since(p.t0);
        summary.frames.push_back(p.report);
        ++done;
        if (onFrame) onFrame(p.report, done, frames.size());
        if (!p.report.ok && !options.skipBadFrames) halt = true;
    };
    for (size_t index = 0; index < frames.size(); ++index) {
        const int f = frames[index];
        const uint64_t generation = cache.nextGeneration();
        if (options.stop && options.stop->load() != 0) {
            summary.interruptedBy = options.stop->load();
            break;
        }
        Pending p;
        p.report.frame = f;
        p.t0 = clock_type::now();
        if (options.skipExisting && allOutputsExist(exec, eval, f)) {
            p.report.skipped = true;
        } else {
            // This frame's graph evaluates while the previous frame encodes.
            try {
                for (int w : exec.outputs)
                    if (std::function<void()> write = eval.prepare(w, f))
                        p.writes.push_back([&, write = std::move(write), path = exec.nodes[size_t(w)].path] {
                            const auto t0 = clock_type::now();
                            write();
                            const std::lock_guard lock(writeSecondsMutex);
                            summary.writeSeconds[path] += since(t0);
                        });
            } catch (const Error& e) {
                p.report.ok = false;
                p.report.error = e.what();
                p.writes.clear();
            }
            if (options.planCache)
                cache.evictIf([&](const Hash& key, uint64_t used) {
                    const auto it = lastNeed.find(key);
                    return it != lastNeed.end() ? it->second <= index : used + 1 < generation;
                });
        }
        if (inFlight) {
            finish(*inFlight);
            inFlight.reset();
        }
        if (halt) break;  // the previous frame failed: this one is dropped, as if never begun
        for (std::function<void()>& w : p.writes)
            p.running.push_back(std::async(options.overlapEncode ? std::launch::async : std::launch::deferred, std::move(w)));
        inFlight = std::move(p);
        if (!options.overlapEncode || !inFlight->report.ok) {
            finish(*inFlight);
            inFlight.reset();
            if (halt) break;
        }
    }
    // A frame in flight is finished, also when the render stops early: every write is atomic.
    if (inFlight) finish(*inFlight);
    summary.seconds = since(start);
    const Cache::Stats s = cache.stats();
    summary.cacheHits = s.hits;
    summary.cacheMisses = s.misses;
    summary.cachePeakBytes = s.peakBytes;
    summary.nodeSeconds = eval.computeSeconds();
    return summary;
}

} // namespace kage
