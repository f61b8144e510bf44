#include "apps/kage/render.h"

#include "core/colour.h"
#include "core/error.h"
#include "graph/evaluator.h"
#include "graph/format.h"
#include "graph/frames.h"
#include "graph/registry.h"

#include <chrono>
#include <filesystem>

namespace kage {

int RenderSummary::failed() const
{
    int n = 0;
    for (const auto& f : frames) n += f.ok ? 0 : 1;
    return n;
}

namespace {
using clock_type = std::chrono::steady_clock;
double since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }
} // namespace

RenderSummary render(const RenderOptions& options, const std::function<void(const FrameReport&, size_t, size_t)>& onFrame)
{
    const auto start = clock_type::now();
    const Registry& registry = Registry::global();
    Graph graph = loadGraph(options.graphPath, registry);
    for (const std::string& s : options.sets) applySet(graph, registry, s);
    if (!graph.settings.ocioConfig.empty()) {
        const std::filesystem::path p(graph.settings.ocioConfig);
        colour::useConfig(p.is_absolute() ? p.string() : (std::filesystem::path(graph.directory()) / p).string());
    }
    const ExecGraph exec = compile(graph, registry);
    if (exec.outputs.empty()) throw Error(options.graphPath + ": the graph has no Write node: nothing to render");

    Cache cache(options.cacheBytes ? options.cacheBytes : Cache::defaultBudget);
    Evaluator eval(exec, cache);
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
        std::optional<FrameRange> range;
        for (int w : exec.outputs)
            if (auto r = eval.frameRange(w)) range = range ? FrameRange{std::min(range->first, r->first), std::max(range->last, r->last)} : *r;
        if (!range) throw Error(options.graphPath + ": no frame list: give --frames, or \"frames\" in the graph's settings");
        for (int f = range->first; f <= range->last; ++f) frames.push_back(f);
    }

    RenderSummary summary;
    size_t done = 0;
    for (int f : frames) {
        FrameReport report;
        report.frame = f;
        const auto t0 = clock_type::now();
        try {
            for (int w : exec.outputs) eval.execute(w, f);
        } catch (const Error& e) {
            report.ok = false;
            report.error = e.what();
        }
        // Hashes of finished frames are not needed again: keep the memo small on long shots.
        eval.invalidate();
        report.seconds = since(t0);
        summary.frames.push_back(report);
        ++done;
        if (onFrame) onFrame(report, done, frames.size());
        if (!report.ok && !options.skipBadFrames) break;
    }
    summary.seconds = since(start);
    const Cache::Stats s = cache.stats();
    summary.cacheHits = s.hits;
    summary.cacheMisses = s.misses;
    summary.cachePeakBytes = s.peakBytes;
    return summary;
}

} // namespace kage
