// Testing a user's node with the public helper: register it, feed it, evaluate, compare; and
// that the plugin built beside it registers it.
#include "exposure.h"

#include <kage/graph/plugins.h>
#include <kage/graph/registry.h>
#include <kage/graph/testing.h>

#include <gtest/gtest.h>

using namespace kage;
using namespace kage::testing;

namespace {
const Registry& registryWithExposure()
{
    static Registry r(&Registry::global());  // the built-ins, plus our node
    static bool once = (r.add(makeExposureNode()), true);
    (void)once;
    return r;
}
} // namespace

TEST(Exposure, OneStopDoublesTheColourAndKeepsAlpha)
{
    NodeHarness n("Exposure", registryWithExposure());
    n.input("in", filled(8, 8, Box2i{2, 2, 6, 6}, 0.1f, 0.2f, 0.3f, 0.5f)).set("stops", 1.0);
    const ImagePtr out = n.evaluate();
    EXPECT_EQ(compare(*out, filled(8, 8, Box2i{2, 2, 6, 6}, 0.2f, 0.4f, 0.6f, 0.5f)).maxAbs, 0.0);
}

TEST(Exposure, ZeroStopsIsItsInput)
{
    NodeHarness n("Exposure", registryWithExposure());
    n.input("in", filled(8, 8, Box2i{0, 0, 8, 8}, 1, 1, 1, 1));
    EXPECT_EQ(n.hash(), n.inputHash("in"));
    n.evaluate();
    EXPECT_EQ(n.computeCount(), 0);
}

TEST(Exposure, RejectsOutOfRangeStops)
{
    NodeHarness n("Exposure", registryWithExposure());
    EXPECT_THROW(n.set("stops", 99.0), Error);
}

// The plugin file, loaded as kage loads it, registers Exposure and nothing else.
TEST(ExposurePlugin, RegistersExposure)
{
    Registry r;
    loadPlugin(EXPOSURE_PLUGIN, r);
    EXPECT_EQ(r.names(), std::vector<std::string>{"Exposure"});
    ASSERT_NE(r.find("Exposure"), nullptr);
    EXPECT_EQ(r.find("Exposure")->params().at(0).name, "stops");
}
