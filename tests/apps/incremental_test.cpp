// Incremental renders (kage render --incremental, apps/kage/manifest.h): after an edit only the
// frames it changed render again, and a frame's bytes depend on the graph alone (not on the time,
// the host or the time zone), so a re-render or a farm's render of a frame is the same file.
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

// A 48-frame shot whose colour holds grey, with `keys` in between (constant interpolation).
std::string keyedShot(const std::string& keys)
{
    return R"({"kage": 1, "settings": {"frames": "1-48"}, "nodes": {
 "c": {"type": "Constant", "params": {"width": 32, "height": 24,
       "color": {"keys": [[1, [0.2, 0.2, 0.2], "constant"])" + keys + R"(]}}},
 "w": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "out.####.png"}}
}})";
}

std::string frameName(int f)
{
    char name[32];
    std::snprintf(name, sizeof name, "out.%04d.png", f);
    return name;
}

struct RenderRun {
    Outcome outcome;
    std::set<int> rendered, unchanged;
    json summary;
};

RenderRun render(const fs::path& graph, const fs::path& out, const fs::path& tmp, const std::string& flags = "--incremental")
{
    RenderRun r;
    r.outcome = runKage("render " + graph.string() + " --json " + flags + " --output-dir " + out.string(), tmp);
    std::istringstream is(r.outcome.out);
    std::string line;
    while (std::getline(is, line)) {
        const json j = json::parse(line, nullptr, false);
        if (j.is_discarded()) continue;
        if (j["event"] == "frame" && j.value("ok", false)) (j.value("unchanged", false) ? r.unchanged : r.rendered).insert(j["frame"].get<int>());
        if (j["event"] == "summary") r.summary = j;
    }
    return r;
}

std::set<int> span(int first, int last)
{
    std::set<int> s;
    for (int f = first; f <= last; ++f) s.insert(f);
    return s;
}

std::map<int, fs::file_time_type> stamps(const fs::path& out, int frames)
{
    std::map<int, fs::file_time_type> t;
    for (int f = 1; f <= frames; ++f) t[f] = fs::last_write_time(out / frameName(f));
    return t;
}

} // namespace

// The issue's case: the light's keys change on frames 30-40 only; exactly those eleven render
// again, the rest are skipped with their files untouched, and a third run renders nothing.
TEST(Incremental, AKeyEditOnFrames30To40RendersExactlyThoseElevenFrames)
{
    const fs::path d = scratch("kage_incremental_keys");
    const fs::path out = d / "out";
    std::ofstream(d / "shot.kage") << keyedShot(R"(, [48, [0.2, 0.2, 0.2], "constant"])");
    const RenderRun first = render(d / "shot.kage", out, d);
    ASSERT_EQ(first.outcome.code, 0) << first.outcome.err;
    EXPECT_EQ(first.rendered, span(1, 48));
    ASSERT_TRUE(fs::is_regular_file(out / ".kage-manifest.json"));
    const auto before = stamps(out, 48);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));

    std::ofstream(d / "shot.kage") << keyedShot(R"(, [30, [0.9, 0.4, 0.1], "constant"], [41, [0.2, 0.2, 0.2], "constant"])");
    const RenderRun edited = render(d / "shot.kage", out, d);
    ASSERT_EQ(edited.outcome.code, 0) << edited.outcome.err;
    EXPECT_EQ(edited.rendered, span(30, 40));
    EXPECT_EQ(edited.unchanged.size(), 37u);
    EXPECT_EQ(edited.summary["frames"].get<int>(), 11);
    EXPECT_EQ(edited.summary["unchanged"].get<int>(), 37);
    const auto after = stamps(out, 48);
    for (int f = 1; f <= 48; ++f) {
        if (f >= 30 && f <= 40) EXPECT_NE(after.at(f), before.at(f)) << "frame " << f << " was not rewritten";
        else EXPECT_EQ(after.at(f), before.at(f)) << "frame " << f << " was rewritten";
    }

    const RenderRun again = render(d / "shot.kage", out, d);
    ASSERT_EQ(again.outcome.code, 0) << again.outcome.err;
    EXPECT_TRUE(again.rendered.empty()) << again.rendered.size() << " frames rendered again";
    EXPECT_EQ(again.unchanged, span(1, 48));
    // Without --incremental every frame renders, as before.
    const RenderRun plain = render(d / "shot.kage", out, d, "");
    ASSERT_EQ(plain.outcome.code, 0) << plain.outcome.err;
    EXPECT_EQ(plain.rendered, span(1, 48));
    fs::remove_all(d);
}

// A Read's file replaced on disk changes its frame's hash (Read fingerprints the bytes): that
// frame renders again and no other does. A file whose size is no longer the one recorded (a
// truncated copy, say) renders again too, and so does one that was deleted.
TEST(Incremental, AReplacedInputOrAChangedOutputRendersItsFrameAgain)
{
    const fs::path d = scratch("kage_incremental_read");
    std::ofstream(d / "plates.kage") << R"({"kage": 1, "nodes": {
 "c": {"type": "Checker", "params": {"width": 40, "height": 30, "size": 5}},
 "w": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "in.####.png"}}}})";
    ASSERT_EQ(runKage("render " + (d / "plates.kage").string() + " --frames 1-6 --output-dir " + (d / "plates").string(), d).code, 0);
    std::ofstream(d / "shot.kage") << R"({"kage": 1, "nodes": {
 "r": {"type": "Read", "params": {"file": "plates/in.####.png"}},
 "w": {"type": "Write", "inputs": {"in": "r"}, "params": {"file": "out.####.png"}}}})";
    const fs::path out = d / "out";
    const RenderRun first = render(d / "shot.kage", out, d, "--incremental --frames 1-6");
    ASSERT_EQ(first.outcome.code, 0) << first.outcome.err;
    ASSERT_EQ(first.rendered, span(1, 6));

    // Frame 3's plate becomes another drawing (a checker of another size, the same file name).
    std::ofstream(d / "other.kage") << R"({"kage": 1, "nodes": {
 "c": {"type": "Checker", "params": {"width": 40, "height": 30, "size": 3}},
 "w": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "in.0003.png"}}}})";
    ASSERT_EQ(runKage("render " + (d / "other.kage").string() + " --frames 1 --output-dir " + (d / "plates").string(), d).code, 0);
    // Frame 5's output loses bytes; frame 6's is deleted.
    fs::resize_file(out / frameName(5), fs::file_size(out / frameName(5)) - 1);
    fs::remove(out / frameName(6));
    const RenderRun second = render(d / "shot.kage", out, d, "--incremental --frames 1-6");
    ASSERT_EQ(second.outcome.code, 0) << second.outcome.err;
    EXPECT_EQ(second.rendered, (std::set<int>{3, 5, 6}));
    EXPECT_EQ(second.unchanged, (std::set<int>{1, 2, 4}));
    fs::remove_all(d);
}

// A render without --incremental into a folder that has a manifest keeps it true: otherwise a
// later incremental render of the first graph would take the second graph's frames for its own.
TEST(Incremental, APlainRenderKeepsAnExistingManifestTrue)
{
    const fs::path d = scratch("kage_incremental_plain");
    const fs::path out = d / "out";
    const std::string grey = R"(, [48, [0.2, 0.2, 0.2], "constant"])";
    std::ofstream(d / "a.kage") << keyedShot(grey);
    std::ofstream(d / "b.kage") << keyedShot(R"(, [10, [0.7, 0.7, 0.7], "constant"])");
    ASSERT_EQ(render(d / "a.kage", out, d, "--incremental --frames 1-20").outcome.code, 0);
    ASSERT_EQ(render(d / "b.kage", out, d, "--frames 1-20").outcome.code, 0);  // frames 10-20 differ now
    const RenderRun back = render(d / "a.kage", out, d, "--incremental --frames 1-20");
    ASSERT_EQ(back.outcome.code, 0) << back.outcome.err;
    EXPECT_EQ(back.rendered, span(10, 20));
    // A folder without a manifest gets none from a plain render.
    ASSERT_EQ(render(d / "a.kage", d / "plain", d, "--frames 1-2").outcome.code, 0);
    EXPECT_FALSE(fs::exists(d / "plain" / ".kage-manifest.json"));
    fs::remove_all(d);
}

// A manifest kage cannot read is one clear error naming it (exit 2), and nothing is rendered.
TEST(Incremental, AManifestKageCannotReadIsAnErrorNamingIt)
{
    const fs::path d = scratch("kage_incremental_bad");
    std::ofstream(d / "shot.kage") << keyedShot("");
    for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
             {"{not json", "is not JSON"},
             {R"({"files": {}})", "not a kage render manifest"},
             {R"({"kage_manifest": 99, "files": {}})", "from a newer kage"},
             {R"({"kage_manifest": 1, "files": {"out.0001.png": {"hash": 3}}})", "file 'out.0001.png'"}}) {
        SCOPED_TRACE(text);
        fs::remove_all(d / "out");
        fs::create_directories(d / "out");
        std::ofstream(d / "out" / ".kage-manifest.json") << text;
        const RenderRun r = render(d / "shot.kage", d / "out", d, "--incremental --frames 1-3");
        EXPECT_EQ(r.outcome.code, 2);
        EXPECT_TRUE(contains(r.outcome.err, (d / "out" / ".kage-manifest.json").string())) << r.outcome.err;
        EXPECT_TRUE(contains(r.outcome.err, message)) << r.outcome.err;
        EXPECT_FALSE(fs::exists(d / "out" / frameName(1)));
    }
    fs::remove_all(d);
}

// Reproducible output: every format kage writes is the same bytes rendered a second later, under
// another host name and in another time zone (what a farm node would differ in). `unshare --uts`
// gives the second render a host name of its own (the tests run as root, as CI does).
TEST(Incremental, AFramesBytesDependOnTheGraphAloneNotOnTimeOrHost)
{
    const fs::path d = scratch("kage_incremental_bytes");
    std::ofstream(d / "shot.kage") << R"({"kage": 1, "nodes": {
 "c": {"type": "Checker", "params": {"width": 64, "height": 48, "size": 4}},
 "png": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "f.####.png"}},
 "jpg": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "f.####.jpg"}},
 "tif": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "f.####.tif"}},
 "exr": {"type": "Write", "inputs": {"in": "c", "in2": "c"}, "params": {"file": "f.####.exr", "layers": "a,b"}},
 "sgi": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "f.####.sgi"}}}})";
    const std::string args = "render " + (d / "shot.kage").string() + " --frames 7 --output-dir ";
    ASSERT_EQ(runKage(args + (d / "a").string(), d, "TZ=UTC").code, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // another second in any header clock
    const Outcome other = runKage(args + (d / "b").string(), d, "TZ=Asia/Tokyo", "unshare --uts sh -c 'hostname kage-farm-node-7 && exec \"$0\" \"$@\"'");
    ASSERT_EQ(other.code, 0) << other.err;
    int compared = 0;
    for (const char* ext : {"png", "jpg", "tif", "exr", "sgi"}) {
        const std::string name = std::string("f.0007.") + ext;
        const std::string a = slurp(d / "a" / name), b = slurp(d / "b" / name);
        ASSERT_FALSE(a.empty()) << name;
        EXPECT_TRUE(a == b) << name << " differs between the two renders";
        EXPECT_FALSE(contains(a, "kage-farm-node-7") || contains(b, "kage-farm-node-7")) << name;
        ++compared;
    }
    EXPECT_EQ(compared, 5);
    fs::remove_all(d);
}
