// The shadow's scene (nodes/shadow_scene.h): the paper's path is chosen from the scene itself, so
// every extension, set alone, takes the general path, and the parameters that are not extensions
// keep the paper's.
#include "core/error.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "graph/testing.h"
#include "nodes/shadow_scene.h"

#include <gtest/gtest.h>

#include <map>

using namespace kage;
using namespace kage::shadow;

namespace {

using Set = std::map<std::string, std::string>;

// ShadowMapProject's parameters at their defaults, some set as in a graph file.
class Values final : public ParamSource {
public:
    explicit Values(std::map<std::string, std::string> set = {}) : type_(*Registry::global().find("ShadowMapProject"))
    {
        for (const ParamSpec& spec : type_.params()) {
            auto it = set.find(spec.name);
            values_.push_back(it == set.end() ? spec.defaultValue : parseParamValue(it->second, spec, "test").constant());
        }
    }
    const NodeType& type() const override { return type_; }
    Value value(int index) const override { return values_[size_t(index)]; }

private:
    const NodeType& type_;
    std::vector<Value> values_;
};

AlphaStats standing()
{
    AlphaStats s;
    s.count = 600;
    s.topRow = 40;
    s.lowestRow = 99;
    s.medianU = 100;
    return s;
}

Scene scene(const ParamSource& p, SceneInputs in = {})
{
    in.W = 200;
    in.H = 150;
    in.reference = [] { return standing(); };
    return resolveScene(p, *sceneParams(p.type()), in);
}

} // namespace

TEST(ShadowScene, TheDefaultsAreThePapersScene)
{
    const Scene s = scene(Values());
    EXPECT_TRUE(s.paperPath());
    EXPECT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.camera.D, 450);  // auto: 3 H
    EXPECT_EQ(s.groundRowSet, 100);  // below the lowest opaque row
    EXPECT_EQ(s.pivot, glm::dvec3(0, -25, 0));  // the median column, on the ground line
}

TEST(ShadowScene, EachExtensionAloneTakesTheGeneralPath)
{
    const std::map<std::string, std::string> extensions = {
        {"ground", "false"}, {"wall", "true"}, {"box", "true"}, {"step", "true"}, {"depth", "-20"}, {"fade", "50"},
        {"range", "50"}, {"contact_softness", "0.5"}, {"soft_radius", "2"}, {"light_radius", "10"}, {"transmission", "0.5"},
    };
    for (const auto& [param, text] : extensions) EXPECT_FALSE(scene(Values(Set{{param, text}})).paperPath()) << param;
    // Inputs that are extensions.
    SceneInputs depth, matte, other;
    depth.receiverDepth = true;
    matte.receiverMatte = true;
    other.otherLayers = {1};
    EXPECT_FALSE(scene(Values(), depth).paperPath());
    EXPECT_FALSE(scene(Values(), matte).paperPath());
    EXPECT_FALSE(scene(Values(), other).paperPath());
}

TEST(ShadowScene, WhatIsNotAnExtensionKeepsThePapersPath)
{
    // The casting shape is made before either path; soft_samples, depth_channel and the other
    // layers' depths do nothing without what they qualify.
    const std::map<std::string, std::string> others = {
        {"shape", "\"ellipse\""}, {"inflate", "3"}, {"soft_samples", "8"}, {"depth_channel", "\"g\""}, {"other_2_depth", "-10"},
        {"light_azimuth", "120"}, {"overhead", "\"on\""}, {"declination", "70"}, {"shift", "[4, 5]"},
    };
    for (const auto& [param, text] : others) EXPECT_TRUE(scene(Values(Set{{param, text}})).paperPath()) << param;
}

TEST(ShadowScene, BadValuesNameTheirParameter)
{
    SceneInputs behind;
    behind.otherLayers = {2};
    try {
        scene(Values(Set{{"other_3_depth", "500"}}), behind);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("parameter 'other_3_depth' 500"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("the layer other_3 behind the camera"), std::string::npos) << e.what();
    }
    EXPECT_THROW(scene(Values(Set{{"depth", "450"}})), Error);
    // The reference is measured only once the declination is known to be good.
    SceneInputs never;
    never.reference = [] () -> AlphaStats { throw Error("measured"); };
    never.W = 200;
    never.H = 150;
    try {
        resolveScene(Values(Set{{"declination", "0"}}), *sceneParams(*Registry::global().find("ShadowMapProject")), never);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("parameter 'declination'"), std::string::npos) << e.what();
    }
}

TEST(ShadowScene, OnlyShadowMapProjectHasSceneParameters)
{
    EXPECT_TRUE(sceneParams(*Registry::global().find("ShadowMapProject")));
    EXPECT_FALSE(sceneParams(*Registry::global().find("Blur")));
}

// The node names itself once in the scene's errors, and what its measurements throw passes
// through untouched: a failed input keeps its own message, a cancelled render stays cancelled.
TEST(ShadowScene, TheNodeNamesItselfOnceAndLetsMeasurementsFailAsThemselves)
{
    kage::testing::NodeHarness empty("ShadowMapProject");
    empty.input("occluder", kage::testing::filled(32, 32, {0, 0, 32, 32}, 0, 0, 0, 0));
    try {
        empty.evaluate();
        FAIL();
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.find("node 'subject' at frame 1: reference frame 1 has no pixel"), 0u) << what;
    }
    kage::testing::NodeHarness bad("ShadowMapProject");
    bad.input("occluder", kage::testing::filled(32, 32, {8, 8, 16, 30}, 1, 1, 1, 1)).set("declination", "0");
    try {
        bad.evaluate();
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()).find("node 'subject' at frame 1: parameter 'declination'"), 0u) << e.what();
    }
    kage::testing::NodeHarness cancelled("ShadowMapProject");
    cancelled.input("occluder", kage::testing::filled(32, 32, {8, 8, 16, 30}, 1, 1, 1, 1));
    cancelled.input("source", [](double) -> Image { throw Cancelled(); });
    EXPECT_THROW(cancelled.evaluate(), Cancelled);
}
