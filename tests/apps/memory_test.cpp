// Memory that holds, end to end: over a long sequence the cache stays within its --cache-mb budget
// and the process's peak memory stays flat instead of growing with the frame count; a tiny budget
// changes how often results are recomputed, never the pixels (compared bit for bit; only the time
// stamp in the EXR header may differ).
#include <OpenImageIO/imageio.h>

#include "tests/apps/kage_process.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

using namespace kage_test;
using json = nlohmann::json;

namespace {

// The example shot's graph (shadow group, composites, a PNG and a multi-part EXR written a frame)
// over 300 frames of 64 x 48, small enough to render in a few seconds, and over 8 of 320 x 180.
class Memory : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        dir = scratch("kage_memory");
        makeShot("shot.kage", "frames", 64, 48, 300);
        makeShot("big.kage", "big", 320, 180, 8);
        // a cycle: frame 7 is frame 1's drawing again
        makeShot("cycle.kage", "cycle", 320, 180, 6);
        fs::copy_file(dir / "cycle" / "walk.0001.png", dir / "cycle" / "walk.0007.png");
    }
    static void makeShot(const std::string& graph, const std::string& frames, int w, int h, int count)
    {
        const std::string gen = std::string(KAGE_MAKE_CHARACTER) + " " + (dir / frames).string() + " --frames " + std::to_string(count) +
                                " --width " + std::to_string(w) + " --height " + std::to_string(h) + " > /dev/null";
        ASSERT_EQ(std::system(gen.c_str()), 0);
        std::ofstream(dir / graph) << R"({"kage": 1, "nodes": {
 "background": {"type": "Constant", "params": {"color": [0.5, 0.5, 0.5], "width": )" << w << R"(, "height": )" << h << R"(}},
 "character": {"type": "Read", "params": {"file": ")" << frames << R"(/walk.####.png"}},
 "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
            "params": {"blur_sigma": 1.0, "map_resolution": 128, "simplify_sigma": 1.0, "opacity": 0.6}},
 "shadow_over_background": {"type": "Composite", "inputs": {"A": "shadow", "B": "background"}},
 "preview": {"type": "Composite", "inputs": {"A": "character", "B": "shadow_over_background"}},
 "write_preview": {"type": "Write", "inputs": {"in": "preview"}, "params": {"file": "preview.####.png"}},
 "write_layers": {"type": "Write", "inputs": {"in": "character", "in2": "shadow", "in3": "preview"},
                  "params": {"file": "layers.####.exr", "layers": "character,shadow,preview"}}
}})";
    }
    static void TearDownTestSuite() { fs::remove_all(dir); }

    // The --json summary of a render.
    static json render(const std::string& args, const std::string& outName, const std::string& graph = "shot.kage")
    {
        // Under AddressSanitizer freed memory is held in a quarantine of up to 256 MiB, which would
        // grow the peak with the frame count whatever kage does; these runs go without it (leak
        // detection stays on).
        const Outcome r = runKage("render " + (dir / graph).string() + " --json --output-dir " + (dir / outName).string() + " " + args, dir,
                                  "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}quarantine_size_mb=0\"");
        EXPECT_EQ(r.code, 0) << r.err;
        std::istringstream is(r.out);
        std::string line;
        json summary;
        while (std::getline(is, line)) {
            const json j = json::parse(line, nullptr, false);
            if (!j.is_discarded() && j.value("event", "") == "summary") summary = j;
        }
        EXPECT_FALSE(summary.is_null()) << r.out;
        return summary;
    }

    // Compares every file of render `a` with render `b`'s of its name (pixels, bit for bit);
    // returns how many there were.
    static int compareRenders(const std::string& a, const std::string& b)
    {
        int compared = 0;
        for (const auto& e : fs::directory_iterator(dir / a)) {
            const fs::path other = dir / b / e.path().filename();
            std::string why;
            EXPECT_TRUE(fs::exists(other)) << other;
            EXPECT_TRUE(fs::exists(other) && sameImages(e.path(), other, why)) << e.path().filename() << " differs in " << b << ": " << why;
            ++compared;
        }
        return compared;
    }

    static fs::path dir;
};
fs::path Memory::dir;

} // namespace

TEST_F(Memory, ALongSequenceStaysWithinTheCacheBudgetAndPeakMemoryIsFlat)
{
    const size_t budget = size_t(4) << 20;
    // Without the cache plan, so that results stay until the budget is full (the plan would drop
    // each frame's results before the cache came near it: the next test).
    const json shortRun = render("--frames 1-30 --cache-mb 4 --no-plan-cache", "short");
    const json longRun = render("--frames 1-300 --cache-mb 4 --no-plan-cache", "long");
    ASSERT_FALSE(shortRun.is_null() || longRun.is_null());
    EXPECT_EQ(longRun["frames"].get<int>(), 300);
    EXPECT_EQ(longRun["cache_budget_bytes"].get<size_t>(), budget);
    // The cache was used to its budget and never beyond it.
    EXPECT_LE(longRun["cache_peak_bytes"].get<size_t>(), budget);
    EXPECT_GT(longRun["cache_peak_bytes"].get<size_t>(), budget / 2);
    // Ten times the frames, not more memory: a leak of even 60 KB a frame (one 64 x 48 float
    // image) would add 16 MiB over the 270 extra frames.
    const size_t peak30 = shortRun["peak_rss_bytes"].get<size_t>(), peak300 = longRun["peak_rss_bytes"].get<size_t>();
    EXPECT_GT(peak30, 0u);
    EXPECT_LT(peak300, peak30 + (size_t(16) << 20)) << "peak RSS " << (peak30 >> 20) << " MiB for 30 frames, " << (peak300 >> 20) << " MiB for 300";
    RecordProperty("peak_rss_30_frames", std::to_string(peak30));
    RecordProperty("peak_rss_300_frames", std::to_string(peak300));
}

TEST_F(Memory, ATinyBudgetGivesTheSamePixels)
{
    // 320 x 180: an image is 0.9 MiB, so a 1 MiB cache holds about one.
    const json normal = render("--frames 1-8", "normal", "big.kage");
    const json tiny = render("--frames 1-8 --cache-mb 1", "tiny", "big.kage");
    ASSERT_FALSE(normal.is_null() || tiny.is_null());
    // The tiny budget really did change the caching: results were evicted and computed again.
    EXPECT_LE(tiny["cache_peak_bytes"].get<size_t>(), size_t(1) << 20);
    EXPECT_GT(tiny["cache_misses"].get<int>(), normal["cache_misses"].get<int>());
    EXPECT_EQ(compareRenders("normal", "tiny"), 16);
}

// Frames in flight take memory only within the budget (FrameLoop::roomForAnother): the first
// frame renders alone and measures what a frame takes (pixel_memory's peak in use); another
// starts only while what is in use and one frame more fit. With room for many frames, four are
// in flight; with a 1 MiB budget, less than one frame's pixels at 320 x 180, one at a time. The
// files are the same either way. (The pixels are counted under the sanitizers too.)
TEST_F(Memory, FramesInFlightStayWithinTheBudget)
{
    const json roomy = render("--frames 1-8 --frames-in-flight 4 --cache-mb 256", "roomy", "big.kage");
    const json tight = render("--frames 1-8 --frames-in-flight 4 --cache-mb 1", "tight", "big.kage");
    ASSERT_FALSE(roomy.is_null() || tight.is_null());
    EXPECT_EQ(roomy["most_frames_in_flight"].get<int>(), 4);
    EXPECT_EQ(tight["most_frames_in_flight"].get<int>(), 1);
    EXPECT_EQ(compareRenders("roomy", "tight"), 16);
}

// The cache plan (kage render's default): results no later frame needs are dropped after their
// frame, so the cache holds about two frames' work instead of growing to the budget (and one more
// a frame in flight beyond the first), and what a later frame does need (frame 1's drawing, back
// at frame 7; the constant background) is still found: exactly the hits of a cache that keeps
// everything, whether the frames render one at a time or two in flight.
TEST_F(Memory, ThePlannedCacheKeepsWhatALaterFrameNeedsAndDropsTheRest)
{
    const json planned = render("--frames 1-7 --frames-in-flight 1", "planned", "cycle.kage");
    const json inFlight = render("--frames 1-7 --frames-in-flight 2", "in-flight", "cycle.kage");
    ASSERT_FALSE(inFlight.is_null());
    // Two frames that need one result at once compute it once (graph/evaluator.cpp, Computing).
    EXPECT_EQ(inFlight["cache_misses"].get<int>(), planned["cache_misses"].get<int>());
    EXPECT_EQ(inFlight["cache_hits"].get<int>(), planned["cache_hits"].get<int>());
    const json kept = render("--frames 1-7 --no-plan-cache", "kept", "cycle.kage");
    ASSERT_FALSE(planned.is_null() || kept.is_null());
    EXPECT_EQ(planned["cache_hits"].get<int>(), kept["cache_hits"].get<int>());
    EXPECT_EQ(planned["cache_misses"].get<int>(), kept["cache_misses"].get<int>());
    // frame 7 computed nothing: the misses are those of frames 1-6
    const json six = render("--frames 1-6 --no-plan-cache", "six", "cycle.kage");
    ASSERT_FALSE(six.is_null());
    EXPECT_EQ(planned["cache_misses"].get<int>(), six["cache_misses"].get<int>());
    // seven frames' results kept, against the last two frames' and frame 1's
    const size_t plannedPeak = planned["cache_peak_bytes"].get<size_t>(), keptPeak = kept["cache_peak_bytes"].get<size_t>();
    EXPECT_LT(plannedPeak, keptPeak / 2) << "planned " << plannedPeak << " bytes, kept " << keptPeak;
    // In flight, three frames' results and frame 1's: 4/7 of keeping all seven, and some slack
    // for frames of different sizes.
    const size_t inFlightPeak = inFlight["cache_peak_bytes"].get<size_t>();
    EXPECT_LT(inFlightPeak, keptPeak * 6 / 10) << "two in flight " << inFlightPeak << " bytes, kept " << keptPeak;
    RecordProperty("cache_peak_planned", std::to_string(plannedPeak));
    RecordProperty("cache_peak_kept", std::to_string(keptPeak));
    std::string why;
    EXPECT_TRUE(sameImages(dir / "planned" / "preview.0007.png", dir / "kept" / "preview.0007.png", why)) << why;
    EXPECT_TRUE(sameImages(dir / "planned" / "preview.0001.png", dir / "planned" / "preview.0007.png", why)) << why;
}

// The memory one frame takes (README, "Memory"): a Read holds its image at the render's
// resolution (16 bytes a pixel) and one band of the file's rows, never the file at full size. A
// 16384 x 16384 PNG (4 GiB as float RGBA) at --proxy 4 --cache-mb 64 is a 4096 x 4096 image of
// 256 MiB: the whole render stays under 1 GiB (it took 9 GB when the file was read whole first).
TEST_F(Memory, AHugeFileAtAProxyIsReadAtTheProxysSize)
{
    const int size = 16384;
    {
        // Written a row at a time at zlib level 1: a disc of colour on transparent black.
        const std::string path = (dir / "huge.png").string();
        auto out = OIIO::ImageOutput::create(path);
        OIIO::ImageSpec spec(size, size, 4, OIIO::TypeDesc::UINT8);
        spec.attribute("png:compressionLevel", 1);
        ASSERT_TRUE(out && out->open(path, spec));
        std::vector<unsigned char> row(size_t(size) * 4);
        for (int y = 0; y < size; ++y) {
            const double dy = y - size / 2.0;
            for (int x = 0; x < size; ++x) {
                const double dx = x - size / 2.0;
                const bool in = dx * dx + dy * dy < 0.16 * size * size;
                for (int c = 0; c < 4; ++c) row[size_t(x) * 4 + size_t(c)] = in ? (c == 3 ? 255 : 60 * (c + 1)) : 0;
            }
            ASSERT_TRUE(out->write_scanline(y, 0, OIIO::TypeDesc::UINT8, row.data()));
        }
        ASSERT_TRUE(out->close());
    }
    std::ofstream(dir / "huge.kage") << R"({"kage": 1, "nodes": {
 "plate": {"type": "Read", "params": {"file": "huge.png"}},
 "w": {"type": "Write", "inputs": {"in": "plate"}, "params": {"file": "small.####.exr"}}
}})";
    const json run = render("--frames 1 --proxy 4 --cache-mb 64", "huge", "huge.kage");
    ASSERT_FALSE(run.is_null());
    EXPECT_EQ(run["frames"].get<int>(), 1);
    const size_t peak = run["peak_rss_bytes"].get<size_t>();
    EXPECT_LT(peak, size_t(1) << 30) << "peak RSS " << (peak >> 20) << " MiB";
    RecordProperty("peak_rss_16k_png_proxy4", std::to_string(peak));
    auto in = OIIO::ImageInput::open((dir / "huge" / "small.0001.exr").string());
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().full_width, size / 4);
    EXPECT_EQ(in->spec().full_height, size / 4);
    fs::remove(dir / "huge.png");
}
