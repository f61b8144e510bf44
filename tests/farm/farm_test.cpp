// kage farm against a real one-node Slurm cluster on localhost: scripts/slurm-cluster.sh starts it
// before these tests (the CTest fixture "slurm", tests/CMakeLists.txt) and stops it after them,
// also when one fails; SLURM_CONF points at it. Each test submits a shot, polls squeue itself
// (sbatch --wait polls slowly) and holds the result to a local `kage render` of the same graph.
#include "tests/apps/kage_process.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <map>
#include <set>
#include <thread>

using namespace kage_test;
using json = nlohmann::json;

namespace {

class SlurmEnvironment : public ::testing::Environment {
public:
    void SetUp() override { ::setenv("SLURM_CONF", KAGE_SLURM_CONF, 1); }
};
const auto* const slurmEnvironment = ::testing::AddGlobalTestEnvironment(new SlurmEnvironment);

// A command through /bin/sh, its stdout and exit code.
Outcome shell(const std::string& cmd, const fs::path& tmp)
{
    const fs::path out = tmp / ".sh-out", err = tmp / ".sh-err";
    const int status = std::system((cmd + " > '" + out.string() + "' 2> '" + err.string() + "'").c_str());
    Outcome r;
    r.out = slurp(out);
    r.err = slurp(err);
    return decode(status, r);
}

std::string frameName(const std::string& stem, int f, const std::string& ext)
{
    char name[64];
    std::snprintf(name, sizeof name, "%s.%04d.%s", stem.c_str(), f, ext.c_str());
    return name;
}

// Drawings for a shot: a checker whose squares grow with the frame, 48 frames.
void makePlates(const fs::path& d, int width, int height)
{
    std::ofstream(d / "plates.kage") << R"({"kage": 1, "nodes": {
 "c": {"type": "Checker", "params": {"width": )" + std::to_string(width) + R"(, "height": )" + std::to_string(height) + R"(,
       "size": {"keys": [[1, 3, "linear"], [48, 20]]}}},
 "w": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "in.####.png"}}}})";
    const Outcome r = runKage("render " + (d / "plates.kage").string() + " --frames 1-48 --output-dir " + (d / "plates").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
}

// The shot: the drawings through kage's shadow group (a group file from its library, frozen into
// the job), composited over a background; a preview PNG and a two-layer EXR a frame.
std::string shotGraph(double azimuth = 30, const std::string& color = "[0.4, 0.45, 0.5]", const std::string& size = R"("width": 160, "height": 90)")
{
    return R"({"kage": 1, "settings": {"frames": "1-48"}, "nodes": {
 "drawing": {"type": "Read", "params": {"file": "plates/in.####.png"}},
 "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "drawing"},
            "params": {"light_azimuth": )" + std::to_string(azimuth) + R"(, "blur_sigma": 1.5}},
 "bg": {"type": "Constant", "params": {)" + size + R"(, "color": )" + color + R"(}},
 "over_bg": {"type": "Composite", "inputs": {"A": "shadow", "B": "bg"}},
 "preview": {"type": "Composite", "inputs": {"A": "drawing", "B": "over_bg"}},
 "write_preview": {"type": "Write", "inputs": {"in": "preview"}, "params": {"file": "preview.####.png"}},
 "write_layers": {"type": "Write", "inputs": {"in": "drawing", "in2": "shadow"}, "params": {"file": "layers.####.exr", "layers": "drawing,shadow"}}
}})";
}

const std::vector<std::pair<std::string, std::string>> shotFiles{{"preview", "png"}, {"layers", "exr"}};

// The job folder submit printed ("job <folder>" on its first line).
std::string jobFolder(const std::string& submitOut)
{
    const size_t at = submitOut.find("job ");
    if (at == std::string::npos) return "";
    return submitOut.substr(at + 4, submitOut.find('\n', at) - at - 4);
}

// Waits until the job's last submission (array and check) has left the queue.
bool waitForJob(const std::string& job, const fs::path& tmp, int seconds = 180)
{
    const json doc = json::parse(slurp(fs::path(job) / "job.json"));
    const json& last = doc["submissions"].back();
    const std::string ids = last["array_job"].get<std::string>() + "," + last["check_job"].get<std::string>();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
        const Outcome q = shell("squeue -h -j " + ids, tmp);
        if (q.code == 0 && q.out.empty()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return false;
}

json status(const std::string& job, const fs::path& tmp)
{
    const Outcome r = runKage("farm status --json " + job, tmp);
    EXPECT_EQ(r.code, 0) << r.err;
    return json::parse(r.out, nullptr, false);
}

std::set<int> span(int first, int last)
{
    std::set<int> s;
    for (int f = first; f <= last; ++f) s.insert(f);
    return s;
}

std::set<int> asSet(const json& frames) { return frames.get<std::set<int>>(); }

// Every file of the frames, byte for byte, in two folders.
void expectSameFiles(const fs::path& a, const fs::path& b, const std::set<int>& frames)
{
    int compared = 0;
    for (int f : frames)
        for (const auto& [stem, ext] : shotFiles) {
            const std::string name = frameName(stem, f, ext);
            const std::string x = slurp(a / name), y = slurp(b / name);
            ASSERT_FALSE(x.empty()) << a / name;
            EXPECT_TRUE(x == y) << name << " differs from the local render";
            ++compared;
        }
    EXPECT_EQ(compared, int(frames.size() * shotFiles.size()));
}

// Jobs in the queue now (each test's jobs have left it before the test ends).
int queued(const fs::path& tmp)
{
    const std::string out = shell("squeue -h -o %i", tmp).out;
    return int(std::count(out.begin(), out.end(), '\n'));
}

} // namespace

// The issue's first case: 48 frames in chunks of 8 (6 tasks), every file byte-identical to a local
// render of the same graph, and the check's report says all 48 decode.
TEST(Farm, AShotInChunksRendersEveryFrameByteIdenticalToALocalRender)
{
    const fs::path d = scratch("kage_farm_shot");
    makePlates(d, 160, 90);
    std::ofstream(d / "shot.kage") << shotGraph();
    const Outcome local = runKage("render " + (d / "shot.kage").string() + " --output-dir " + (d / "local").string(), d);
    ASSERT_EQ(local.code, 0) << local.err;

    const auto t0 = std::chrono::steady_clock::now();
    const Outcome submit = runKage("farm submit " + (d / "shot.kage").string() + " --chunk 8 --output-dir " + (d / "farm").string(), d);
    ASSERT_EQ(submit.code, 0) << submit.err << submit.out;
    EXPECT_TRUE(contains(submit.out, "48 frames (1-48) in 6 tasks of up to 8 frames")) << submit.out;
    const std::string job = jobFolder(submit.out);
    ASSERT_TRUE(fs::is_regular_file(fs::path(job) / "render.sbatch")) << submit.out;
    ASSERT_TRUE(waitForJob(job, d)) << "the job did not finish within 180 s";
    std::cout << "48 frames on the farm in 6 tasks: "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s, submission to check\n";

    expectSameFiles(d / "local", d / "farm", span(1, 48));
    const json s = status(job, d);
    ASSERT_FALSE(s.is_discarded());
    EXPECT_EQ(asSet(s["done"]), span(1, 48));
    EXPECT_TRUE(s["failed"].empty());
    EXPECT_TRUE(s["missing"].empty());
    EXPECT_EQ(s["tasks"].size(), 6u);
    ASSERT_TRUE(s["report"].is_object()) << s.dump();
    EXPECT_EQ(s["report"]["ok"].get<int>(), 48);
    EXPECT_TRUE(s["report"]["bad"].empty());
    // A task's log says what it rendered.
    EXPECT_TRUE(contains(slurp(fs::path(job) / "logs" / "task-2.log"), "frame 9 done in")) << slurp(fs::path(job) / "logs" / "task-2.log");
    fs::remove_all(d);
}

// Never more tasks than the cluster allows: the test cluster's MaxArraySize is 41 (task ids up to
// 40), so 48 frames at --chunk 1 go in 24 tasks of 2 frames.
TEST(Farm, ChunksGrowToKeepWithinTheClustersMaxArraySize)
{
    const fs::path d = scratch("kage_farm_maxarray");
    makePlates(d, 160, 90);
    std::ofstream(d / "shot.kage") << shotGraph();
    const Outcome submit = runKage("farm submit " + (d / "shot.kage").string() + " --chunk 1 --output-dir " + (d / "farm").string(), d);
    ASSERT_EQ(submit.code, 0) << submit.err << submit.out;
    EXPECT_TRUE(contains(submit.out, "48 frames (1-48) in 24 tasks of up to 2 frames (48 tasks would pass the cluster's MaxArraySize of 41)")) << submit.out;
    const std::string job = jobFolder(submit.out);
    ASSERT_TRUE(waitForJob(job, d));
    const json s = status(job, d);
    EXPECT_EQ(s["tasks"].size(), 24u);
    EXPECT_EQ(asSet(s["done"]), span(1, 48));
    EXPECT_EQ(s["report"]["ok"].get<int>(), 48);
    fs::remove_all(d);
}

// A task's kage killed by SIGKILL part-way (Slurm delivers it: scancel --batch --signal=KILL):
// status names the frames missing, resume renders exactly those and rewrites no finished frame,
// and the shot is again identical to the local render.
TEST(Farm, ATaskKilledPartWayIsResumedRenderingExactlyTheMissingFrames)
{
    const fs::path d = scratch("kage_farm_kill");
    // Frames big enough (some 0.1 s each on one thread) that the kill lands part-way.
    makePlates(d, 640, 360);
    std::ofstream(d / "shot.kage") << shotGraph(30, "[0.4, 0.45, 0.5]", R"("width": 640, "height": 360)");
    ASSERT_EQ(runKage("render " + (d / "shot.kage").string() + " --output-dir " + (d / "local").string(), d).code, 0);
    // One task at a time, 24 frames each: the first is killed after its fourth frame.
    const Outcome submit = runKage("farm submit " + (d / "shot.kage").string() + " --tasks 2 --max-running 1 --output-dir " + (d / "farm").string(), d);
    ASSERT_EQ(submit.code, 0) << submit.err << submit.out;
    const std::string job = jobFolder(submit.out);
    const json doc = json::parse(slurp(fs::path(job) / "job.json"));
    const std::string array = doc["submissions"][0]["array_job"].get<std::string>();
    const fs::path log = fs::path(job) / "logs" / "task-1.log";
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    const auto lines = [&] {
        const std::string text = slurp(log);
        return std::count(text.begin(), text.end(), '\n');
    };
    while (lines() < 5 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const Outcome kill = shell("scancel --batch --signal=KILL " + array + "_1", d);
    ASSERT_EQ(kill.code, 0) << kill.err;
    ASSERT_TRUE(waitForJob(job, d));

    const json before = status(job, d);
    const std::set<int> done = asSet(before["done"]), missing = asSet(before["missing"]);
    ASSERT_FALSE(missing.empty()) << "the task finished before it was killed: " << before.dump();
    std::cout << "killed part-way: " << done.size() << " frames done, " << missing.size() << " missing\n";
    EXPECT_GE(done.size(), 4u);
    std::set<int> all = done;
    all.insert(missing.begin(), missing.end());
    EXPECT_EQ(all, span(1, 48));
    EXPECT_TRUE(asSet(before["tasks"][1]["done"]) == span(25, 48)) << "the second task should have rendered its chunk";
    ASSERT_TRUE(before["report"].is_object());
    EXPECT_EQ(before["report"]["ok"].get<size_t>(), done.size());  // the check saw the same
    std::map<int, fs::file_time_type> stamps;
    for (int f : done) stamps[f] = fs::last_write_time(d / "farm" / frameName("preview", f, "png"));

    const Outcome resume = runKage("farm resume " + job, d);
    ASSERT_EQ(resume.code, 0) << resume.err;
    EXPECT_TRUE(contains(resume.out, "resubmitting tasks 1 for " + std::to_string(missing.size()) + " frames")) << resume.out;
    ASSERT_TRUE(waitForJob(job, d));
    const json after = status(job, d);
    EXPECT_EQ(asSet(after["done"]), span(1, 48));
    for (const auto& [f, t] : stamps) EXPECT_EQ(fs::last_write_time(d / "farm" / frameName("preview", f, "png")), t) << "frame " << f << " was rewritten";
    // The resumed task rendered the missing frames and skipped the rest of its chunk.
    const std::string resumedLog = slurp(log).substr(slurp(log).rfind("== kage farm: task"));
    for (int f = 1; f <= 24; ++f) {
        const bool rendered = contains(resumedLog, "frame " + std::to_string(f) + " done in");
        EXPECT_EQ(rendered, missing.count(f) == 1) << "frame " << f << "\n" << resumedLog;
    }
    expectSameFiles(d / "local", d / "farm", span(1, 48));
    fs::remove_all(d);
}

// A drawing that does not decode in one chunk: that task fails with kage's exit code (1), the
// check reports the frames, status shows the task's log line; the other tasks are unharmed.
TEST(Farm, ABadFrameInOneChunkFailsThatTaskAndTheCheckReportsIt)
{
    const fs::path d = scratch("kage_farm_bad");
    makePlates(d, 160, 90);
    {
        std::ofstream broken(d / "plates" / "in.0020.png", std::ios::binary | std::ios::trunc);
        broken << "\x89PNG\r\n\x1a\n but not a drawing";
    }
    std::ofstream(d / "shot.kage") << shotGraph();
    const Outcome submit = runKage("farm submit " + (d / "shot.kage").string() + " --chunk 8 --output-dir " + (d / "farm").string(), d);
    ASSERT_EQ(submit.code, 0) << submit.err << submit.out;
    const std::string job = jobFolder(submit.out);
    ASSERT_TRUE(waitForJob(job, d));
    const json s = status(job, d);
    ASSERT_FALSE(s.is_discarded());
    EXPECT_EQ(asSet(s["failed"]), std::set<int>{20});
    EXPECT_EQ(asSet(s["missing"]), span(21, 24));  // the task stopped at its failure
    const json& task = s["tasks"][2];
    EXPECT_EQ(task["frames"], "17-24");
    EXPECT_TRUE(task["state"].is_null() || task["state"] == "FAILED") << task.dump();
    if (task["state"] == "FAILED") {
        EXPECT_EQ(task["exit_code"], "1:0");
    }
    EXPECT_TRUE(contains(task["log"].get<std::string>(), "frame 20 failed")) << task.dump();
    EXPECT_TRUE(contains(task["log"].get<std::string>(), "in.0020.png")) << task.dump();
    for (int t : {0, 1, 3, 4, 5}) EXPECT_TRUE(s["tasks"][size_t(t)]["failed"].empty() && s["tasks"][size_t(t)]["missing"].empty()) << t;
    ASSERT_TRUE(s["report"].is_object());
    EXPECT_EQ(s["report"]["ok"].get<int>(), 43);
    EXPECT_EQ(s["report"]["bad_frames"], "20-24");
    EXPECT_TRUE(contains(slurp(fs::path(job) / "report.txt"), "frame 20 (task 3)")) << slurp(fs::path(job) / "report.txt");
    const Outcome text = runKage("farm status " + job, d);
    EXPECT_TRUE(contains(text.out, "frame 20 failed")) << text.out;
    fs::remove_all(d);
}

// The artist edits the graph (and the --set is part of the job) right after submitting: the farm
// still renders the graph as it was submitted.
TEST(Farm, AnEditAfterSubmittingDoesNotReachTheFarm)
{
    const fs::path d = scratch("kage_farm_edit");
    makePlates(d, 160, 90);
    std::ofstream(d / "shot.kage") << shotGraph(30);
    ASSERT_EQ(runKage("render " + (d / "shot.kage").string() + " --set shadow.light_azimuth=50 --output-dir " + (d / "local").string(), d).code, 0);
    const Outcome submit = runKage("farm submit " + (d / "shot.kage").string() +
                                       " --set shadow.light_azimuth=50 --chunk 12 --max-running 1 --output-dir " + (d / "farm").string(), d);
    ASSERT_EQ(submit.code, 0) << submit.err << submit.out;
    std::ofstream(d / "shot.kage") << shotGraph(-60, "[0.9, 0.1, 0.1]");  // the edit
    const std::string job = jobFolder(submit.out);
    ASSERT_TRUE(waitForJob(job, d));
    expectSameFiles(d / "local", d / "farm", span(1, 48));
    // The script shows what each task runs, the --set among it.
    EXPECT_TRUE(contains(slurp(fs::path(job) / "render.sbatch"), "--set shadow.light_azimuth=50"));
    // A drawing replaced after the submission: status says the job's inputs changed.
    EXPECT_TRUE(status(job, d)["inputs_changed"].empty());
    fs::copy_file(d / "plates" / "in.0001.png", d / "plates" / "in.0040.png", fs::copy_options::overwrite_existing);
    const json later = status(job, d);
    EXPECT_EQ(later["inputs_changed"], json::array({(d / "plates" / "in.0040.png").string()})) << later.dump();
    fs::remove_all(d);
}

// Incremental on the farm: after a local render, a key edit on frames 30-40, and `farm submit
// --incremental` submits and renders those eleven frames and no others.
TEST(Farm, IncrementalAfterAKeyEditOnFrames30To40RendersExactlyThose)
{
    const fs::path d = scratch("kage_farm_incremental");
    const auto graph = [](const std::string& keys) {
        return R"({"kage": 1, "settings": {"frames": "1-48"}, "nodes": {
 "c": {"type": "Constant", "params": {"width": 64, "height": 36, "color": {"keys": [[1, [0.2, 0.2, 0.2], "constant"])" + keys + R"(]}}},
 "w": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "out.####.png"}}}})";
    };
    std::ofstream(d / "shot.kage") << graph(R"(, [48, [0.2, 0.2, 0.2], "constant"])");
    ASSERT_EQ(runKage("render " + (d / "shot.kage").string() + " --incremental --output-dir " + (d / "out").string(), d).code, 0);
    std::map<int, fs::file_time_type> stamps;
    for (int f = 1; f <= 48; ++f) stamps[f] = fs::last_write_time(d / "out" / frameName("out", f, "png"));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::ofstream(d / "shot.kage") << graph(R"(, [30, [0.9, 0.4, 0.1], "constant"], [41, [0.2, 0.2, 0.2], "constant"])");
    // Before the farm renders them the frames' old files are there, and are not the job's: a dry
    // run's status counts them missing.
    const Outcome dry = runKage("farm submit " + (d / "shot.kage").string() + " --incremental --dry-run --output-dir " + (d / "out").string(), d);
    ASSERT_EQ(dry.code, 0) << dry.err;
    const json notYet = status(jobFolder(dry.out), d);
    EXPECT_TRUE(notYet["done"].empty()) << notYet.dump();
    EXPECT_EQ(asSet(notYet["missing"]), span(30, 40));
    const Outcome submit = runKage("farm submit " + (d / "shot.kage").string() + " --incremental --chunk 4 --output-dir " + (d / "out").string(), d);
    ASSERT_EQ(submit.code, 0) << submit.err << submit.out;
    EXPECT_TRUE(contains(submit.out, "11 frames (30-40) in 3 tasks")) << submit.out;
    EXPECT_TRUE(contains(submit.out, "37 frames unchanged")) << submit.out;
    const std::string job = jobFolder(submit.out);
    ASSERT_TRUE(waitForJob(job, d));
    for (int f = 1; f <= 48; ++f) {
        const auto t = fs::last_write_time(d / "out" / frameName("out", f, "png"));
        if (f >= 30 && f <= 40) EXPECT_NE(t, stamps[f]) << "frame " << f << " was not rendered";
        else EXPECT_EQ(t, stamps[f]) << "frame " << f << " was rendered again";
    }
    // Status counts a frame done only once the job has rendered it (its old file was there all
    // along): every frame of the job, by the manifest.
    const json s = status(job, d);
    EXPECT_EQ(asSet(s["done"]), span(30, 40)) << s.dump();
    EXPECT_TRUE(s["missing"].empty());
    // And they are the edited graph's frames: a local render of it agrees, byte for byte.
    ASSERT_EQ(runKage("render " + (d / "shot.kage").string() + " --frames 30-40 --output-dir " + (d / "local").string(), d).code, 0);
    for (int f = 30; f <= 40; ++f) EXPECT_TRUE(slurp(d / "out" / frameName("out", f, "png")) == slurp(d / "local" / frameName("out", f, "png"))) << f;
    // A second incremental submission finds nothing to do.
    const Outcome again = runKage("farm submit " + (d / "shot.kage").string() + " --incremental --output-dir " + (d / "out").string(), d);
    EXPECT_EQ(again.code, 0) << again.err;
    EXPECT_TRUE(contains(again.out, "nothing to render")) << again.out;
    fs::remove_all(d);
}

// Bad input: each one clear error (exit 2) naming what is wrong, nothing submitted and no job
// folder left behind.
TEST(Farm, BadInputIsOneClearErrorAndNothingIsSubmitted)
{
    const fs::path d = scratch("kage_farm_badinput");
    std::ofstream(d / "shot.kage") << R"({"kage": 1, "settings": {"frames": "1-4"}, "nodes": {
 "c": {"type": "Checker", "params": {"width": 32, "height": 32}},
 "w": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "out.####.png"}}}})";
    std::ofstream(d / "a-file") << "not a folder";
    // Slurm not answering: a config naming a controller port nothing listens on.
    {
        std::string conf = slurp(KAGE_SLURM_CONF);
        const size_t at = conf.find("SlurmctldPort=");
        ASSERT_NE(at, std::string::npos);
        conf.replace(at, conf.find('\n', at) - at, "SlurmctldPort=9");
        std::ofstream(d / "dead.conf") << conf;
    }
    const std::string shot = (d / "shot.kage").string(), out = " --output-dir " + (d / "out").string();
    struct Case {
        std::string what, prefix, args, message;
    };
    const std::vector<Case> cases{
        {"no sbatch on PATH", "PATH=/nonexistent", "farm submit " + shot + out, "sbatch: not found on PATH"},
        {"Slurm not answering", "SLURM_CONF=" + (d / "dead.conf").string(), "farm submit " + shot + out, "Slurm does not answer"},
        {"a partition that does not exist", "", "farm submit " + shot + " --partition nope" + out, "--partition nope: the cluster has no such partition (it has: debug)"},
        {"an output folder the farm cannot write", "", "farm submit " + shot + " --output-dir " + (d / "a-file" / "out").string(), "cannot create the folder"},
        {"an output folder the farm cannot write (proc)", "", "farm submit " + shot + " --output-dir /proc/kage-farm-out", "/proc/kage-farm-out"},
        {"--chunk 0", "", "farm submit " + shot + " --chunk 0" + out, "--chunk 0: a task renders at least one frame"},
        {"--tasks 0", "", "farm submit " + shot + " --tasks 0" + out, "--tasks 0"},
        {"a bad --set", "", "farm submit " + shot + " --set w.nope=1" + out, "nope"},
    };
    const int before = queued(d);
    for (const Case& c : cases) {
        SCOPED_TRACE(c.what);
        const Outcome r = runKage(c.args, d, c.prefix);
        EXPECT_EQ(r.code, 2) << r.out << r.err;
        EXPECT_TRUE(contains(r.err, c.message)) << r.err;
        EXPECT_FALSE(fs::exists(d / "out" / ".kage-farm")) << "a job folder was left";
    }
    EXPECT_EQ(queued(d), before) << "something was submitted";

    // A job folder from a newer kage: status and resume refuse it, naming it.
    ASSERT_EQ(runKage("farm submit " + shot + " --dry-run" + out, d).code, 0);
    fs::path job;
    for (const auto& e : fs::directory_iterator(d / "out" / ".kage-farm")) job = e.path();
    ASSERT_FALSE(job.empty());
    json doc = json::parse(slurp(job / "job.json"));
    doc["kage_farm"] = 7;
    std::ofstream(job / "job.json") << doc.dump();
    for (const char* cmd : {"status", "resume", "cancel"}) {
        const Outcome r = runKage(std::string("farm ") + cmd + " " + job.string(), d);
        EXPECT_EQ(r.code, 2) << cmd;
        EXPECT_TRUE(contains(r.err, (job / "job.json").string() + ": a farm job of version 7, from a newer kage")) << cmd << ": " << r.err;
    }
    EXPECT_EQ(queued(d), before);
    fs::remove_all(d);
}

// --dry-run writes the job and prints the sbatch commands; the scripts read as what they run.
TEST(Farm, DryRunWritesTheJobAndPrintsTheCommandsWithoutSubmitting)
{
    const fs::path d = scratch("kage_farm_dry");
    makePlates(d, 160, 90);
    std::ofstream(d / "shot.kage") << shotGraph();
    const int before = queued(d);
    const Outcome r = runKage("farm submit " + (d / "shot.kage").string() + " --frames 1-20 --chunk 8 --dry-run --output-dir " + (d / "farm").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(queued(d), before);
    const std::string job = jobFolder(r.out);
    EXPECT_TRUE(contains(r.out, "sbatch --parsable --array=1-3 " + job + "/render.sbatch")) << r.out;
    EXPECT_TRUE(contains(r.out, "sbatch --parsable --dependency=afterany:ARRAY_JOB_ID " + job + "/check.sbatch")) << r.out;
    const std::string script = slurp(fs::path(job) / "render.sbatch");
    EXPECT_TRUE(contains(script, "1) frames=1-8 ;;\n2) frames=9-16 ;;\n3) frames=17-20 ;;")) << script;
    EXPECT_TRUE(contains(script, "exec ")) << script;
    EXPECT_TRUE(contains(script, " render " + job + "/graph.kage --frames \"$frames\" --skip-existing")) << script;
    // The frozen graph points at the frozen group and at the drawings where they are.
    const std::string frozen = slurp(fs::path(job) / "graph.kage");
    EXPECT_TRUE(contains(frozen, job + "/groups/1-shadow.kage")) << frozen;
    EXPECT_TRUE(contains(frozen, (d / "plates" / "in.####.png").string())) << frozen;
    // It renders as the original does.
    ASSERT_EQ(runKage("render " + job + "/graph.kage --frames 5 --output-dir " + (d / "frozen").string(), d).code, 0);
    ASSERT_EQ(runKage("render " + (d / "shot.kage").string() + " --frames 5 --output-dir " + (d / "original").string(), d).code, 0);
    expectSameFiles(d / "original", d / "frozen", {5});
    fs::remove_all(d);
}
