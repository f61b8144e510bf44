// Output that cannot be hijacked, end to end: kage renders every format it writes into a folder
// where someone planted links at the temporary names kage used to use, a name at the length
// limit, and a folder holding a killed render's temporary file. (The full disk and the file-size
// limit, format by format, are in the catalogue: tests/apps/errors_test.cpp.)
#include <OpenImageIO/imageio.h>

#include "core/files.h"
#include "tests/apps/kage_process.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

using namespace kage_test;

namespace {

std::string graph(const std::string& nodes) { return "{\"kage\": 1, \"nodes\": {" + nodes + "}}\n"; }
const std::string checker = R"("c": {"type": "Checker", "params": {"width": 64, "height": 48, "size": 4}})";

// Every pixel of every part decodes.
bool readsWhole(const fs::path& p, int parts = 1)
{
    auto in = OIIO::ImageInput::open(p.string());
    if (!in) return false;
    for (int s = 0; s < parts; ++s) {
        if (!in->seek_subimage(s, 0)) return false;
        std::vector<float> px(size_t(in->spec().image_pixels()) * size_t(in->spec().nchannels));
        if (in->spec().width != 64 || !in->read_image(s, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, px.data())) return false;
    }
    return true;
}

struct Format {
    std::string ext, params;
    int parts = 1;
};
const std::vector<Format> formats{{".png", ""},
                                  {".jpg", ""},
                                  {".tif", ""},
                                  {".exr", ""},
                                  {".sgi", ""},
                                  {".exr", R"(, "layers": "a,b")", 2}};

std::string writeNode(const Format& f)
{
    const std::string inputs = f.parts == 2 ? R"({"in": "c", "in2": "c"})" : R"({"in": "c"})";
    return R"("write": {"type": "Write", "inputs": )" + inputs + R"(, "params": {"file": "out.####)" + f.ext + "\"" + f.params + "}}";
}

} // namespace

// The attack of issue 15: a link planted at the temporary file's name made kage truncate and
// overwrite the link's target. The old name was predictable (".out.0001.kage-tmp-<pid>.png"), so
// the shell plants one at it for the pid kage will have (exec keeps the shell's), for each
// format; kage must write its frame and leave the target alone.
TEST(Output, ALinkPlantedAtTheTemporaryNameIsNeverFollowed)
{
    for (const Format& f : formats) {
        SCOPED_TRACE(f.ext + f.params);
        const fs::path d = scratch("kage_output_link");
        fs::create_directories(d / "out");
        std::ofstream(d / "victim.txt") << "precious";
        std::ofstream(d / "g.kage") << graph(checker + ", " + writeNode(f));
        const std::string plant = "ln -s " + (d / "victim.txt").string() + " " + (d / "out").string() + "/.out.0001.kage-tmp-$$" + f.ext + " &&";
        const Outcome r = runKage("render " + (d / "g.kage").string() + " --frames 1 --output-dir " + (d / "out").string(), d, plant);
        EXPECT_EQ(r.code, 0) << r.err;
        EXPECT_EQ(slurp(d / "victim.txt"), "precious") << "the link's target was overwritten";
        EXPECT_TRUE(readsWhole(d / "out" / ("out.0001" + f.ext), f.parts));
        int temporaries = 0;
        for (const auto& e : fs::directory_iterator(d / "out")) temporaries += kage::isTemporaryName(e.path().filename().string());
        EXPECT_EQ(temporaries, 0);
        fs::remove_all(d);
    }
}

// A legal name of 255 bytes failed: its temporary's name was longer than the limit.
TEST(Output, AnOutputNameOfTheLengthLimitIsWritten)
{
    const fs::path d = scratch("kage_output_long");
    const std::string stem(246, 'a');  // + ".####.png": 255 bytes once the frame is in
    std::ofstream(d / "g.kage") << graph(checker + R"(, "write": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": ")" + stem + R"(.####.png"}})");
    const Outcome r = runKage("render " + (d / "g.kage").string() + " --frames 1-2 --output-dir " + (d / "out").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    ASSERT_EQ((stem + ".0001.png").size(), 255u);
    EXPECT_TRUE(readsWhole(d / "out" / (stem + ".0001.png")));
    EXPECT_TRUE(readsWhole(d / "out" / (stem + ".0002.png")));
    fs::remove_all(d);
}

// A render killed by SIGKILL leaves its temporary file; the next render into that folder removes
// it (its pid no longer runs on this host) and leaves another host's young one alone.
TEST(Output, ALaterRenderRemovesAKilledRendersTemporaryFile)
{
    const fs::path d = scratch("kage_output_stale");
    fs::create_directories(d / "out");
    std::ofstream(d / "g.kage") << graph(checker + R"(, "write": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "out.####.png"}})");
    // A killed render: kage stopped by SIGKILL while it writes, here as soon as a temporary file
    // shows in the folder (a 4096 x 4096 frame takes long enough to write to see it).
    std::ofstream(d / "big.kage") << graph(R"("c": {"type": "Checker", "params": {"width": 4096, "height": 4096, "size": 1}}, )"
                                           R"("write": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "big.####.png", "png_level": 9}})");
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::execl(KAGE_BINARY, KAGE_BINARY, "render", (d / "big.kage").c_str(), "--frames", "1", "--output-dir", (d / "out").c_str(), "--threads", "1",
                static_cast<char*>(nullptr));
        ::_exit(127);
    }
    std::string left;
    for (int i = 0; i < 3000 && left.empty(); ++i) {
        for (const auto& e : fs::directory_iterator(d / "out"))
            if (kage::isTemporaryName(e.path().filename().string())) left = e.path().filename().string();
        if (left.empty()) ::usleep(10000);
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    ASSERT_FALSE(left.empty()) << "no temporary file seen";
    ASSERT_TRUE(fs::exists(d / "out" / left));
    // Another host's, written a moment ago: not this host's to judge.
    std::string other = left;
    const size_t h = other.find(".kage-tmp-") + 10;
    other[h] = other[h] == '0' ? '1' : '0';
    std::ofstream(d / "out" / other) << "another host's write in progress";

    const Outcome r = runKage("render " + (d / "g.kage").string() + " --frames 1 --output-dir " + (d / "out").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(fs::exists(d / "out" / left)) << "the killed render's temporary file is still there";
    EXPECT_TRUE(fs::exists(d / "out" / other));
    EXPECT_TRUE(readsWhole(d / "out" / "out.0001.png"));
    fs::remove_all(d);
}

// Every format and pixel type kage writes passes its own check of the written file: a
// semi-transparent frame, which a reader that premultiplies on reading would change.
TEST(Output, EveryFormatAndTypeWritesASemiTransparentFramePastItsReadBack)
{
    const fs::path d = scratch("kage_output_alpha");
    const std::string constant = R"("c": {"type": "Constant", "params": {"color": [0.8, 0.4, 0.2], "alpha": 0.3, "width": 64, "height": 48}})";
    std::string writes;
    int n = 0;
    for (const char* f : {"png:uint8", "png:uint16", "jpg:uint8", "tif:uint8", "tif:uint16", "tif:float", "exr:half", "exr:float", "sgi:uint8", "sgi:uint16"}) {
        const std::string s = f, ext = s.substr(0, s.find(':')), type = s.substr(s.find(':') + 1);
        writes += R"(, "w)" + std::to_string(++n) + R"(": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": ")" + type + ".####." + ext +
                  R"(", "data_type": ")" + type + "\"}}";
    }
    writes += R"(, "layers": {"type": "Write", "inputs": {"in": "c", "in2": "c"}, "params": {"file": "layers.####.exr", "layers": "a,b"}})";
    std::ofstream(d / "g.kage") << graph(constant + writes);
    const Outcome r = runKage("render " + (d / "g.kage").string() + " --frames 1 --output-dir " + (d / "out").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    int files = 0;
    for (const auto& e : fs::directory_iterator(d / "out")) {
        ++files;
        EXPECT_TRUE(readsWhole(e.path(), e.path().filename().string().rfind("layers", 0) == 0 ? 2 : 1)) << e.path();
    }
    EXPECT_EQ(files, 11);
    fs::remove_all(d);
}

// What the one-file-one-write rule does not refuse: a file without a frame token rendered at one
// frame (a still), listed twice or not.
TEST(Output, AFileWithoutAFrameTokenIsWrittenOverOneFrame)
{
    const fs::path d = scratch("kage_output_still");
    std::ofstream(d / "g.kage") << graph(checker + R"(, "write": {"type": "Write", "inputs": {"in": "c"}, "params": {"file": "still.png"}})");
    for (const char* frames : {"3", "3,3"}) {
        const Outcome r = runKage("render " + (d / "g.kage").string() + " --frames " + frames + " --output-dir " + (d / "out").string(), d);
        EXPECT_EQ(r.code, 0) << frames << ": " << r.err;
        EXPECT_TRUE(readsWhole(d / "out" / "still.png"));
    }
    const Outcome r = runKage("render " + (d / "g.kage").string() + " --frames 3-4 --output-dir " + (d / "out").string(), d);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("no frame token"), std::string::npos) << r.err;
    fs::remove_all(d);
}

// A link at an output's own name is replaced by the frame, never followed: the rename that puts
// the checked file in place replaces the link itself, and its target is left alone (README,
// "Using the command line").
TEST(Output, ALinkAtTheOutputsNameIsReplacedNotFollowed)
{
    for (const Format& f : formats) {
        SCOPED_TRACE(f.ext + f.params);
        const fs::path d = scratch("kage_output_final_link");
        fs::create_directories(d / "out");
        std::ofstream(d / "victim.txt") << "precious";
        fs::create_symlink(d / "victim.txt", d / "out" / ("out.0001" + f.ext));
        std::ofstream(d / "g.kage") << graph(checker + ", " + writeNode(f));
        const Outcome r = runKage("render " + (d / "g.kage").string() + " --frames 1 --output-dir " + (d / "out").string(), d);
        EXPECT_EQ(r.code, 0) << r.err;
        EXPECT_EQ(slurp(d / "victim.txt"), "precious") << "the link's target was overwritten";
        EXPECT_FALSE(fs::is_symlink(d / "out" / ("out.0001" + f.ext)));
        EXPECT_TRUE(readsWhole(d / "out" / ("out.0001" + f.ext), f.parts));
        fs::remove_all(d);
    }
}

// Paths as the README gives them: a Read's file may be absolute or leave the graph's folder
// ("../plates/..."); a Write's relative file goes under --output-dir, an absolute one is
// written where it says whatever --output-dir is, and at --proxy too, under the same name (a
// proxy render through an absolute Write replaces the full frames with smaller ones).
TEST(Output, ReadsMayLeaveTheGraphsFolderAndAnAbsoluteWriteIgnoresTheOutputFolder)
{
    const fs::path d = scratch("kage_output_paths");
    fs::create_directories(d / "shot" / "graphs");
    fs::create_directories(d / "plates");
    {
        const std::string path = (d / "plates" / "p.png").string();
        auto out = OIIO::ImageOutput::create(path);
        OIIO::ImageSpec spec(64, 48, 4, OIIO::TypeDesc::UINT8);
        std::vector<unsigned char> px(size_t(64) * 48 * 4, 200);
        ASSERT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::UINT8, px.data()) && out->close());
    }
    const fs::path absolute = d / "abs" / "f.####.png";
    fs::create_directories(d / "abs");
    std::ofstream(d / "shot" / "graphs" / "g.kage") << graph(R"("up": {"type": "Read", "params": {"file": "../../plates/p.png"}},
 "abs": {"type": "Read", "params": {"file": ")" + (d / "plates" / "p.png").string() + R"("}},
 "m": {"type": "Merge", "inputs": {"A": "up", "B": "abs"}},
 "rel": {"type": "Write", "inputs": {"in": "m"}, "params": {"file": "r.####.png"}},
 "there": {"type": "Write", "inputs": {"in": "m"}, "params": {"file": ")" + absolute.string() + R"("}})");
    const Outcome r = runKage("render " + (d / "shot" / "graphs" / "g.kage").string() + " --frames 1 --output-dir " + (d / "od").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::exists(d / "od" / "r.0001.png"));
    EXPECT_FALSE(fs::exists(d / "od" / "f.0001.png"));
    EXPECT_TRUE(readsWhole(d / "abs" / "f.0001.png"));
    const Outcome proxy = runKage("render " + (d / "shot" / "graphs" / "g.kage").string() + " --frames 1 --proxy 2 --output-dir " + (d / "od2").string(), d);
    ASSERT_EQ(proxy.code, 0) << proxy.err;
    auto in = OIIO::ImageInput::open((d / "abs" / "f.0001.png").string());
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().width, 32) << "the proxy frame replaced the full one at the absolute path";
    EXPECT_TRUE(fs::exists(d / "od2" / "r.0001.png"));
    fs::remove_all(d);
}
