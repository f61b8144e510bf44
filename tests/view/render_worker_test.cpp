// The render worker: results come from the engine, off the calling thread; the latest request
// wins and waiting requests are dropped.
#include "apps/kage-view/model/document.h"
#include "apps/kage-view/model/render_worker.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

#include <thread>

using namespace kage;
using namespace kage::view;

namespace {

std::shared_ptr<const Graph> graphWith(double opacity, int size = 48)
{
    const std::string text = R"({"kage": 1, "nodes": {
      "bg": {"type": "Constant", "params": {"width": )" + std::to_string(size) + R"(, "height": 24, "color": [1, 0.5, 0.25]}},
      "tint": {"type": "Tint", "inputs": {"in": "bg"}, "params": {"opacity": )" + std::to_string(opacity) + R"(}}}})";
    return std::make_shared<const Graph>(parseGraph(text, "mem.kage", Registry::global()));
}

} // namespace

TEST(RenderWorker, RendersWhatTheEngineRenders)
{
    RenderWorker w(Registry::global());
    RenderRequest r;
    r.graph = graphWith(0.5);
    r.node = "tint";
    r.measure = "tint";
    const uint64_t id = w.request(r);
    ASSERT_TRUE(w.waitIdle(30));
    const auto res = w.take();
    ASSERT_TRUE(res);
    EXPECT_EQ(res->id, id);
    ASSERT_TRUE(res->image) << res->error;
    EXPECT_EQ(res->image->frameWidth(), 48);
    EXPECT_NEAR(res->image->at(3, 3, 0), 0.5, 1e-6);
    EXPECT_NEAR(res->image->at(3, 3, 3), 0.5, 1e-6);
    ASSERT_TRUE(res->stats);
    EXPECT_EQ(res->stats->count, 48 * 24);  // alpha 0.5 counts as opaque
    EXPECT_FALSE(w.take()) << "a result is taken once";
}

TEST(RenderWorker, ErrorsComeBackAsMessages)
{
    RenderWorker w(Registry::global());
    RenderRequest r;
    r.graph = graphWith(1);
    r.node = "nope";
    w.request(r);
    ASSERT_TRUE(w.waitIdle(30));
    const auto res = w.take();
    ASSERT_TRUE(res);
    EXPECT_FALSE(res->image);
    EXPECT_NE(res->error.find("no node 'nope'"), std::string::npos) << res->error;
}

TEST(RenderWorker, LatestRequestWinsAndStaleOnesAreDropped)
{
    RenderWorker w(Registry::global());
    // A slow first render keeps the worker busy while more requests arrive.
    RenderRequest slow;
    slow.graph = graphWith(1, 4000);
    slow.node = "tint";
    w.request(slow);
    uint64_t last = 0;
    for (int i = 1; i <= 20; ++i) {
        RenderRequest r;
        r.graph = graphWith(i / 20.0);
        r.node = "tint";
        last = w.request(r);
    }
    ASSERT_TRUE(w.waitIdle(60));
    const auto res = w.take();
    ASSERT_TRUE(res);
    EXPECT_EQ(res->id, last);
    EXPECT_NEAR(res->image->at(0, 0, 3), 1.0, 1e-6);
    const RenderWorker::Counts c = w.counts();
    EXPECT_EQ(c.requested, 21u);
    EXPECT_EQ(c.rendered + c.dropped, 21u);
    EXPECT_GE(c.dropped, 1u) << "requests posted while one renders replace each other";
    EXPECT_LE(c.rendered, 3u);
}

TEST(RenderWorker, DoesNotBlockTheCaller)
{
    RenderWorker w(Registry::global());
    RenderRequest r;
    r.graph = graphWith(1, 4000);
    r.node = "tint";
    const auto t0 = std::chrono::steady_clock::now();
    w.request(r);
    const double posted = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(w.busy());
    ASSERT_TRUE(w.waitIdle(60));
    const auto res = w.take();
    ASSERT_TRUE(res && res->image);
    EXPECT_LT(posted, res->seconds) << "posting returns before the render is done";
}
