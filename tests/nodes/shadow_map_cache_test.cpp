// Shadow maps are cached side results: an edit that changes only what receives the shadow renders
// no map again, an edit of what casts it renders one, and a reused map gives the same pixels as a
// map rendered afresh.
#include "graph/testing.h"
#include "nodes/shadow_map.h"

#include <gtest/gtest.h>

using namespace kage;

namespace {

Image figure() { return kage::testing::filled(200, 150, {95, 40, 105, 100}, 1, 1, 1, 1); }

// The same node, from nothing: what the cached result must equal.
ImagePtr fresh(const std::vector<std::pair<std::string, std::string>>& values)
{
    kage::testing::NodeHarness n("ShadowMapProject");
    n.input("occluder", figure());
    for (const auto& [p, v] : values) n.set(p, v);
    return n.evaluate();
}

} // namespace

TEST(ShadowMapCache, AReceiverEditRendersNoMapAndALightEditRendersOne)
{
    std::vector<std::pair<std::string, std::string>> values = {
        {"wall", "true"}, {"wall_distance", "40"}, {"light_position", "[60, 150, 200]"}};
    kage::testing::NodeHarness n("ShadowMapProject");
    n.input("occluder", figure());
    for (const auto& [p, v] : values) n.set(p, v);
    const ImagePtr first = n.evaluate();
    const long afterFirst = shadow::ShadowMap::renders();

    // The wall moves: a new result from the map already rendered.
    n.set("wall_distance", "25");
    values[1].second = "25";
    const ImagePtr moved = n.evaluate();
    EXPECT_EQ(shadow::ShadowMap::renders(), afterFirst) << "the wall's distance re-rendered the map";
    EXPECT_EQ(n.computeCount(), 2);
    EXPECT_GT(kage::testing::compare(*first, *moved).maxAbs, 0.5) << "the wall moved, so the shadow did";
    const long beforeFresh = shadow::ShadowMap::renders();
    EXPECT_EQ(kage::testing::compare(*moved, *fresh(values)).maxAbs, 0);
    EXPECT_EQ(shadow::ShadowMap::renders(), beforeFresh + 1) << "a new harness has its own cache";

    // The ground row under a placed light: the map stays.
    const long beforeGround = shadow::ShadowMap::renders();
    n.set("ground_row", "110");
    values.push_back({"ground_row", "110"});
    const ImagePtr lowered = n.evaluate();
    EXPECT_EQ(shadow::ShadowMap::renders(), beforeGround);
    EXPECT_GT(kage::testing::compare(*moved, *lowered).maxAbs, 0.5);
    EXPECT_EQ(kage::testing::compare(*lowered, *fresh(values)).maxAbs, 0);

    // The light moves: the map is rendered again.
    const long beforeLight = shadow::ShadowMap::renders();
    n.set("light_position", "[40, 150, 200]");
    n.evaluate();
    EXPECT_EQ(shadow::ShadowMap::renders(), beforeLight + 1);
}

TEST(ShadowMapCache, ThePapersPathReusesItsMapForTheGroundRowUnderAPlacedLight)
{
    kage::testing::NodeHarness n("ShadowMapProject");
    n.input("occluder", figure()).set("light_position", "[-60, 150, -120]");
    n.evaluate();
    const long before = shadow::ShadowMap::renders();
    n.set("ground_row", "104").set("shift", "[3, 2]");
    n.evaluate();
    EXPECT_EQ(shadow::ShadowMap::renders(), before);
    // What the shape is made of is part of the key: a new shape renders a new map.
    n.set("inflate", "2");
    n.evaluate();
    EXPECT_EQ(shadow::ShadowMap::renders(), before + 1);
}
