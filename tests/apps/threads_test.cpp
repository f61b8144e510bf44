// Threads change how fast a render goes, never what it writes: the example shot's graph rendered
// with --threads 1, with --threads 2, with one frame at a time and with up to 8 frames in flight,
// gives the same files, byte for byte.
#include <OpenImageIO/imageio.h>

#include "core/image_io.h"
#include "graph/testing.h"
#include "tests/apps/kage_process.h"

#include <gtest/gtest.h>

#include <map>

using namespace kage_test;

TEST(Threads, OneAndTwoThreadsWriteIdenticalFiles)
{
    const fs::path dir = scratch("kage_threads");
    const std::string gen = std::string(KAGE_MAKE_CHARACTER) + " " + (dir / "frames").string() + " --frames 4 --width 320 --height 180 > /dev/null";
    ASSERT_EQ(std::system(gen.c_str()), 0);
    std::ofstream(dir / "shot.kage") << R"({"kage": 1, "nodes": {
 "background": {"type": "Constant", "params": {"color": [0.5, 0.5, 0.5], "width": 320, "height": 180}},
 "character": {"type": "Read", "params": {"file": "frames/walk.####.png"}},
 "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
            "params": {"blur_sigma": 2.0, "simplify_sigma": 1.5, "opacity": 0.6, "map_resolution": 512,
                       "light_azimuth": {"keys": [[1, -40, "smooth"], [4, 40, "linear"]]}}},
 "shadow_over_background": {"type": "Composite", "inputs": {"A": "shadow", "B": "background"}},
 "preview": {"type": "Composite", "inputs": {"A": "character", "B": "shadow_over_background"}},
 "write_preview": {"type": "Write", "inputs": {"in": "preview"}, "params": {"file": "preview.####.png"}},
 "write_shadow": {"type": "Write", "inputs": {"in": "shadow"}, "params": {"file": "shadow.####.tif", "data_type": "float"}},
 "write_layers": {"type": "Write", "inputs": {"in": "character", "in2": "shadow", "in3": "preview"},
                  "params": {"file": "layers.####.exr", "layers": "character,shadow,preview", "data_type": "float"}}
}})";
    const std::map<std::string, std::string> runs = {{"1", "--threads 1"},
                                                     {"2", "--threads 2"},
                                                     {"2-serial", "--threads 2 --no-overlap-encode"},
                                                     {"2-overlap", "--threads 2 --overlap-encode"},
                                                     {"2-in-flight-1", "--threads 2 --frames-in-flight 1"},
                                                     {"2-in-flight-4", "--threads 2 --frames-in-flight 4"},
                                                     {"2-in-flight-8", "--threads 2 --frames-in-flight 8"}};
    for (const auto& [out, flags] : runs) {
        const Outcome r = runKage("render " + (dir / "shot.kage").string() + " " + flags + " --output-dir " + (dir / out).string(), dir);
        ASSERT_EQ(r.code, 0) << flags << ": " << r.err;
    }
    for (const char* other : {"2", "2-serial", "2-overlap", "2-in-flight-1", "2-in-flight-4", "2-in-flight-8"}) {
        int compared = 0;
        for (const auto& e : fs::directory_iterator(dir / "1")) {
            // Byte for byte: a frame's bytes depend on its pixels and parameters alone.
            EXPECT_TRUE(slurp(e.path()) == slurp(dir / other / e.path().filename())) << other << "/" << e.path().filename();
            ++compared;
        }
        EXPECT_EQ(compared, 12);
    }
    fs::remove_all(dir);
}

// A render in which a frame reads what an earlier frame writes (feedback through files: each
// frame is the one before at half brightness) works on one frame at a time, whatever
// --frames-in-flight says: each frame sees the file the frame before it has just put in place,
// not the stale one that was there when the render began.
TEST(Threads, AFrameReadingAnEarlierFramesFileWaitsForIt)
{
    const fs::path dir = scratch("kage_feedback");
    const auto grey = [](float v) { return kage::testing::filled(16, 8, {0, 0, 16, 8}, v, v, v, 1.0f); };
    const auto file = [&](int f) { return (dir / ("feed." + std::to_string(10000 + f).substr(1) + ".exr")).string(); };
    const kage::Image seed = grey(0.8f), stale = grey(1.0f);  // written as half floats: within 1e-3
    kage::writeImage(file(0), {{"", &seed}});
    for (int f = 1; f <= 6; ++f) kage::writeImage(file(f), {{"", &stale}});
    std::ofstream(dir / "feedback.kage") << R"({"kage": 1, "nodes": {
 "previous": {"type": "Read", "params": {"file": "feed.####.exr", "frame_offset": -1}},
 "half": {"type": "Grade", "inputs": {"in": "previous"}, "params": {"multiply": [0.5, 0.5, 0.5]}},
 "write": {"type": "Write", "inputs": {"in": "half"}, "params": {"file": "feed.####.exr", "data_type": "float"}}
}})";
    const Outcome r = runKage("render " + (dir / "feedback.kage").string() + " --frames 1-6 --frames-in-flight 4 --output-dir " + dir.string(), dir);
    ASSERT_EQ(r.code, 0) << r.err;
    float expected = 0.8f;
    for (int f = 1; f <= 6; ++f) {
        expected *= 0.5f;
        const kage::Image img = kage::readImage(file(f));
        EXPECT_NEAR(img.pixel(4, 4)[0], expected, expected * 1e-3) << "frame " << f;
    }
    fs::remove_all(dir);
}

// The same feedback with only the seed there when the render starts: the files the frames read
// do not exist yet, so which frame writes them cannot be matched. A frame whose input is missing
// (the Read's missing frame an error, as by default) or held (missing: hold lists the file it
// holds for) still waits for the frames before it, and the chain comes out as it does one frame
// at a time.
TEST(Threads, AFrameReadingAFileAnEarlierFrameCreatesWaitsForIt)
{
    for (const std::string missing : {"error", "hold"}) {
        const fs::path dir = scratch("kage_feedback_" + missing);
        const auto file = [&](int f) { return (dir / ("feed." + std::to_string(10000 + f).substr(1) + ".exr")).string(); };
        const kage::Image seed = kage::testing::filled(16, 8, {0, 0, 16, 8}, 0.8f, 0.8f, 0.8f, 1.0f);
        kage::writeImage(file(0), {{"", &seed}});
        std::ofstream(dir / "feedback.kage") << R"({"kage": 1, "nodes": {
 "previous": {"type": "Read", "params": {"file": "feed.####.exr", "frame_offset": -1, "missing": ")" << missing << R"("}},
 "half": {"type": "Grade", "inputs": {"in": "previous"}, "params": {"multiply": [0.5, 0.5, 0.5]}},
 "write": {"type": "Write", "inputs": {"in": "half"}, "params": {"file": "feed.####.exr", "data_type": "float"}}
}})";
        const Outcome r = runKage("render " + (dir / "feedback.kage").string() + " --frames 1-6 --frames-in-flight 4 --output-dir " + dir.string(), dir);
        ASSERT_EQ(r.code, 0) << missing << ": " << r.err;
        float expected = 0.8f;
        for (int f = 1; f <= 6; ++f) {
            expected *= 0.5f;
            const kage::Image img = kage::readImage(file(f));
            EXPECT_NEAR(img.pixel(4, 4)[0], expected, expected * 1e-3) << missing << ", frame " << f;
        }
        fs::remove_all(dir);
    }
}
