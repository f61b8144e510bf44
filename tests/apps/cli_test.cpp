// The kage command line end to end: the example shot renders, bad input gets one clear error and
// the documented exit code (0 done, 1 a frame failed, 2 usage or graph error).
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {

struct Outcome {
    int code = -1;
    std::string out;  // stdout and stderr together
};

Outcome run(const std::string& args, const std::string& binary = KAGE_BINARY)
{
    const std::string cmd = binary + " " + args + " 2>&1";
    Outcome r;
    FILE* p = popen(cmd.c_str(), "r");
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A copy of the example shot with a short generated sequence beside it, in a folder of its own.
class Cli : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        shot = fs::temp_directory_path() / ("kage_cli_" + std::to_string(::getpid()));
        fs::create_directories(shot);
        fs::copy_file(fs::path(KAGE_SOURCE_DIR) / "examples" / "shot.kage", shot / "shot.kage");
        const std::string gen = std::string(KAGE_MAKE_CHARACTER) + " " + (shot / "frames").string() + " --frames 4 > /dev/null";
        ASSERT_EQ(std::system(gen.c_str()), 0);
    }
    static void TearDownTestSuite() { fs::remove_all(shot); }
    std::string graph() const { return (shot / "shot.kage").string(); }
    std::string out(const std::string& name) const { return (shot / name).string(); }
    static fs::path shot;
};
fs::path Cli::shot;

} // namespace

TEST_F(Cli, RendersTheExampleShotsThreeLayersForEveryFrame)
{
    const Outcome r = run("render " + graph() + " --output-dir " + out("render"));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_TRUE(contains(r.out, "rendered 4 frames")) << r.out;
    for (int f = 1; f <= 4; ++f)
        for (const std::string layer : {"character", "shadow", "preview"}) {
            char name[64];
            std::snprintf(name, sizeof name, "%s.%04d.png", layer.c_str(), f);
            EXPECT_TRUE(fs::exists(shot / "render" / name)) << name;
        }
    auto in = OIIO::ImageInput::open(out("render/layers.0004.exr"));
    ASSERT_TRUE(in);
    int parts = 0;
    while (in->seek_subimage(parts, 0)) ++parts;
    EXPECT_EQ(parts, 3);
    // No temporary file is left behind.
    for (const auto& e : fs::directory_iterator(shot / "render")) EXPECT_FALSE(contains(e.path().string(), "kage-tmp")) << e.path();
}

TEST_F(Cli, SetReachesAPromotedShadowParameter)
{
    ASSERT_EQ(run("render " + graph() + " --frames 1 --output-dir " + out("a")).code, 0);
    const Outcome r = run("render " + graph() + " --frames 1 --set shadow.light_azimuth=60 --set shadow.opacity=1 --output-dir " + out("b"));
    ASSERT_EQ(r.code, 0) << r.out;
    std::ifstream a(out("a/shadow.0001.png"), std::ios::binary), b(out("b/shadow.0001.png"), std::ios::binary);
    const std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_FALSE(sa.empty());
    EXPECT_NE(sa, sb);
}

TEST_F(Cli, ProxyRendersWriteImagesTwoOrFourTimesSmaller)
{
    ASSERT_EQ(run("render " + graph() + " --frames 1 --output-dir " + out("full")).code, 0);
    for (int f : {2, 4}) {
        const std::string dir = "proxy" + std::to_string(f);
        const Outcome r = run("render " + graph() + " --frames 1 --proxy " + std::to_string(f) + " --output-dir " + out(dir));
        ASSERT_EQ(r.code, 0) << r.out;
        auto full = OIIO::ImageInput::open(out("full/preview.0001.png")), proxy = OIIO::ImageInput::open(out(dir + "/preview.0001.png"));
        ASSERT_TRUE(full && proxy);
        EXPECT_EQ(proxy->spec().width, (full->spec().width + f - 1) / f);
        EXPECT_EQ(proxy->spec().height, (full->spec().height + f - 1) / f);
    }
    const Outcome bad = run("render " + graph() + " --frames 1 --proxy 3 --output-dir " + out("proxy3"));
    EXPECT_EQ(bad.code, 2);
    EXPECT_TRUE(contains(bad.out, "--proxy")) << bad.out;
}

TEST_F(Cli, AFailedFrameExitsOneAndSkipBadFramesRendersTheRest)
{
    Outcome r = run("render " + graph() + " --frames 1,9,2 --output-dir " + out("fail"));
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_TRUE(contains(r.out, "frame 9")) << r.out;
    EXPECT_TRUE(fs::exists(out("fail/preview.0001.png")));
    EXPECT_FALSE(fs::exists(out("fail/preview.0002.png")));  // stopped at the failure
    r = run("render " + graph() + " --frames 1,9,2 --skip-bad-frames --output-dir " + out("skip"));
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_TRUE(fs::exists(out("skip/preview.0002.png")));
    EXPECT_FALSE(fs::exists(out("skip/preview.0009.png")));
    EXPECT_TRUE(contains(r.out, "1 failed")) << r.out;
}

// Frames are worked on side by side (two by default, up to four here: all of frames 2-4 are
// encoding while frame 1 is), but a frame whose write fails still stops the render before any file
// of a later frame is in place, and what the later frames had encoded is removed.
TEST_F(Cli, AFailedWriteStopsTheRenderBeforeTheNextFrameIsWritten)
{
    for (const std::string inFlight : {"", " --frames-in-flight 4"}) {
        const std::string dir = "wfail" + std::to_string(inFlight.size());
        fs::create_directories(out(dir + "/preview.0002.png"));  // a folder where frame 2 goes
        const Outcome r = run("render " + graph() + " --frames 1-4 --output-dir " + out(dir) + inFlight);
        EXPECT_EQ(r.code, 1) << r.out;
        EXPECT_TRUE(contains(r.out, "frame 2 failed")) << r.out;
        EXPECT_FALSE(contains(r.out, "frame 3")) << r.out;  // reported as never begun
        EXPECT_TRUE(fs::exists(out(dir + "/preview.0001.png")));
        for (const char* later : {"character.0002.png", "character.0003.png", "shadow.0003.png", "preview.0003.png", "layers.0003.exr",
                                  "preview.0004.png", "layers.0004.exr"})
            EXPECT_FALSE(fs::exists(out(dir + "/" + later))) << inFlight << ": " << later;
        for (const auto& e : fs::directory_iterator(out(dir))) EXPECT_FALSE(contains(e.path().string(), "kage-tmp")) << e.path();
    }
}

// The same for a frame that fails as it evaluates (its drawing is missing) while the frames after
// it are already in flight.
TEST_F(Cli, AFrameFailingToEvaluateStopsTheFramesInFlightAfterIt)
{
    const Outcome r = run("render " + graph() + " --frames 1,2,9,3,4 --frames-in-flight 4 --output-dir " + out("efail"));
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_TRUE(contains(r.out, "frame 9")) << r.out;
    EXPECT_TRUE(fs::exists(out("efail/preview.0001.png")));
    EXPECT_TRUE(fs::exists(out("efail/layers.0002.exr")));
    for (const char* later : {"preview.0003.png", "layers.0003.exr", "character.0004.png", "preview.0004.png"})
        EXPECT_FALSE(fs::exists(out(std::string("efail/") + later))) << later;
    for (const auto& e : fs::directory_iterator(out("efail"))) EXPECT_FALSE(contains(e.path().string(), "kage-tmp")) << e.path();
}

TEST_F(Cli, FramesInFlightOutsideOneToEightIsAUsageError)
{
    for (const char* n : {"0", "9", "-1", "two"}) {
        const Outcome r = run("render " + graph() + " --frames 1 --frames-in-flight " + n + " --output-dir " + out("bad-in-flight"));
        EXPECT_EQ(r.code, 2) << n << ": " << r.out;
        EXPECT_TRUE(contains(r.out, "--frames-in-flight")) << r.out;
        EXPECT_FALSE(fs::exists(out("bad-in-flight/preview.0001.png"))) << n;
    }
}

TEST_F(Cli, JsonProgressIsOneObjectALine)
{
    const Outcome r = run("render " + graph() + " --frames 1-2 --json --output-dir " + out("json"));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_TRUE(contains(r.out, "{\"done\":1,\"event\":\"frame\"")) << r.out;
    EXPECT_TRUE(contains(r.out, "\"event\":\"summary\"")) << r.out;
    EXPECT_TRUE(contains(r.out, "\"failed\":0")) << r.out;
    // the summary says where the time went: every node computed, with its own seconds
    const std::string last = r.out.substr(r.out.rfind("{\"cache_budget_bytes"));
    const nlohmann::json summary = nlohmann::json::parse(last);
    const nlohmann::json& nodes = summary.at("node_seconds");
    ASSERT_TRUE(nodes.is_object()) << last;
    double total = 0;
    for (const auto& [node, seconds] : nodes.items()) {
        EXPECT_GE(seconds.get<double>(), 0.0) << node;
        total += seconds.get<double>();
    }
    EXPECT_TRUE(nodes.contains("character")) << last;
    EXPECT_TRUE(nodes.contains("shadow/project")) << last;
    EXPECT_GT(total, 0.0);
    EXPECT_LT(total, summary.at("seconds").get<double>());  // own times, inputs not counted twice
    // the Write nodes are not computed: their encoding and writing has its own entry
    const nlohmann::json& writes = summary.at("write_seconds");
    EXPECT_FALSE(nodes.contains("write_preview")) << last;
    ASSERT_TRUE(writes.contains("write_preview")) << last;
    EXPECT_GT(writes.at("write_preview").get<double>(), 0.0);
    for (const auto& [node, seconds] : writes.items()) EXPECT_FALSE(nodes.contains(node)) << node;
}

TEST_F(Cli, UsageErrorsExitTwoAndNameWhatIsWrong)
{
    struct Case {
        std::string args, mentions;
    };
    const std::vector<Case> cases{
        {"render " + graph() + " --frames 10-1x0", "10-1x0"},
        {"render " + graph() + " --set nosuch.param=1", "nosuch"},
        {"render " + graph() + " --set shadow.ligth_azimuth=1", "did you mean 'light_azimuth'"},
        {"render " + graph() + " --set shadow.blur_sigma=-1", "blur_sigma"},
        {"render " + graph() + " --threads -3", "--threads"},
        {"render /no/such/graph.kage", "/no/such/graph.kage"},
        {"frobnicate", "frobnicate"},
        {"render", "graph"},
        {"nodes NoSuchNode", "NoSuchNode"},
    };
    for (const Case& c : cases) {
        const Outcome r = run(c.args);
        EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
        EXPECT_TRUE(contains(r.out, c.mentions)) << c.args << "\n" << r.out;
    }
}

TEST_F(Cli, ValidateReportsFileLineAndColumn)
{
    EXPECT_EQ(run("validate " + graph()).code, 0);
    const fs::path bad = shot / "bad.kage";
    std::ofstream(bad) << "{\n  \"kage\": 1,\n  \"nodes\": {\n    \"a\": {\"type\": \"Blurr\"}\n  }\n}\n";
    const Outcome r = run("validate " + bad.string());
    EXPECT_EQ(r.code, 2);
    EXPECT_TRUE(contains(r.out, bad.string() + ":4:")) << r.out;
    EXPECT_TRUE(contains(r.out, "unknown node type 'Blurr'")) << r.out;
    EXPECT_TRUE(contains(r.out, "did you mean 'Blur'")) << r.out;
}

TEST_F(Cli, InfoAndNodesDescribeTheGraphAndTheRegistry)
{
    Outcome r = run("info " + graph());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_TRUE(contains(r.out, "shadow.light_azimuth = keyed")) << r.out;
    EXPECT_TRUE(contains(r.out, "shadow.ground_row = auto")) << r.out;
    EXPECT_TRUE(contains(r.out, "character -> shadow.source")) << r.out;
    r = run("nodes");
    ASSERT_EQ(r.code, 0);
    for (const std::string t : {"Read", "AlphaSimplify", "ShadowMapProject", "Blur", "Composite", "Write", "Shadow (version"})
        EXPECT_TRUE(contains(r.out, t)) << t;
    r = run("nodes Blur");
    EXPECT_TRUE(contains(r.out, "sigma (float, pixels, default 0")) << r.out;
    EXPECT_EQ(run("--help").code, 0);
    EXPECT_EQ(run("render --help").code, 0);
}

TEST(Docs, NodesMarkdownIsCurrent)
{
    const Outcome r = run("nodes --markdown");
    ASSERT_EQ(r.code, 0);
    std::ifstream in(fs::path(KAGE_SOURCE_DIR) / "docs" / "nodes.md");
    const std::string doc((std::istreambuf_iterator<char>(in)), {});
    EXPECT_EQ(r.out, doc) << "regenerate docs/nodes.md with: kage nodes --markdown > docs/nodes.md";
    // And it renders: every row of a table has the cells its header has. A '|' that is not
    // escaped (an enum's choices, a doc line) starts a cell of its own and shifts the rest.
    const auto cells = [](const std::string& row) {
        int pipes = 0;
        for (size_t i = 0; i < row.size(); ++i) pipes += row[i] == '|' && (i == 0 || row[i - 1] != '\\');
        return pipes - 1;
    };
    std::istringstream lines(doc);
    int header = 0, rows = 0;
    for (std::string line; std::getline(lines, line);) {
        if (line.empty() || line[0] != '|') {
            header = 0;
            continue;
        }
        if (!header) header = cells(line);
        else EXPECT_EQ(cells(line), header) << line;
        ++rows;
    }
    EXPECT_GT(rows, 100) << "the parameter tables";
}

// The example generator's arguments are checked as kage's are: --help prints its usage (and makes
// no folder called --help), a number with junk after it or out of range, an option without its
// value and a missing OUTDIR are each one message naming it and exit 2, with nothing drawn.
TEST_F(Cli, TheExampleCharactersArgumentsAreChecked)
{
    const fs::path dir = shot / "generated";
    const Outcome help = run("--help", KAGE_MAKE_CHARACTER);
    EXPECT_EQ(help.code, 0) << help.out;
    EXPECT_TRUE(contains(help.out, "OUTDIR")) << help.out;
    EXPECT_FALSE(fs::exists("--help"));
    for (const auto& [args, words] : std::vector<std::pair<std::string, std::string>>{
             {dir.string() + " --frames 12abc", "--frames"},
             {dir.string() + " --width 0", "--width"},
             {dir.string() + " --frames", "--frames"},
             {dir.string() + " --size 5000", "--size"},
             {"--frames 2", "OUTDIR"},
         }) {
        const Outcome r = run(args, KAGE_MAKE_CHARACTER);
        EXPECT_EQ(r.code, 2) << args << ": " << r.out;
        EXPECT_TRUE(contains(r.out, words)) << args << ": " << r.out;
        EXPECT_FALSE(fs::exists(dir)) << args;
    }
    const Outcome ok = run(dir.string() + " --frames 2 --width 64 --height 48 --name far --size 84 --start 45", KAGE_MAKE_CHARACTER);
    EXPECT_EQ(ok.code, 0) << ok.out;
    EXPECT_TRUE(fs::exists(dir / "far.0002.png"));
    EXPECT_FALSE(fs::exists(dir / "far.0003.png"));
}
