// Interrupted and resumed renders, end to end: SIGTERM or SIGINT part-way through a render stops
// it within a second (the frame being evaluated is abandoned, the writes in flight finish) with
// exit code 143 or 130, every file left behind is a complete image, and --skip-existing
// (--resume) then renders only the frames that are missing.
#include "tests/apps/kage_process.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <map>
#include <set>
#include <thread>

using namespace kage_test;
using json = nlohmann::json;

namespace {

constexpr int frameCount = 40;

// The example shot's graph at 160 x 90 over a generated 40-frame walk: three Write nodes a frame
// (two PNGs and a multi-part EXR), a few tens of milliseconds each.
class Interrupt : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        dir = scratch("kage_interrupt");
        const std::string gen = std::string(KAGE_MAKE_CHARACTER) + " " + (dir / "frames").string() + " --frames " +
                                std::to_string(frameCount) + " --width 160 --height 90 > /dev/null";
        ASSERT_EQ(std::system(gen.c_str()), 0);
        std::ofstream(dir / "shot.kage") << R"({
  "kage": 1,
  "nodes": {
    "background": {"type": "Constant", "params": {"color": [0.5, 0.5, 0.5], "width": 160, "height": 90}},
    "character": {"type": "Read", "params": {"file": "frames/walk.####.png"}},
    "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
               "params": {"blur_sigma": 1.0, "map_resolution": 256, "opacity": 0.6}},
    "shadow_over_background": {"type": "Composite", "inputs": {"A": "shadow", "B": "background"}},
    "preview": {"type": "Composite", "inputs": {"A": "character", "B": "shadow_over_background"}},
    "write_preview": {"type": "Write", "inputs": {"in": "preview"}, "params": {"file": "preview.####.png"}},
    "write_shadow": {"type": "Write", "inputs": {"in": "shadow"}, "params": {"file": "shadow.####.png"}},
    "write_layers": {"type": "Write", "inputs": {"in": "character", "in2": "shadow", "in3": "preview"},
                     "params": {"file": "layers.####.exr", "layers": "character,shadow,preview"}}
  }
})";
    }
    static void TearDownTestSuite() { fs::remove_all(dir); }

    static std::vector<std::string> filesOf(int frame)
    {
        char n[16];
        std::snprintf(n, sizeof n, "%04d", frame);
        return {std::string("preview.") + n + ".png", std::string("shadow.") + n + ".png", std::string("layers.") + n + ".exr"};
    }

    // Whether OpenImageIO opens the file and reads every pixel of every part.
    static bool readsCompletely(const fs::path& p)
    {
        auto in = OIIO::ImageInput::open(p.string());
        if (!in) return false;
        for (int part = 0; in->seek_subimage(part, 0); ++part) {
            const OIIO::ImageSpec& s = in->spec();
            if (s.width != 160 || s.height != 90) return false;
            std::vector<float> px(size_t(s.width) * s.height * size_t(s.nchannels));
            if (!in->read_image(part, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, px.data())) return false;
        }
        return true;
    }

    static fs::path dir;
};
fs::path Interrupt::dir;

struct Progress {
    std::vector<int> rendered, skipped;
    json summary;
};

Progress parse(const std::vector<std::string>& lines)
{
    Progress p;
    for (const std::string& l : lines) {
        const json j = json::parse(l, nullptr, false);
        if (j.is_discarded() || !j.contains("event")) continue;
        if (j["event"] == "frame" && j.value("ok", false)) (j.value("skipped", false) ? p.skipped : p.rendered).push_back(j["frame"].get<int>());
        if (j["event"] == "summary") p.summary = j;
    }
    return p;
}

} // namespace

TEST_F(Interrupt, SigtermStopsAfterTheFrameInFlightLeavingCompleteFramesAndResumeRendersOnlyTheRest)
{
    const fs::path out = dir / "term";
    Spawned kage({"render", (dir / "shot.kage").string(), "--json", "--threads", "2", "--output-dir", out.string()}, dir / "term.err");
    ASSERT_TRUE(kage.started());
    std::vector<std::string> lines;
    std::string line;
    int frames = 0;
    while (kage.line(line)) {
        lines.push_back(line);
        if (contains(line, "\"event\":\"frame\"") && ++frames == 3) kage.signal(SIGTERM);
    }
    const Outcome r = kage.wait();
    const std::string err = slurp(dir / "term.err");
    ASSERT_EQ(frames >= 3, true) << err;
    EXPECT_EQ(r.code, 143) << err;
    EXPECT_TRUE(contains(err, "interrupted by SIGTERM")) << err;
    const Progress first = parse(lines);
    ASSERT_FALSE(first.summary.is_null()) << "no summary line";
    EXPECT_EQ(first.summary["interrupted"], "SIGTERM");
    // It stopped promptly: after the frame in flight, far from the end.
    const std::set<int> done(first.rendered.begin(), first.rendered.end());
    ASSERT_GE(done.size(), 3u);
    EXPECT_LT(done.size(), size_t(frameCount) - 10) << "the render did not stop promptly";
    EXPECT_EQ(first.summary["frames"].get<size_t>(), done.size());

    // Only complete frames: every file of every finished frame reads back in full, and nothing
    // else is there, temporary files least of all.
    std::set<std::string> expected;
    for (int f : done)
        for (const std::string& name : filesOf(f)) expected.insert(name);
    std::map<std::string, fs::file_time_type> stamps;
    for (const auto& e : fs::directory_iterator(out)) {
        const std::string name = e.path().filename().string();
        EXPECT_FALSE(contains(name, "kage-tmp")) << name;
        EXPECT_TRUE(expected.count(name)) << "unexpected file " << name;
        EXPECT_TRUE(readsCompletely(e.path())) << name;
        stamps[name] = fs::last_write_time(e.path());
    }
    EXPECT_EQ(stamps.size(), expected.size());

    // A frame with one file missing (as if it had been cut short between its writes) is rendered
    // again; the others are skipped, their files untouched.
    const int partial = *done.begin() + 1;
    fs::remove(out / filesOf(partial)[0]);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const Outcome resumed = runKage("render " + (dir / "shot.kage").string() + " --json --resume --output-dir " + out.string(), dir);
    ASSERT_EQ(resumed.code, 0) << resumed.err;
    std::vector<std::string> resumedLines;
    std::istringstream is(resumed.out);
    while (std::getline(is, line)) resumedLines.push_back(line);
    const Progress second = parse(resumedLines);
    std::set<int> wantSkipped = done, wantRendered;
    wantSkipped.erase(partial);
    for (int f = 1; f <= frameCount; ++f)
        if (!wantSkipped.count(f)) wantRendered.insert(f);
    EXPECT_EQ(std::set<int>(second.skipped.begin(), second.skipped.end()), wantSkipped);
    EXPECT_EQ(std::set<int>(second.rendered.begin(), second.rendered.end()), wantRendered);
    EXPECT_EQ(second.summary["skipped"].get<size_t>(), wantSkipped.size());
    EXPECT_TRUE(second.summary["interrupted"].is_null());
    for (int f : wantSkipped)
        for (const std::string& name : filesOf(f)) EXPECT_EQ(fs::last_write_time(out / name), stamps[name]) << name << " was rewritten";
    for (int f = 1; f <= frameCount; ++f)
        for (const std::string& name : filesOf(f)) EXPECT_TRUE(readsCompletely(out / name)) << name;
}

TEST_F(Interrupt, SigintExits130AndSkipExistingIsTheSameFlag)
{
    const fs::path out = dir / "int";
    Spawned kage({"render", (dir / "shot.kage").string(), "--output-dir", out.string()}, dir / "int.err");
    ASSERT_TRUE(kage.started());
    std::string line;
    int frames = 0;
    while (kage.line(line))
        if (contains(line, " done in ") && ++frames == 1) kage.signal(SIGINT);
    const Outcome r = kage.wait();
    const std::string err = slurp(dir / "int.err");
    EXPECT_EQ(r.code, 130) << err;
    EXPECT_TRUE(contains(err, "interrupted by SIGINT")) << err;
    EXPECT_LT(frames, frameCount - 10);
    const Outcome resumed = runKage("render " + (dir / "shot.kage").string() + " --skip-existing --output-dir " + out.string(), dir);
    EXPECT_EQ(resumed.code, 0) << resumed.err;
    EXPECT_TRUE(contains(resumed.out, "frame 1 skipped: its files exist")) << resumed.out;
    EXPECT_TRUE(contains(resumed.out, std::to_string(frames) + " skipped (files exist)")) << resumed.out;
    EXPECT_TRUE(fs::exists(out / filesOf(frameCount)[2]));
}

// A second signal means "now": kage dies of it without finishing the frame, and the temporary
// file of the write in progress is deleted first.
TEST(InterruptTwice, ASecondSignalKillsAtOnceAndLeavesNoTemporaryFile)
{
    const fs::path dir = scratch("kage_interrupt_twice");
    // A frame whose three float layers take a second or so to write, so the signal lands
    // while the temporary file is open.
    std::ofstream(dir / "slow.kage") << R"({"kage": 1, "nodes": {
 "a": {"type": "Checker", "params": {"width": 1200, "height": 1200, "size": 3}},
 "b": {"type": "Checker", "params": {"width": 1200, "height": 1200, "size": 5}},
 "w": {"type": "Write", "inputs": {"in": "a", "in2": "b", "in3": "a"}, "params": {"file": "big.####.exr", "layers": "a,b,c", "data_type": "float"}}
}})";
    const fs::path out = dir / "out";
    Spawned kage({"render", (dir / "slow.kage").string(), "--frames", "1-3", "--output-dir", out.string()}, dir / "err");
    ASSERT_TRUE(kage.started());
    const auto tempExists = [&] {
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(out, ec))
            if (contains(e.path().filename().string(), "kage-tmp")) return true;
        return false;
    };
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!tempExists() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ASSERT_TRUE(tempExists()) << "no write started";
    kage.signal(SIGTERM);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    kage.signal(SIGTERM);
    const Outcome r = kage.wait();
    EXPECT_EQ(r.signal, SIGTERM) << "exit code " << r.code << ": " << slurp(dir / "err");
    EXPECT_FALSE(tempExists());
    for (const auto& e : fs::directory_iterator(out)) ADD_FAILURE() << "left behind: " << e.path();
    fs::remove_all(dir);
}

namespace {

// Seconds from a SIGINT sent `after` the start of `kage render args` to its exit, with the outcome.
struct Timed {
    Outcome outcome;
    double seconds = 0;
    std::string err;
};
// Whether process `pid` has a handler for `sig` (its SigCgt mask in /proc): a signal sent
// before kage installs its handlers would meet the default action instead.
bool catches(pid_t pid, int sig)
{
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("SigCgt:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> (sig - 1)) & 1;
    return false;
}

Timed interruptAfter(const std::vector<std::string>& args, const fs::path& dir, std::chrono::milliseconds after)
{
    Spawned kage(args, dir / "err");
    EXPECT_TRUE(kage.started());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!catches(kage.pid(), SIGINT) && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_TRUE(catches(kage.pid(), SIGINT)) << "kage installed no SIGINT handler";
    std::this_thread::sleep_for(after);
    const auto t0 = std::chrono::steady_clock::now();
    kage.signal(SIGINT);
    Timed t;
    t.outcome = kage.wait();
    t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t.err = slurp(dir / "err");
    return t;
}

// Renders `graph` (written into `dir`) over `frames`, sends SIGINT `after` kage is ready, and
// expects it to exit with 130 within 1.5 s (a second, with room for a loaded machine), saying
// `message`, with nothing written: no frame, no temporary file.
void expectStopsPromptly(const fs::path& dir, const std::string& graph, const std::string& frames, std::chrono::milliseconds after,
                         const std::string& message)
{
    std::ofstream(dir / "g.kage") << graph;
    const fs::path out = dir / "out";
    const Timed t = interruptAfter({"render", (dir / "g.kage").string(), "--frames", frames, "--output-dir", out.string()}, dir, after);
    EXPECT_EQ(t.outcome.code, 130) << t.err;
    EXPECT_TRUE(contains(t.err, message)) << t.err;
    EXPECT_LT(t.seconds, 1.5) << t.err;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out, ec)) ADD_FAILURE() << "written: " << e.path().filename();
    fs::remove_all(dir);
}

} // namespace

// Planning the cache of a million frames (and checking their output paths) takes long before the
// first frame: a Ctrl-C there stops kage in order, within a second.
TEST(InterruptPrompt, ACtrlCWhileTheRenderPlansItsCacheStopsItWithinASecond)
{
    expectStopsPromptly(scratch("kage_interrupt_plan"), R"({"kage": 1, "nodes": {
 "c": {"type": "Constant", "params": {"width": 16, "height": 16}},
 "w": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "f.#######.png"}}
}})",
                        "1-1000000", std::chrono::milliseconds(300), "interrupted by SIGINT after 0 of 1000000 frames");
}

// A frame of several seconds (300 small blurs in a chain) is abandoned at its next node: kage
// stops in order within a second, writes nothing of it, and says how far it got.
TEST(InterruptPrompt, ACtrlCWithinALongFrameStopsItAtTheNextNodeAndWritesNothingOfIt)
{
    std::string nodes = R"("c": {"type": "Checker", "params": {"width": 400, "height": 400, "size": 7}})";
    std::string last = "c";
    for (int i = 0; i < 300; ++i) {
        const std::string name = "b" + std::to_string(i);
        nodes += ", \"" + name + R"(": {"type": "Blur", "inputs": {"in": ")" + last + R"("}, "params": {"sigma": 1.5}})";
        last = name;
    }
    expectStopsPromptly(scratch("kage_interrupt_frame"),
                        R"({"kage": 1, "nodes": {)" + nodes + R"(, "w": {"type": "Write", "inputs": {"in": ")" + last + R"("}, "params": {"file": "f.####.exr"}}}})",
                        "1", std::chrono::milliseconds(700), "interrupted by SIGINT after 0 of 1 frames");
}

// One node computing for seconds (a rotation of 64 motion samples through lanczos3) is not
// waited for: a second after the signal kage removes its temporary files and exits with 130.
TEST(InterruptPrompt, ACtrlCWithinALongNodeStopsKageAtOnceAfterASecond)
{
    expectStopsPromptly(scratch("kage_interrupt_node"), R"({"kage": 1, "nodes": {
 "c": {"type": "Checker", "params": {"width": 1000, "height": 1000, "size": 7}},
 "t": {"type": "Transform", "inputs": {"in": "c"}, "params": {"rotate": {"keys": [[1, 0], [2, 90]]}, "filter": "lanczos3", "motion_samples": 64, "shutter": 360}},
 "w": {"type": "Write", "inputs": {"in": "t"}, "params": {"file": "m.####.exr"}}
}})",
                        "1", std::chrono::milliseconds(500), "interrupted by SIGINT: stopped at once");
}
