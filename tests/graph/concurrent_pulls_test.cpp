// Pulls on several threads at once through one evaluator, as a batch render's frames in flight
// make them: a result two pulls share is computed once (the later pull waits for the earlier and
// is served from the cache), side results too, and what each pull gets is what a pull alone gets.
// Built with ThreadSanitizer in the tsan preset, like every graph test.
#include "core/error.h"
#include "core/hash.h"
#include "graph/evaluator.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

#include <atomic>
#include <barrier>
#include <chrono>
#include <thread>
#include <vector>

using namespace kage;

namespace {

std::atomic<int> slowComputes{0}, sideResultsMade{0};

// A source that takes a while: long enough that pulls started together overlap. Its result does
// not depend on the frame, so every frame shares it.
class Slow final : public NodeType {
public:
    Slow() : NodeType("SlowSource", 1, "a plate that takes 50 ms to make") { addOutput({"out", imagePort, false, "the plate"}); }
    Box2i format(const Context&) const override { return {0, 0, 64, 48}; }
    Result compute(const Context& ctx, int) const override
    {
        ++slowComputes;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        const float v = float(ctx.get(value_));
        return Result::image(kage::testing::filled(64, 48, {8, 8, 56, 40}, v, v, v, 1.0f));
    }
    const Param<double> value_ = add(floatParam("value", 0.5, 0, 1, "its grey"));
};

// Passes its input on with a gain, the gain from a side result (Context::memo) every frame
// shares, which takes a while to make.
class SlowSide final : public NodeType {
public:
    SlowSide() : NodeType("SlowSide", 1, "its input times a gain from a slow side result")
    {
        addInput({"in", imagePort, false, "the image"});
        addOutput({"out", imagePort, false, "the image"});
    }
    Result compute(const Context& ctx, int) const override
    {
        struct Gain {
            float value;
            size_t bytes() const { return 0; }
        };
        const Hash key = Hasher().append("SlowSide gain").append(ctx.inputHash(0, 1)).finish();
        const auto gain = ctx.memo<Gain>(key, [] {
            ++sideResultsMade;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
            return Gain{0.5f};
        });
        Image out = *ctx.inputImage(0);
        const Box2i w = out.dataWindow();
        for (int y = w.y0; y < w.y1; ++y) {
            float* row = out.row(y);
            for (int i = 0; i < w.width() * Image::channels; ++i) row[i] *= gain->value;
        }
        return Result::image(std::move(out));
    }
};

class ConcurrentPulls : public ::testing::Test {
protected:
    void SetUp() override
    {
        registry.add(std::make_unique<Slow>());
        registry.add(std::make_unique<SlowSide>());
        // The plate and its blur are shared by every frame; the grade's gain is keyed, so the
        // grade and what is under it differ from frame to frame. The blur's kernel runs in
        // parallel. (Every frame asks for the same regions: a pull over a region that a compute in
        // progress does not cover computes its own.)
        graph = parseGraph(R"({"kage": 1, "nodes": {
 "plate": {"type": "SlowSource"},
 "side": {"type": "SlowSide", "inputs": {"in": "plate"}},
 "blur": {"type": "Blur", "inputs": {"in": "side"}, "params": {"sigma": 3}},
 "grade": {"type": "Grade", "inputs": {"in": "blur"}, "params": {"multiply": {"keys": [[1, [1, 1, 1], "linear"], [8, [0.2, 0.4, 0.6], "linear"]]}}},
 "bg": {"type": "Constant", "params": {"width": 64, "height": 48, "color": [0.1, 0.2, 0.3]}},
 "out": {"type": "Merge", "inputs": {"A": "grade", "B": "bg"}}
}})",
                           "concurrent.kage", registry);
        exec = std::make_unique<ExecGraph>(compile(graph, registry));
        slowComputes = 0;
        sideResultsMade = 0;
    }

    // Pulls `out` at each of `frames` on a thread of its own, all started together.
    std::vector<ImagePtr> pullTogether(const Evaluator& eval, const std::vector<int>& frames)
    {
        std::vector<ImagePtr> out(frames.size());
        std::barrier start(std::ptrdiff_t(frames.size()));
        std::vector<std::thread> threads;
        for (size_t i = 0; i < frames.size(); ++i)
            threads.emplace_back([&, i] {
                start.arrive_and_wait();
                out[i] = eval.pullImage(*exec->resolve("out"), frames[i], 0);
            });
        for (std::thread& t : threads) t.join();
        return out;
    }

    Registry registry{&Registry::global()};
    Graph graph;
    std::unique_ptr<ExecGraph> exec;
};

} // namespace

TEST_F(ConcurrentPulls, AResultPulledOnFourThreadsAtOnceIsComputedOnce)
{
    Cache cache;
    const Evaluator eval(*exec, cache);
    const std::vector<ImagePtr> images = pullTogether(eval, {1, 2, 3, 4});
    EXPECT_EQ(slowComputes.load(), 1);
    EXPECT_EQ(sideResultsMade.load(), 1);
    const std::map<std::string, int> counts = eval.computeCounts();
    EXPECT_EQ(counts.at("plate"), 1);
    EXPECT_EQ(counts.at("side"), 1);
    EXPECT_EQ(counts.at("blur"), 1);
    EXPECT_EQ(counts.at("bg"), 1);
    EXPECT_EQ(counts.at("grade"), 3);  // one a frame (its gain differs) but frame 1's, where it is 1 and passes through
    EXPECT_EQ(counts.at("out"), 4);

    // Each is what a pull alone, into an empty cache, makes.
    for (int f = 1; f <= 4; ++f) {
        Cache fresh;
        const Evaluator alone(*exec, fresh);
        const ImagePtr expected = alone.pullImage(*exec->resolve("out"), f, 0);
        const kage::testing::Difference d = kage::testing::compare(*images[size_t(f - 1)], *expected);
        EXPECT_FALSE(d.framesDiffer) << "frame " << f;
        EXPECT_EQ(d.maxAbs, 0.0) << "frame " << f;
    }
}

// The same frame on several threads: one computes it, the others wait and are served its result.
TEST_F(ConcurrentPulls, OneFramePulledOnThreeThreadsIsComputedOnce)
{
    Cache cache;
    const Evaluator eval(*exec, cache);
    const std::vector<ImagePtr> images = pullTogether(eval, {5, 5, 5});
    const std::map<std::string, int> counts = eval.computeCounts();
    for (const char* node : {"plate", "side", "blur", "grade", "out", "bg"}) EXPECT_EQ(counts.at(node), 1) << node;
    EXPECT_EQ(images[0].get(), images[1].get());
    EXPECT_EQ(images[1].get(), images[2].get());
}

// Many rounds of eight frames on eight threads over two cores, each round from an empty cache:
// the waits end (a cycle of waits would hang the test) and every image is right.
TEST_F(ConcurrentPulls, RoundsOfManyThreadsEndAndAgreeWithPullsAlone)
{
    std::vector<ImagePtr> expected;
    {
        Cache fresh;
        const Evaluator alone(*exec, fresh);
        for (int f = 1; f <= 8; ++f) expected.push_back(alone.pullImage(*exec->resolve("out"), f, 0));
    }
    for (int round = 0; round < 5; ++round) {
        Cache cache;
        const Evaluator eval(*exec, cache);
        const std::vector<ImagePtr> images = pullTogether(eval, {1, 2, 3, 4, 5, 6, 7, 8});
        for (size_t i = 0; i < images.size(); ++i) {
            const kage::testing::Difference d = kage::testing::compare(*images[i], *expected[i]);
            EXPECT_FALSE(d.framesDiffer) << "round " << round << ", frame " << i + 1;
            EXPECT_EQ(d.maxAbs, 0.0) << "round " << round << ", frame " << i + 1;
        }
        const std::map<std::string, int> counts = eval.computeCounts();
        for (const char* node : {"plate", "side", "blur", "bg"}) EXPECT_EQ(counts.at(node), 1) << node << ", round " << round;
        EXPECT_EQ(counts.at("grade"), 7) << "round " << round;  // frame 1 passes through
    }
}
