// kage: the command line. render, validate, info and nodes over saved graphs.
// Exit codes: 0 done, 1 a frame failed, 2 a usage or graph error, 128 + the signal (130 SIGINT,
// 143 SIGTERM) when a render was interrupted.
#include "apps/kage/farm.h"
#include "apps/kage/render.h"
#include "core/cache.h"
#include "core/image_io.h"
#include "core/error.h"
#include "graph/exec.h"
#include "graph/format.h"
#include "graph/plugins.h"
#include "graph/registry.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <semaphore.h>
#include <thread>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <sys/resource.h>
#include <unistd.h>

using namespace kage;
using json = nlohmann::json;

namespace {

// Set by the first SIGINT or SIGTERM: the render stops planning, abandons the frame it is
// evaluating at the next node (Evaluator::setCancel) and lets the writes in progress finish. The
// handler does nothing else, except on a second signal, when the user insists: it deletes the
// temporary file of the frame being written (unlink is async-signal-safe) and dies of the signal.
std::atomic<int> stopSignal{0};
std::atomic<bool> cancelFlag{false};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free, "stored from a signal handler");

// A second after the first signal kage has stopped, wherever it was: a node computing for longer
// than that (a huge file decoding), a write still encoding, an open that blocks (a stalled network
// share) or a long plan. The watchdog thread waits for the handler's sem_post (async-signal-safe),
// gives the orderly stop that long, then removes the temporary files and exits with 128 + the
// signal: every file left is then a complete one, renamed into place before.
sem_t signalled;
constexpr auto orderlyStop = std::chrono::milliseconds(800);

// The largest --cache-mb: 1 TiB, past any machine kage renders on; and --threads: past any core
// count, so that a typo is not taken for "every core".
constexpr long maxCacheMb = 1l << 20;
constexpr int maxThreads = 1024;

extern "C" void onStopSignal(int sig)
{
    int expected = 0;
    if (stopSignal.compare_exchange_strong(expected, sig)) {
        cancelFlag.store(true);
        sem_post(&signalled);
        return;
    }
    kage::removeTemporaryImages();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void startWatchdog()
{
    std::thread([] {
        while (sem_wait(&signalled) != 0) {
        }
        std::this_thread::sleep_for(orderlyStop);
        kage::removeTemporaryImages();
        const int sig = stopSignal.load();
        const char* msg = sig == SIGTERM ? "kage render: interrupted by SIGTERM: stopped at once (the work in flight did not finish within a second)\n"
                                         : "kage render: interrupted by SIGINT: stopped at once (the work in flight did not finish within a second)\n";
        (void)!::write(STDERR_FILENO, msg, std::strlen(msg));
        ::_exit(128 + sig);
    }).detach();
}

void installSignalHandlers()
{
    sem_init(&signalled, 0, 0);
    startWatchdog();
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;  // system calls in flight carry on: the writes in flight complete
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    // Past the file-size limit a write must fail with EFBIG, reported as an error, rather than
    // kill the process with a half-written temporary file.
    std::signal(SIGXFSZ, SIG_IGN);
}

const char* signalName(int sig)
{
    switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: return "a signal";
    }
}

size_t peakRssBytes()
{
    struct rusage u {};
    getrusage(RUSAGE_SELF, &u);
    return size_t(u.ru_maxrss) * 1024;  // kilobytes on Linux
}

std::string valueText(const ParamSpec& spec, const Value& v)
{
    if (v.automatic) return "auto";
    std::ostringstream os;
    const int n = componentCount(spec.type);
    if (n == 0) return "\"" + v.s + "\"";
    if (spec.type == ParamType::Bool) return v.v[0] != 0 ? "true" : "false";
    if (n > 1) os << "[";
    for (int c = 0; c < n; ++c) os << (c ? ", " : "") << v.v[size_t(c)];
    if (n > 1) os << "]";
    return os.str();
}

// A Markdown table cell: a bare '|' would end it, so every one is escaped.
std::string cell(const std::string& text)
{
    std::string out;
    for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
}

void printParam(std::ostream& os, const ParamSpec& p, bool markdown)
{
    std::ostringstream range;
    if (p.type == ParamType::Enum) {
        for (size_t i = 0; i < p.choices.size(); ++i) range << (i ? " | " : "") << p.choices[i];
    } else if (p.min || p.max) {
        range << "[" << (p.min ? std::to_string(*p.min) : "-inf") << ", " << (p.max ? std::to_string(*p.max) : "inf") << "]";
    }
    std::string r = range.str();
    // Drop the trailing zeros std::to_string leaves.
    for (const std::string z : {".000000"}) {
        size_t k;
        while ((k = r.find(z)) != std::string::npos) r.erase(k, z.size());
    }
    // "pixels": a length or position that a proxy render divides (ParamSpec::pixels).
    const std::string type = std::string(paramTypeName(p.type)) + (p.pixels ? ", pixels" : "");
    if (markdown)
        os << "| `" << cell(p.name) << "` | " << type << " | `" << cell(valueText(p, p.defaultValue)) << "` | " << cell(r) << " | " << cell(p.doc) << " |\n";
    else
        os << "    " << p.name << " (" << type << ", default " << valueText(p, p.defaultValue)
           << (r.empty() ? "" : ", " + r) << "): " << p.doc << "\n";
}

void printPorts(std::ostream& os, const char* what, const std::vector<PortSpec>& ports, bool markdown)
{
    if (ports.empty()) return;
    os << (markdown ? "\n**" : "  ") << what << (markdown ? "**\n\n" : ":\n");
    for (const PortSpec& p : ports) {
        if (markdown) os << "- `" << p.name << "` (" << p.type << (p.optional ? ", optional" : "") << "): " << p.doc << "\n";
        else os << "    " << p.name << " (" << p.type << (p.optional ? ", optional" : "") << "): " << p.doc << "\n";
    }
}

void printType(std::ostream& os, const std::string& name, int version, const std::string& doc, const std::vector<PortSpec>& in,
               const std::vector<PortSpec>& out, const std::vector<ParamSpec>& params, bool markdown, const std::string& file = "",
               const std::string& plugin = "")
{
    if (markdown)
        os << "## " << name << "\n\n" << doc << (file.empty() ? "" : " Group file: `" + file + "`.") << (plugin.empty() ? "" : " Plugin: `" + plugin + "`.")
           << " (version " << version << ")\n";
    else
        os << name << " (version " << version << (file.empty() ? "" : ", group " + file) << (plugin.empty() ? "" : ", plugin " + plugin) << ")\n  " << doc
           << "\n";
    printPorts(os, "inputs", in, markdown);
    printPorts(os, "outputs", out, markdown);
    if (params.empty()) {
        os << "\n";
        return;
    }
    if (markdown) os << "\n| parameter | type | default | range | meaning |\n|---|---|---|---|---|\n";
    else os << "  parameters:\n";
    for (const ParamSpec& p : params) printParam(os, p, markdown);
    os << "\n";
}

// Group definitions shipped in the search path, listed beside the built-in types.
std::vector<std::pair<std::string, std::shared_ptr<const GroupDef>>> libraryGroups(const Registry& registry)
{
    std::vector<std::pair<std::string, std::shared_ptr<const GroupDef>>> out;
    for (const std::string& dir : LoadOptions::defaultSearchPath()) {
        std::error_code ec;
        std::vector<std::filesystem::path> files;
        for (const auto& e : std::filesystem::directory_iterator(dir, ec))
            if (e.path().extension() == ".kage") files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (const auto& f : files) {
            try {
                Graph g = loadGraph(f.string(), registry);
                if (!g.interface) continue;
                auto def = std::make_shared<GroupDef>(*g.interface);
                out.emplace_back(f.filename().string(), def);
            } catch (const Error&) {
                // A broken file in the library is `kage validate`'s business, not the listing's.
            }
        }
    }
    return out;
}

// A graph's settings.plugins are loaded with it (into the registry every command reads).
LoadOptions withPlugins()
{
    LoadOptions options;
    options.plugins = &Registry::global();
    return options;
}

int cmdNodes(const std::string& type, bool markdown)
{
    const Registry& registry = Registry::global();
    std::ostream& os = std::cout;
    if (markdown) os << "# kage node reference\n\nGenerated by `kage nodes --markdown`; do not edit by hand.\n\n";
    bool found = false;
    for (const NodeType* t : registry.all()) {
        if (!type.empty() && t->name() != type) continue;
        found = true;
        printType(os, t->name(), t->version(), t->doc(), t->inputs(), t->outputs(), t->params(), markdown, "", registry.origin(t->name()));
    }
    for (const auto& [file, def] : libraryGroups(registry)) {
        if (!type.empty() && def->name != type && file != type) continue;
        found = true;
        std::vector<ParamSpec> params;
        for (const PromotedParam& p : def->params) params.push_back(p.spec);
        printType(os, def->name, formatVersion, def->doc, def->inputs, def->outputs, params, markdown, file);
    }
    if (!found) {
        std::cerr << "kage nodes: no node type '" << type << "' (kage nodes lists them all)\n";
        return 2;
    }
    return 0;
}

int cmdValidate(const std::string& path)
{
    const Registry& registry = Registry::global();
    checkGraphFile(path);
    Graph g = loadGraph(path, registry, withPlugins());
    if (g.interface) {
        // A group definition is checked as it loads; its "@port" links are bound only where a
        // Group node instantiates it.
        std::cout << path << ": ok, group '" << g.interface->name << "' with " << g.nodes.size() << " nodes, "
                  << g.interface->inputs.size() << " inputs, " << g.interface->params.size() << " promoted parameters\n";
        return 0;
    }
    const ExecGraph exec = compile(g, registry);
    std::cout << path << ": ok, " << g.nodes.size() << " nodes (" << exec.nodes.size() << " after expanding groups), "
              << exec.outputs.size() << " outputs\n";
    return 0;
}

int cmdInfo(const std::string& path)
{
    const Registry& registry = Registry::global();
    checkGraphFile(path);
    Graph g = loadGraph(path, registry, withPlugins());
    const ExecGraph exec = compile(g, registry);
    std::cout << path << "\n  format version " << formatVersion << (g.settings.frames.empty() ? "" : ", frames " + g.settings.frames) << "\n  nodes:\n";
    for (const auto& [name, n] : g.nodes)
        std::cout << "    " << name << " (" << n.type << (n.group ? " " + n.groupFile : "") << ")\n";
    std::cout << "  links:\n";
    for (const auto& [name, n] : g.nodes)
        for (const auto& [port, link] : n.inputs) std::cout << "    " << link.text() << " -> " << name << "." << port << "\n";
    std::cout << "  parameters (NODE.PARAM, for --set):\n";
    for (const auto& [name, n] : g.nodes) {
        const NodeType* t = n.group ? nullptr : registry.find(n.type);
        std::vector<ParamSpec> specs;
        if (n.group)
            for (const auto& p : n.group->params) specs.push_back(p.spec);
        else if (t)
            specs = t->params();
        for (const ParamSpec& s : specs) {
            auto it = n.params.find(s.name);
            std::string v = it == n.params.end() ? valueText(s, s.defaultValue) : it->second.animated() ? "keyed (" + std::to_string(it->second.keys().size()) + " keys)" : valueText(s, it->second.constant());
            std::cout << "    " << name << "." << s.name << " = " << v << (it == n.params.end() ? "" : "  (set)") << "\n";
        }
    }
    std::cout << "  outputs:";
    for (int w : exec.outputs) std::cout << " " << exec.nodes[size_t(w)].path;
    std::cout << "\n";
    return 0;
}

std::string formatSeconds(double s)
{
    std::ostringstream os;
    os.setf(std::ios::fixed);
    os.precision(s < 10 ? 2 : 0);
    os << s << " s";
    return os.str();
}

int cmdRender(RenderOptions options, int threads, bool jsonProgress)
{
    installSignalHandlers();
    options.stop = &stopSignal;
    options.cancel = &cancelFlag;
    std::unique_ptr<tbb::global_control> control;
    if (threads > 0) control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(threads));
    // One thread means one: no encoding beside the evaluation either.
    if (threads == 1) options.overlapEncode = false;
    const bool tty = !jsonProgress && isatty(STDERR_FILENO);
    const auto start = std::chrono::steady_clock::now();
    const auto onFrame = [&](const FrameReport& r, size_t done, size_t total) {
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double fps = elapsed > 0 ? double(done) / elapsed : 0;
        const double left = fps > 0 ? double(total - done) / fps : 0;
        if (jsonProgress) {
            json j{{"event", "frame"}, {"frame", r.frame}, {"ok", r.ok}, {"seconds", r.seconds}, {"done", done}, {"total", total}, {"fps", fps}};
            if (!r.ok) j["error"] = r.error;
            if (r.skipped) j["skipped"] = true;
            if (r.unchanged) j["unchanged"] = true;
            std::cout << j.dump() << std::endl;
            return;
        }
        if (!r.ok) std::cerr << (tty ? "\r\033[K" : "") << "kage render: frame " << r.frame << " failed: " << r.error << "\n";
        if (tty) {
            const int width = 30, filled = int(width * double(done) / double(total));
            std::cerr << "\r[" << std::string(size_t(filled), '#') << std::string(size_t(width - filled), '.') << "] " << done << "/" << total
                      << " frames  " << std::fixed << std::setprecision(2) << fps << " fps  " << formatSeconds(left) << " left" << std::flush;
        } else if (r.unchanged) {
            std::cout << "frame " << r.frame << " skipped: unchanged since its files were rendered (" << done << "/" << total << ")" << std::endl;
        } else if (r.skipped) {
            std::cout << "frame " << r.frame << " skipped: its files exist (" << done << "/" << total << ")" << std::endl;
        } else if (r.ok) {
            std::cout << "frame " << r.frame << " done in " << formatSeconds(r.seconds) << " (" << done << "/" << total << ")" << std::endl;
        }
    };
    const RenderSummary s = render(options, onFrame);
    if (tty) std::cerr << "\n";
    const int failed = s.failed();
    const int skipped = s.skipped();
    const int unchanged = s.unchanged();
    const size_t rendered = s.frames.size() - size_t(failed) - size_t(skipped);
    if (jsonProgress) {
        json j{{"event", "summary"}, {"frames", rendered}, {"failed", failed}, {"skipped", skipped}, {"unchanged", unchanged}, {"total", s.total},
               {"seconds", s.seconds}, {"cache_hits", s.cacheHits}, {"cache_misses", s.cacheMisses}, {"cache_peak_bytes", s.cachePeakBytes},
               {"cache_budget_bytes", s.cacheBudgetBytes}, {"peak_rss_bytes", peakRssBytes()},
               {"most_frames_in_flight", s.mostFramesInFlight}};
        j["interrupted"] = s.interruptedBy ? json(signalName(s.interruptedBy)) : json(nullptr);
        j["node_seconds"] = s.nodeSeconds;
        j["write_seconds"] = s.writeSeconds;
        std::cout << j.dump() << std::endl;
    } else {
        std::cout << "rendered " << rendered << " frames in " << formatSeconds(s.seconds) << " (" << std::fixed << std::setprecision(2)
                  << (s.seconds > 0 ? double(rendered) / s.seconds : 0.0) << " fps), " << failed << " failed"
                  << (skipped - unchanged ? ", " + std::to_string(skipped - unchanged) + " skipped (files exist)" : "")
                  << (unchanged ? ", " + std::to_string(unchanged) + " unchanged (skipped)" : "") << "; cache " << s.cacheHits << " hits, "
                  << s.cacheMisses << " misses, peak " << (s.cachePeakBytes >> 20) << " MiB" << std::endl;
    }
    if (s.interruptedBy) {
        std::cerr << "kage render: interrupted by " << signalName(s.interruptedBy) << " after " << s.frames.size() << " of " << s.total
                  << " frames; every file written is complete; run again with --skip-existing to render the rest\n";
        return 128 + s.interruptedBy;
    }
    return failed ? 1 : 0;
}

} // namespace

int main(int argc, char** argv)
{
    CLI::App app{"kage: a node-graph compositor with shadows for 2D animation"};
    app.require_subcommand(1);
    app.set_help_all_flag("--help-all", "help for every command");

    RenderOptions ro;
    int threads = 0;
    double cacheMb = double(Cache::defaultBudget >> 20);
    bool jsonProgress = false;
    auto* render = app.add_subcommand("render", "render a saved graph over frames: every Write node, every frame");
    render->add_option("graph", ro.graphPath, "the graph file (.kage)")->required();
    render->add_option("--frames", ro.frames, "frames: 1-48, 1-100x2, lists joined by commas (default: the graph's, else what its Write nodes have frames for)");
    render->add_option("--set", ro.sets, "NODE.PARAM=VALUE, e.g. shadow.light_azimuth=40 (repeatable)");
    render->add_option("--threads", threads, "threads, 0 for every core")->check(CLI::NonNegativeNumber);
    // Checked after parsing (checkCacheMb): CLI11's range checks let NaN through.
    render->add_option("--cache-mb", cacheMb, "cache budget in MiB, 1 to " + std::to_string(maxCacheMb));
    render->add_option("--output-dir", ro.outputDir, "folder for relative output files (created if missing)");
    render->add_flag("--json", jsonProgress, "machine-readable progress: one JSON object a line");
    render->add_flag("--skip-bad-frames", ro.skipBadFrames, "render on past failed frames; still exits 1");
    render->add_flag("--skip-existing,--resume", ro.skipExisting, "skip frames whose every output file exists: resumes an interrupted render");
    render->add_flag("--incremental", ro.incremental,
                     "skip frames whose files the render manifest (.kage-manifest.json beside them) lists with the frame's current graph hash and size");
    render->add_option("--proxy", ro.proxy, "render at 1/2 or 1/4 resolution (2 or 4): images and every length in pixels scaled, as a proxy")
        ->check(CLI::IsMember({1, 2, 4}));
    render->add_flag("--overlap-encode,!--no-overlap-encode", ro.overlapEncode,
                     "work on several frames at once: a frame evaluates and encodes beside the frames before it, whose files go into place "
                     "first (the default; off with --threads 1: one frame after another)");
    render->add_option("--frames-in-flight", ro.framesInFlight,
                       "how many frames at most are worked on at once (default 2), within the cache budget; the files are the same with any")
        ->check(CLI::Range(1, maxFramesInFlight));
    render->add_flag("--plan-cache,!--no-plan-cache", ro.planCache,
                     "drop each cached result once no later frame needs it, planned from every frame's hashes (the default); "
                     "off: keep results until the cache budget is full");

    std::string path;
    auto* validate = app.add_subcommand("validate", "load and check a graph; exits 0 when it is sound");
    validate->add_option("graph", path, "the graph file")->required();
    auto* info = app.add_subcommand("info", "list a graph's nodes, links and the parameters --set reaches");
    info->add_option("graph", path, "the graph file")->required();
    std::string type;
    bool markdown = false;
    auto* nodes = app.add_subcommand("nodes", "list the node types, their ports, parameters and docs");
    nodes->add_option("type", type, "one node type");
    nodes->add_flag("--markdown", markdown, "as Markdown (docs/nodes.md)");

    FarmSubmitOptions fo;
    std::string job;
    bool farmJson = false, farmDryRun = false;
    auto* farm = app.add_subcommand("farm", "render on a Slurm cluster: submit a shot as a job array, see its status, resume or cancel it");
    farm->require_subcommand(1);
    auto* submit = farm->add_subcommand("submit", "freeze the graph into a job folder beside the outputs and submit it as a Slurm job array and a check");
    submit->add_option("graph", fo.render.graphPath, "the graph file (.kage)")->required();
    submit->add_option("--frames", fo.render.frames, "frames, as kage render takes them (default: the graph's)");
    submit->add_option("--set", fo.render.sets, "NODE.PARAM=VALUE (repeatable), frozen into the job");
    submit->add_option("--output-dir", fo.render.outputDir, "folder for relative output files, on storage every farm node mounts; the job folder goes in it (default: the current folder)");
    auto* chunkOption = submit->add_option("--chunk", fo.chunk, "frames a task renders (default " + std::to_string(farmDefaultChunk) + ")");
    auto* tasksOption = submit->add_option("--tasks", fo.tasks, "tasks to split the frames into, instead of --chunk");
    chunkOption->excludes(tasksOption);
    auto* maxRunningOption = submit->add_option("--max-running", fo.maxRunning, "at most K tasks at once");
    submit->add_option("--partition", fo.partition, "the Slurm partition (default: the cluster's)");
    submit->add_option("--sbatch-arg", fo.sbatchArgs, "an argument for sbatch, e.g. --sbatch-arg=--cpus-per-task=4 (repeatable)")->allow_extra_args(false);
    submit->add_flag("--incremental", fo.render.incremental, "submit only the frames the render manifest does not list as unchanged, and render them with --incremental");
    submit->add_flag("--dry-run", fo.dryRun, "write the job folder and print the sbatch commands without submitting");
    auto* status = farm->add_subcommand("status", "frames done, failed and missing, each task's state and log, time left");
    status->add_option("job", job, "the job folder submit printed")->required();
    status->add_flag("--json", farmJson, "as one JSON object");
    auto* resume = farm->add_subcommand("resume", "resubmit only the tasks with missing or failed frames, then the check again");
    resume->add_option("job", job, "the job folder")->required();
    resume->add_flag("--dry-run", farmDryRun, "print the sbatch commands without submitting");
    auto* cancel = farm->add_subcommand("cancel", "cancel the job's Slurm jobs (finished frames stay)");
    cancel->add_option("job", job, "the job folder")->required();
    auto* check = farm->add_subcommand("check", "the check job's work: every frame's files exist and decode; writes report.json and report.txt");
    check->add_option("job", job, "the job folder")->required();

    const std::string first = argc > 1 ? argv[1] : "";
    if (!first.empty() && first[0] != '-' && first != "render" && first != "validate" && first != "info" && first != "nodes" && first != "farm") {
        std::cerr << "kage: unknown command '" << first << "' (render, validate, info, nodes, farm; kage --help)\n";
        return 2;
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return 2;
    }

    try {
        // Before any command: a plugin's types are then everywhere a built-in's are (the listing,
        // graph files, --set).
        loadPluginsFromEnvironment();
        if (*render) {
            // An empty --frames is a mistake, not "the graph's frames" (which is no --frames).
            if (render->count("--frames") > 0 && ro.frames.empty()) throw Error("--frames '': the frame list is empty");
            if (!(cacheMb >= 1 && cacheMb <= double(maxCacheMb)))
                throw Error("--cache-mb " + render->get_option("--cache-mb")->as<std::string>() + ": the cache budget is a number of MiB from 1 to " +
                            std::to_string(maxCacheMb));
            if (threads > maxThreads)
                throw Error("--threads " + std::to_string(threads) + ": at most " + std::to_string(maxThreads) + " (0 for every core)");
            ro.cacheBytes = size_t(cacheMb * 1024 * 1024);
            return cmdRender(ro, threads, jsonProgress);
        }
        if (*submit) {
            if (submit->count("--frames") > 0 && fo.render.frames.empty()) throw Error("--frames '': the frame list is empty");
            if (chunkOption->count() > 0 && fo.chunk < 1) throw Error("--chunk " + std::to_string(fo.chunk) + ": a task renders at least one frame");
            if (tasksOption->count() > 0 && fo.tasks < 1) throw Error("--tasks " + std::to_string(fo.tasks) + ": at least one task");
            if (maxRunningOption->count() > 0 && fo.maxRunning < 1) throw Error("--max-running " + std::to_string(fo.maxRunning) + ": at least one task at once");
            return farmSubmit(fo, std::cout);
        }
        if (*status) return farmStatus(job, farmJson, std::cout);
        if (*resume) return farmResume(job, farmDryRun, std::cout);
        if (*cancel) return farmCancel(job, std::cout);
        if (*check) return farmCheck(job, std::cout);
        if (*validate) return cmdValidate(path);
        if (*info) return cmdInfo(path);
        if (*nodes) return cmdNodes(type, markdown);
    } catch (const Error& e) {
        std::cerr << "kage: " << e.what() << "\n";
        return 2;
    } catch (const std::bad_alloc&) {
        // Outside a node's compute (which names the node, graph/evaluator.cpp): loading, checking
        // or planning the graph.
        std::cerr << "kage: out of memory while " << (*render ? "loading and planning " + ro.graphPath : "loading and checking " + path) << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "kage: unexpected error: " << e.what() << "\n";
        return 2;
    }
    return 2;
}
