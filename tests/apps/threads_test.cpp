// Threads change how fast a render goes, never what it writes: the example shot's graph rendered
// with --threads 1 and with --threads 2 gives the same files (byte for byte, or bit for bit in
// every pixel where OpenEXR stamps the time of writing).
#include <OpenImageIO/imageio.h>

#include "tests/apps/kage_process.h"

#include <gtest/gtest.h>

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
    for (const char* threads : {"1", "2"}) {
        const Outcome r = runKage("render " + (dir / "shot.kage").string() + " --threads " + threads + " --output-dir " + (dir / threads).string(), dir);
        ASSERT_EQ(r.code, 0) << r.err;
    }
    int compared = 0;
    for (const auto& e : fs::directory_iterator(dir / "1")) {
        std::string why;
        EXPECT_TRUE(sameImages(e.path(), dir / "2" / e.path().filename(), why)) << e.path().filename() << ": " << why;
        ++compared;
    }
    EXPECT_EQ(compared, 12);
    fs::remove_all(dir);
}
