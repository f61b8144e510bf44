#include "apps/kage/farm.h"

#include "apps/kage/freeze.h"
#include "apps/kage/manifest.h"
#include "apps/kage/slurm.h"
#include "core/error.h"
#include "core/files.h"
#include "core/hash.h"
#include "graph/format.h"
#include "graph/frames.h"
#include "graph/registry.h"

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include <sys/stat.h>
#include <unistd.h>

namespace kage {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// The job folder's format: a kage that finds a larger number refuses the folder.
constexpr int jobVersion = 1;
// Slurm's own default, for a dry run that does not ask the cluster.
constexpr int defaultMaxArraySize = 1001;
const char* const taskMarker = "== kage farm: task ";

std::string utcNow(const char* format = "%Y-%m-%dT%H:%M:%SZ")
{
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, format, &tm);
    return buf;
}


// "1-8,10,12-13": the frames as --frames reads them, runs of consecutive frames as ranges.
std::string framesText(const std::vector<int>& frames)
{
    std::string out;
    for (size_t i = 0; i < frames.size();) {
        size_t j = i;
        while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
        if (!out.empty()) out += ",";
        out += std::to_string(frames[i]);
        if (j > i) out += "-" + std::to_string(frames[j]);
        i = j + 1;
    }
    return out;
}

// ---- The job folder ---------------------------------------------------------------------------

struct Job {
    fs::path dir;
    json doc;  // job.json

    std::string name() const { return doc["job"].get<std::string>(); }
    size_t chunks() const { return doc["chunks"].size(); }
    std::vector<int> chunk(size_t task) const { return doc["chunks"][task - 1].get<std::vector<int>>(); }
    std::vector<std::string> files(int frame) const { return doc["files"][std::to_string(frame)].get<std::vector<std::string>>(); }
    fs::path log(size_t task) const { return dir / "logs" / ("task-" + std::to_string(task) + ".log"); }

    void save() const
    {
        const std::string path = (dir / "job.json").string();
        TempFile tmp(path, "writing the farm job");
        const std::string text = doc.dump(1) + "\n";
        if (::write(tmp.fd(), text.data(), text.size()) != ssize_t(text.size())) throw Error(path + ": cannot write the farm job: " + std::strerror(errno));
        tmp.commit();
    }
};

Job openJob(const std::string& folder)
{
    Job job;
    job.dir = fs::absolute(folder).lexically_normal();
    const std::string path = (job.dir / "job.json").string();
    std::error_code ec;
    if (!fs::is_directory(job.dir, ec)) throw Error(folder + ": no such job folder (kage farm submit prints it: DIR/.kage-farm/<job>)");
    checkInputFile(path, "cannot read the farm job (is " + folder + " a job folder of kage farm submit?)");
    std::ifstream in(path, std::ios::binary);
    try {
        job.doc = json::parse(in);
    } catch (const json::exception& e) {
        throw Error(path + ": the farm job is not JSON: " + e.what());
    }
    if (!job.doc.is_object() || !job.doc.contains("kage_farm") || !job.doc["kage_farm"].is_number_integer())
        throw Error(path + ": not a kage farm job (no \"kage_farm\" version)");
    const int v = job.doc["kage_farm"].get<int>();
    if (v > jobVersion)
        throw Error(path + ": a farm job of version " + std::to_string(v) + ", from a newer kage (this one reads version " + std::to_string(jobVersion) +
                    "): run the kage that submitted it");
    for (const char* key : {"job", "chunks", "files", "submissions", "output_dir"})
        if (!job.doc.contains(key)) throw Error(path + ": the farm job has no \"" + std::string(key) + "\"");
    return job;
}


// A fingerprint of a file's bytes (as Read's hash takes it), for job.json: what the job read.
std::string fingerprint(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) return "";
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    return Hasher().append(bytes).finish().hex();
}

// A file's modification time in nanoseconds, or 0: what tells status which inputs to
// fingerprint again.
long long modified(const std::string& path)
{
    std::error_code ec;
    const auto t = fs::last_write_time(path, ec);
    return ec ? 0 : (long long)std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

// The job's Read files whose bytes are no longer those it recorded at submission (or that are
// gone): frames rendered since read the new ones. Only the files whose size or time changed are
// read again.
std::vector<std::string> changedInputs(const json& inputs)
{
    std::vector<std::string> changed;
    for (const json& in : inputs) {
        const std::string file = in.value("file", "");
        std::error_code ec;
        const uintmax_t size = fs::file_size(file, ec);
        if (ec) {
            changed.push_back(file);
            continue;
        }
        if (size == in.value("size", uintmax_t(0)) && modified(file) == in.value("mtime_ns", 0ll)) continue;
        if (fingerprint(file) != in.value("fingerprint", "")) changed.push_back(file);
    }
    return changed;
}

std::string kageBinary()
{
    std::error_code ec;
    const fs::path p = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw Error("cannot find the kage binary (/proc/self/exe): " + ec.message());
    return p.string();
}

// The folder the outputs go to must take a file: checked from here before anything is submitted
// (a farm node that mounts it otherwise fails its task, and the check reports the frames).
void checkWritable(const fs::path& dir)
{
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) throw Error("--output-dir " + dir.string() + ": cannot create the folder" + (ec ? ": " + ec.message() : ""));
    try {
        TempFile probe((dir / "kage-farm-probe").string(), "checking that the output folder takes files");
    } catch (const Error& e) {
        throw Error("--output-dir " + dir.string() + ": the farm cannot write there: " + e.what());
    }
}

void writeText(const fs::path& path, const std::string& text, bool executable)
{
    TempFile tmp(path.string(), "writing the farm job");
    if (::write(tmp.fd(), text.data(), text.size()) != ssize_t(text.size())) throw Error(path.string() + ": cannot write: " + std::strerror(errno));
    if (executable) ::fchmod(tmp.fd(), 0755);
    tmp.commit();
}

std::string renderScript(const Job& job)
{
    const json& d = job.doc;
    std::ostringstream s;
    s << "#!/bin/sh\n"
      << "# kage farm job " << job.name() << ", written by `kage farm submit` on " << d["created"].get<std::string>() << ".\n"
      << "# Slurm array task N renders chunk N of the shot's frames (the list below) with kage render\n"
      << "# on the graph frozen at submission (" << (job.dir / "graph.kage").string() << "),\n"
      << (d["incremental"].get<bool>() ? "# skipping every frame the render manifest says is unchanged (--incremental),\n"
                                       : "# skipping the frames whose files exist already (--skip-existing),\n")
      << "# so `kage farm resume` renders only what is missing. The task exits with kage render's own\n"
      << "# code (exec): 0 done, 1 a frame failed, 2 a graph or usage error, 128 + N killed by signal N.\n"
      << "#SBATCH --job-name=kage-" << job.name() << "\n"
      << "#SBATCH --output=" << (job.dir / "logs" / "task-%a.log").string() << "\n"
      << "#SBATCH --open-mode=append\n"
      << "#SBATCH --array=1-" << job.chunks() << (d["max_running"].get<int>() > 0 ? "%" + std::to_string(d["max_running"].get<int>()) : "") << "\n"
      << "\ncase \"$SLURM_ARRAY_TASK_ID\" in\n";
    for (size_t t = 1; t <= job.chunks(); ++t) s << t << ") frames=" << framesText(job.chunk(t)) << " ;;\n";
    s << "*) echo \"kage farm: job " << job.name() << " has no chunk $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n"
      << "echo \"" << taskMarker << "$SLURM_ARRAY_TASK_ID (Slurm job ${SLURM_ARRAY_JOB_ID}_$SLURM_ARRAY_TASK_ID), frames $frames, on $(hostname), "
      << "$(date -u +%Y-%m-%dT%H:%M:%SZ)\"\n"
      // One thread a CPU Slurm gave the task (one unless --sbatch-arg=--cpus-per-task=N).
      << "exec " << shellQuote(d["kage"].get<std::string>()) << " render " << shellQuote((job.dir / "graph.kage").string())
      << " --frames \"$frames\" " << (d["incremental"].get<bool>() ? "--incremental" : "--skip-existing") << " --threads \"${SLURM_CPUS_PER_TASK:-1}\""
      << " --output-dir " << shellQuote(d["output_dir"].get<std::string>());
    for (const std::string& set : d["sets"].get<std::vector<std::string>>()) s << " \\\n    --set " << shellQuote(set);
    s << "\n";
    return s.str();
}

std::string checkScript(const Job& job)
{
    std::ostringstream s;
    s << "#!/bin/sh\n"
      << "# The check of kage farm job " << job.name() << ": runs after the array whatever its outcome\n"
      << "# (afterany), verifies that every frame's files exist and decode, and writes report.json and\n"
      << "# report.txt into the job folder. Exits 1 when a frame is missing or bad.\n"
      << "#SBATCH --job-name=kage-check-" << job.name() << "\n"
      << "#SBATCH --output=" << (job.dir / "logs" / "check.log").string() << "\n"
      << "#SBATCH --open-mode=append\n"
      << "exec " << shellQuote(job.doc["kage"].get<std::string>()) << " farm check " << shellQuote(job.dir.string()) << "\n";
    return s.str();
}

std::vector<std::string> sbatchCommon(const Job& job)
{
    std::vector<std::string> argv{"sbatch", "--parsable"};
    if (!job.doc["partition"].get<std::string>().empty()) argv.push_back("--partition=" + job.doc["partition"].get<std::string>());
    for (const std::string& a : job.doc["sbatch_args"].get<std::vector<std::string>>()) argv.push_back(a);
    return argv;
}

std::string commandText(const std::vector<std::string>& argv)
{
    std::string s;
    for (const std::string& a : argv) s += (s.empty() ? "" : " ") + shellQuote(a);
    return s;
}

// Submits the array (only `tasks` of it) and the check after it; the check's failure to submit
// cancels the array, so nothing is left half-submitted. Records the submission in job.json.
void submitArray(Job& job, const std::vector<size_t>& tasks, bool dryRun, std::ostream& out)
{
    std::vector<int> ids(tasks.begin(), tasks.end());
    std::vector<std::string> array = sbatchCommon(job);
    const int k = job.doc["max_running"].get<int>();
    array.push_back("--array=" + framesText(ids) + (k > 0 ? "%" + std::to_string(k) : ""));
    array.push_back((job.dir / "render.sbatch").string());
    std::vector<std::string> check = sbatchCommon(job);
    check.push_back("--dependency=afterany:ARRAY_JOB_ID");
    check.push_back((job.dir / "check.sbatch").string());
    if (dryRun) {
        out << "dry run: nothing submitted; the commands, in order (ARRAY_JOB_ID is the first one's job id):\n"
            << "  " << commandText(array) << "\n  " << commandText(check) << "\n";
        return;
    }
    const std::string arrayId = slurm::parsableId(slurm::runOk(array, "submitting the array"));
    check[check.size() - 2] = "--dependency=afterany:" + arrayId;
    std::string checkId;
    try {
        checkId = slurm::parsableId(slurm::runOk(check, "submitting the check job"));
    } catch (const Error&) {
        slurm::run({"scancel", arrayId});
        throw;
    }
    job.doc["submissions"].push_back({{"array_job", arrayId}, {"check_job", checkId}, {"tasks", framesText(ids)}, {"at", utcNow()}});
    job.save();
    out << "submitted: array job " << arrayId << " (tasks " << framesText(ids) << "), check job " << checkId << " after it\n";
}


} // namespace

int farmSubmit(const FarmSubmitOptions& options, std::ostream& out)
{
    RenderOptions ro = options.render;
    if (ro.outputDir.empty()) ro.outputDir = ".";
    ro.outputDir = fs::absolute(ro.outputDir).lexically_normal().string();
    if (ro.outputDir.size() > 1 && ro.outputDir.back() == '/') ro.outputDir.pop_back();
    ro.graphPath = fs::absolute(ro.graphPath).lexically_normal().string();

    // Everything that can be refused is refused before the job folder is written.
    checkWritable(ro.outputDir);
    const std::vector<PlannedFrame> plan = planRender(ro);
    if (!options.dryRun) slurm::requireTools();
    int maxArraySize = defaultMaxArraySize;
    if (!options.dryRun) {
        const auto config = slurm::config();
        if (auto it = config.find("MaxArraySize"); it != config.end()) maxArraySize = std::max(2, std::atoi(it->second.c_str()));
        if (!options.partition.empty()) slurm::checkPartition(options.partition);
    }

    std::vector<int> frames;
    json files = json::object(), hashes = json::object();
    std::set<std::string> inputs;
    size_t unchanged = 0;
    Manifest manifest(false);
    for (const PlannedFrame& p : plan) {
        std::vector<std::string> names;
        for (const auto& [file, hash] : p.outputs) names.push_back(fs::absolute(file).lexically_normal().string());
        inputs.insert(p.inputs.begin(), p.inputs.end());
        if (ro.incremental && p.error.empty() && !p.outputs.empty() &&
            std::all_of(p.outputs.begin(), p.outputs.end(), [&](const auto& o) { return manifest.current(o.first, o.second); })) {
            ++unchanged;
            continue;
        }
        frames.push_back(p.frame);
        files[std::to_string(p.frame)] = names;
        std::vector<std::string> hex;
        for (const auto& [file, hash] : p.outputs) hex.push_back(hash.hex());
        hashes[std::to_string(p.frame)] = hex;
    }
    if (frames.empty()) {
        out << "nothing to render: all " << plan.size() << " frames are unchanged since their files were rendered (--incremental)\n";
        return 0;
    }

    // Contiguous chunks, so that a drawing held over frames is read once per chunk; never more
    // tasks than the cluster's MaxArraySize allows (task ids 1 .. MaxArraySize - 1).
    const size_t n = frames.size();
    size_t chunk = options.chunk > 0 ? size_t(options.chunk) : options.tasks > 0 ? (n + size_t(options.tasks) - 1) / size_t(options.tasks) : farmDefaultChunk;
    const size_t maxTasks = size_t(maxArraySize - 1);
    std::string grown;
    if ((n + chunk - 1) / chunk > maxTasks) {
        const size_t asked = (n + chunk - 1) / chunk;
        chunk = (n + maxTasks - 1) / maxTasks;
        grown = " (" + std::to_string(asked) + " tasks would pass the cluster's MaxArraySize of " + std::to_string(maxArraySize) + ")";
    }
    json chunks = json::array();
    for (size_t i = 0; i < n; i += chunk) chunks.push_back(std::vector<int>(frames.begin() + long(i), frames.begin() + long(std::min(n, i + chunk))));

    Job job;
    const fs::path farm = fs::path(ro.outputDir) / ".kage-farm";
    const std::string base = fs::path(ro.graphPath).stem().string() + "-" + utcNow("%Y%m%d-%H%M%S");
    std::string name = base;
    for (int k = 2; fs::exists(farm / name); ++k) name = base + "-" + std::to_string(k);
    job.dir = farm / name;
    json fingerprints = json::array();
    for (const std::string& in : inputs) {
        std::error_code ec;
        const uintmax_t size = fs::file_size(in, ec);
        fingerprints.push_back({{"file", fs::absolute(in).lexically_normal().string()}, {"size", ec ? 0 : size}, {"mtime_ns", modified(in)},
                                {"fingerprint", fingerprint(in)}});
    }
    job.doc = {{"kage_farm", jobVersion}, {"job", name}, {"created", utcNow()}, {"graph", ro.graphPath}, {"frozen", "graph.kage"},
               {"sets", ro.sets}, {"output_dir", ro.outputDir}, {"incremental", ro.incremental}, {"kage", kageBinary()},
               {"frames", framesText(frames)}, {"chunk", chunk}, {"chunks", chunks}, {"files", files}, {"hashes", hashes}, {"inputs", fingerprints},
               {"partition", options.partition}, {"sbatch_args", options.sbatchArgs}, {"max_running", options.maxRunning},
               {"submissions", json::array()}};

    try {
        fs::create_directories(job.dir / "logs");
        const Registry& registry = Registry::global();
        LoadOptions load;
        load.plugins = &Registry::global();
        Graph graph = loadGraph(ro.graphPath, registry, load);
        freezeGraph(graph, registry, (job.dir / "groups").string());
        writeGraph(graph, registry, (job.dir / "graph.kage").string());
        writeText(job.dir / "render.sbatch", renderScript(job), true);
        writeText(job.dir / "check.sbatch", checkScript(job), true);
        job.save();
        out << "job " << job.dir.string() << "\n  " << n << " frames (" << framesText(frames) << ") in " << chunks.size() << " tasks of up to " << chunk
            << " frames" << grown << (unchanged ? "; " + std::to_string(unchanged) + " frames unchanged since their last render, not submitted" : "")
            << "\n  scripts: " << (job.dir / "render.sbatch").string() << ", " << (job.dir / "check.sbatch").string() << "\n";
        std::vector<size_t> all;
        for (size_t t = 1; t <= chunks.size(); ++t) all.push_back(t);
        submitArray(job, all, options.dryRun, out);
    } catch (...) {
        // Nothing half-way: a job that was not submitted leaves no folder (a dry run keeps its).
        if (!options.dryRun) {
            std::error_code ec;
            fs::remove_all(job.dir, ec);
        }
        throw;
    }
    return 0;
}

namespace {

// ---- Status -----------------------------------------------------------------------------------

struct TaskReport {
    size_t task = 0;
    std::vector<int> frames, done, failed, missing;
    std::string state;     // Slurm's, or "" when Slurm does not know it (any more)
    std::string exitCode;  // Slurm's "1:0"
    std::string logLine;   // the log's failure line, else its last
    std::vector<double> frameSeconds;
};

struct JobReport {
    std::vector<TaskReport> tasks;
    std::string check;  // the check job's state or its report's summary
    json report;        // report.json, if the check wrote one
    std::vector<std::string> inputsChanged;  // since submission
    double secondsLeft = -1;  // unknown, or nothing runs
    bool active = false;      // a task is pending or running
};

// Whether the frame is rendered: each of its files exists. In an incremental job the frame's old
// files are there before it renders again, so there each file must be the one the job makes:
// listed in the render manifest with the hash the frame had at submission (written every 2 s
// while a task renders and at its end).
bool frameDone(const Job& job, int frame, Manifest& manifest)
{
    if (job.doc.value("incremental", false) && job.doc.contains("hashes")) {
        const std::vector<std::string> files = job.files(frame);
        const std::vector<std::string> hashes = job.doc["hashes"][std::to_string(frame)].get<std::vector<std::string>>();
        if (files.size() != hashes.size() || files.empty()) return false;
        for (size_t i = 0; i < files.size(); ++i)
            if (!manifest.current(files[i], hashes[i])) return false;
        return true;
    }
    for (const std::string& f : job.files(frame)) {
        std::error_code ec;
        if (!fs::is_regular_file(f, ec) || fs::file_size(f, ec) == 0) return false;
    }
    return true;
}

// The lines of a task's log since its last start (the log is appended to by each run).
std::vector<std::string> lastRun(const fs::path& log)
{
    std::ifstream in(log);
    std::vector<std::string> lines;
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind(taskMarker, 0) == 0) lines.clear();
        lines.push_back(line);
    }
    return lines;
}

JobReport inspect(const Job& job)
{
    JobReport r;
    std::map<int, slurm::TaskState> slurmState;
    std::string checkJob;
    for (const json& s : job.doc["submissions"]) {
        const auto tasks = slurm::arrayTasks(s["array_job"].get<std::string>());
        for (int t : parseFrames(s["tasks"].get<std::string>())) slurmState[t] = tasks.count(t) ? tasks.at(t) : slurm::TaskState{};
        checkJob = s["check_job"].get<std::string>();
    }
    // Time left, from the latest submission's own pace: its frames done so far over the time
    // since it was submitted (Slurm's scheduling and each task's start-up included).
    std::set<int> latest;
    double since = 0;
    if (!job.doc["submissions"].empty()) {
        const json& last = job.doc["submissions"].back();
        for (int t : parseFrames(last["tasks"].get<std::string>())) latest.insert(t);
        std::tm tm{};
        if (strptime(last["at"].get<std::string>().c_str(), "%Y-%m-%dT%H:%M:%SZ", &tm)) since = std::difftime(std::time(nullptr), timegm(&tm));
    }
    size_t doneLatest = 0, left = 0;
    bool active = false;
    Manifest manifest(false);
    for (size_t t = 1; t <= job.chunks(); ++t) {
        TaskReport tr;
        tr.task = t;
        tr.frames = job.chunk(t);
        if (auto it = slurmState.find(int(t)); it != slurmState.end()) {
            tr.state = it->second.state;
            tr.exitCode = it->second.exitCode;
        }
        std::set<int> failedInLog;
        for (const std::string& line : lastRun(job.log(t))) {
            int f = 0;
            double s = 0;
            if (std::sscanf(line.c_str(), "kage render: frame %d failed", &f) == 1) {
                failedInLog.insert(f);
                tr.logLine = line;
            } else if (std::sscanf(line.c_str(), "frame %d done in %lf", &f, &s) == 2) {
                tr.frameSeconds.push_back(s);
            } else if (line.rfind("kage: ", 0) == 0 && tr.logLine.empty()) {
                tr.logLine = line;  // a graph or usage error: the whole task failed
            }
        }
        if (tr.logLine.empty()) {
            const auto lines = lastRun(job.log(t));
            if (!lines.empty() && tr.state != "RUNNING") tr.logLine = lines.back();
        }
        for (int f : tr.frames) {
            if (frameDone(job, f, manifest)) tr.done.push_back(f);
            else if (failedInLog.count(f)) tr.failed.push_back(f);
            else tr.missing.push_back(f);
        }
        active = active || tr.state == "RUNNING" || tr.state == "PENDING" || tr.state == "CONFIGURING";
        if (latest.count(int(t))) doneLatest += tr.frameSeconds.size();
        left += tr.missing.size();
        r.tasks.push_back(std::move(tr));
    }
    r.active = active;
    if (active && doneLatest > 0 && since > 0) r.secondsLeft = double(left) * since / double(doneLatest);
    std::ifstream rep(job.dir / "report.json");
    if (rep) r.report = json::parse(rep, nullptr, false);
    r.inputsChanged = changedInputs(job.doc.value("inputs", json::array()));
    if (!checkJob.empty()) r.check = slurm::jobState(checkJob);
    return r;
}

std::vector<int> gather(const JobReport& r, std::vector<int> TaskReport::*which)
{
    std::vector<int> out;
    for (const TaskReport& t : r.tasks) out.insert(out.end(), (t.*which).begin(), (t.*which).end());
    std::sort(out.begin(), out.end());
    return out;
}

} // namespace

int farmStatus(const std::string& folder, bool asJson, std::ostream& out)
{
    const Job job = openJob(folder);
    const JobReport r = inspect(job);
    const std::vector<int> done = gather(r, &TaskReport::done), failed = gather(r, &TaskReport::failed), missing = gather(r, &TaskReport::missing);
    if (asJson) {
        json tasks = json::array();
        for (const TaskReport& t : r.tasks)
            tasks.push_back({{"task", t.task}, {"frames", framesText(t.frames)}, {"state", t.state.empty() ? json(nullptr) : json(t.state)},
                             {"exit_code", t.exitCode.empty() ? json(nullptr) : json(t.exitCode)}, {"done", t.done}, {"failed", t.failed},
                             {"missing", t.missing}, {"log", t.logLine}, {"log_file", job.log(t.task).string()}});
        json j{{"job", job.name()}, {"folder", job.dir.string()}, {"frames", done.size() + failed.size() + missing.size()}, {"done", done},
               {"failed", failed}, {"missing", missing}, {"tasks", tasks}, {"check", r.check.empty() ? json(nullptr) : json(r.check)},
               {"report", r.report.is_discarded() ? json(nullptr) : r.report},
               {"running", r.active}, {"inputs_changed", r.inputsChanged}, {"seconds_left", r.secondsLeft < 0 ? json(nullptr) : json(r.secondsLeft)}};
        out << j.dump() << "\n";
        return 0;
    }
    out << "job " << job.name() << " (" << job.dir.string() << ")\n"
        << "  frames: " << done.size() << " done, " << failed.size() << " failed" << (failed.empty() ? "" : " (" + framesText(failed) + ")") << ", "
        << missing.size() << " missing" << (missing.empty() ? "" : " (" + framesText(missing) + ")") << "\n";
    // Every task of a small job; of a large one (a thousand tasks) those with frames not done.
    constexpr size_t listEvery = 20;
    size_t finished = 0;
    for (const TaskReport& t : r.tasks) {
        if (r.tasks.size() > listEvery && t.done.size() == t.frames.size()) {
            ++finished;
            continue;
        }
        out << "  task " << t.task << " (frames " << framesText(t.frames) << "): " << (t.state.empty() ? "not known to Slurm" : t.state)
            << (t.exitCode.empty() || t.exitCode == "0:0" ? "" : ", exit " + t.exitCode) << ", " << t.done.size() << "/" << t.frames.size() << " done";
        if (!t.failed.empty() || (!t.missing.empty() && !t.logLine.empty() && t.state != "RUNNING" && t.state != "PENDING"))
            out << "; log " << job.log(t.task).string() << ": " << t.logLine;
        out << "\n";
    }
    if (finished) out << "  " << finished << " of " << r.tasks.size() << " tasks have every frame done (--json lists them all)\n";
    if (!r.inputsChanged.empty()) {
        out << "  inputs: " << r.inputsChanged.size() << " of the " << job.doc["inputs"].size()
            << " files the job reads changed since it was submitted (frames rendered since read the new ones):";
        for (size_t i = 0; i < r.inputsChanged.size() && i < 5; ++i) out << " " << r.inputsChanged[i];
        out << (r.inputsChanged.size() > 5 ? " ...\n" : "\n");
    }
    if (!r.check.empty()) out << "  check: " << r.check << "\n";
    if (!r.report.is_discarded() && r.report.is_object())
        out << "  check report: " << r.report.value("ok", 0) << " of " << r.report.value("frames", 0) << " frames decode"
            << (r.report.value("bad", json::array()).empty() ? "" : ", bad: " + r.report["bad_frames"].get<std::string>()) << " ("
            << (job.dir / "report.txt").string() << ")\n";
    if (r.secondsLeft >= 0) out << "  time left: about " << std::fixed << std::setprecision(0) << std::ceil(r.secondsLeft) << " s\n";
    if (!r.active && (!failed.empty() || !missing.empty())) out << "  kage farm resume " << job.dir.string() << " renders the " << failed.size() + missing.size() << " frames not done\n";
    return 0;
}

int farmResume(const std::string& folder, bool dryRun, std::ostream& out)
{
    if (!dryRun) slurm::requireTools();
    Job job = openJob(folder);
    const JobReport r = inspect(job);
    std::vector<size_t> tasks;
    std::vector<int> frames;
    for (const TaskReport& t : r.tasks) {
        if (t.failed.empty() && t.missing.empty()) continue;
        if (t.state == "PENDING" || t.state == "RUNNING" || t.state == "CONFIGURING" || t.state == "COMPLETING" || t.state == "REQUEUED")
            throw Error("task " + std::to_string(t.task) + " of job " + job.name() + " is still " + t.state +
                        ": wait for it, or kage farm cancel the job first; nothing resubmitted");
        tasks.push_back(t.task);
        frames.insert(frames.end(), t.failed.begin(), t.failed.end());
        frames.insert(frames.end(), t.missing.begin(), t.missing.end());
    }
    if (tasks.empty()) {
        out << "job " << job.name() << ": every frame is done; nothing to resubmit\n";
        return 0;
    }
    std::sort(frames.begin(), frames.end());
    std::vector<int> ids(tasks.begin(), tasks.end());
    out << "job " << job.name() << ": resubmitting tasks " << framesText(ids) << " for " << frames.size() << " frames missing or failed ("
        << framesText(frames) << "); their finished frames are skipped\n";
    // A fresh check: the last one's report is about the frames before this run.
    if (!dryRun) {
        std::error_code ec;
        fs::remove(job.dir / "report.json", ec);
        fs::remove(job.dir / "report.txt", ec);
    }
    submitArray(job, tasks, dryRun, out);
    return 0;
}

int farmCancel(const std::string& folder, std::ostream& out)
{
    slurm::requireTools();
    const Job job = openJob(folder);
    std::vector<std::string> argv{"scancel"};
    for (const json& s : job.doc["submissions"]) {
        argv.push_back(s["array_job"].get<std::string>());
        argv.push_back(s["check_job"].get<std::string>());
    }
    if (argv.size() == 1) {
        out << "job " << job.name() << " was never submitted: nothing to cancel\n";
        return 0;
    }
    slurm::runOk(argv, "cancelling job " + job.name());
    out << "job " << job.name() << ": cancelled Slurm jobs";
    for (size_t i = 1; i < argv.size(); ++i) out << " " << argv[i];
    out << " (finished frames stay; kage farm resume renders the rest)\n";
    return 0;
}

namespace {

// Every subimage of the file decodes to its last pixel.
std::string decodeProblem(const std::string& path)
{
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return "missing";
    auto in = OIIO::ImageInput::open(path);
    if (!in) return "cannot be opened: " + OIIO::geterror();
    for (int s = 0; in->seek_subimage(s, 0); ++s) {
        const OIIO::ImageSpec& spec = in->spec();
        std::vector<float> px(size_t(spec.image_pixels()) * size_t(spec.nchannels));
        if (!in->read_image(s, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data())) return "does not decode: " + in->geterror();
    }
    return "";
}

} // namespace

int farmCheck(const std::string& folder, std::ostream& out)
{
    const Job job = openJob(folder);
    json bad = json::array();
    std::vector<int> badFrames;
    size_t frames = 0, ok = 0;
    std::ostringstream text;
    text << "kage farm check of job " << job.name() << ", " << utcNow() << "\n";
    for (size_t t = 1; t <= job.chunks(); ++t)
        for (int f : job.chunk(t)) {
            ++frames;
            bool good = true;
            for (const std::string& file : job.files(f)) {
                const std::string why = decodeProblem(file);
                if (why.empty()) continue;
                good = false;
                bad.push_back({{"frame", f}, {"task", t}, {"file", file}, {"problem", why}});
                text << "frame " << f << " (task " << t << "): " << file << ": " << why << "\n";
            }
            if (good) ++ok;
            else badFrames.push_back(f);
        }
    text << ok << " of " << frames << " frames decode" << (badFrames.empty() ? "" : "; bad or missing: " + framesText(badFrames)) << "\n";
    const json report{{"job", job.name()}, {"checked", utcNow()}, {"frames", frames}, {"ok", ok}, {"bad", bad}, {"bad_frames", framesText(badFrames)}};
    writeText(job.dir / "report.json", report.dump(1) + "\n", false);
    writeText(job.dir / "report.txt", text.str(), false);
    out << text.str();
    return badFrames.empty() ? 0 : 1;
}

} // namespace kage
