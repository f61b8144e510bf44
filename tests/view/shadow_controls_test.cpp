// The shadow controls' math: the light disc, the tip and its inverse, the shift handle, checked
// against each other and against what ShadowMapProject actually renders.
#include "apps/kage-view/model/document.h"
#include "apps/kage-view/model/shadow_controls.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>

using namespace kage;
using namespace kage::view;

namespace {

// A standing figure: a bar 10 wide, rows 40..99 of a 200 x 150 layer.
Image figure()
{
    return kage::testing::filled(200, 150, {95, 40, 105, 100}, 1, 1, 1, 1);
}

} // namespace

TEST(ShadowControls, MeasureFollowsTheModel)
{
    const AlphaStats s = measureAlpha(figure());
    EXPECT_EQ(s.count, 600);
    EXPECT_EQ(s.topRow, 40);
    EXPECT_EQ(s.lowestRow, 99);
    EXPECT_DOUBLE_EQ(s.medianU, 100);  // columns 95..104: the mean of the middle centres 99.5, 100.5
    const AlphaStats empty = measureAlpha(kage::testing::filled(10, 10, {0, 0, 10, 10}, 0, 0, 0, 0.4f));
    EXPECT_EQ(empty.count, 0);
}

TEST(ShadowControls, DiscRoundTripsAzimuthAndElevation)
{
    for (double az : {-170.0, -40.0, 0.0, 30.0, 90.0, 179.0})
        for (double el : {5.0, 45.0, 80.0}) {
            const LightAngles a = lightFromDisc(discFromLight(az, el));
            EXPECT_NEAR(a.azimuth, az, 1e-9);
            EXPECT_NEAR(a.elevation, el, 1e-9);
        }
    // The viewer's side is down on the disc, the right is right, overhead the centre.
    EXPECT_NEAR(discFromLight(0, 0).y, 1, 1e-12);
    EXPECT_NEAR(discFromLight(90, 0).x, 1, 1e-12);
    EXPECT_NEAR(glm::length(discFromLight(10, 90)), 0, 1e-12);
    // Outside the disc clamps to the horizon.
    EXPECT_NEAR(lightFromDisc({3, 0}).elevation, 0, 1e-12);
}

TEST(ShadowControls, TipSolveRoundTripsForPointAndDirectionalLights)
{
    const AlphaStats ref = measureAlpha(figure());
    for (bool directional : {false, true}) {
        ShadowParams p(Registry::global());
        p.set("light_type", directional ? "directional" : "point");
        p.set("light_azimuth", 20).set("light_elevation", 40).set("shift", 7, -3);
        const ShadowRig rig = makeRig(p, 200, 150, ref);
        const auto tip = tipPoint(rig);
        ASSERT_TRUE(tip);
        // Ask for a tip somewhat to the left and further away, then check the light does it.
        const glm::dvec2 wanted = *tip + glm::dvec2(-15, -6);
        std::string why;
        const auto solved = solveTip(rig, wanted, &why);
        ASSERT_TRUE(solved) << why;
        p.set("light_azimuth", solved->azimuth).set("light_elevation", solved->elevation);
        const auto again = tipPoint(makeRig(p, 200, 150, ref));
        ASSERT_TRUE(again);
        EXPECT_NEAR(again->x, wanted.x, 1e-6) << directional;
        EXPECT_NEAR(again->y, wanted.y, 1e-6) << directional;
        EXPECT_NE(solved->azimuth, 20);
    }
}

TEST(ShadowControls, TipSolveRefusesPointsOffTheGroundOrOutOfReach)
{
    const AlphaStats ref = measureAlpha(figure());
    ShadowParams p(Registry::global());
    const ShadowRig rig = makeRig(p, 200, 150, ref);
    std::string why;
    EXPECT_FALSE(solveTip(rig, {100, 10}, &why)) << "above the horizon";
    EXPECT_NE(why.find("not on the ground"), std::string::npos) << why;
    // A light closer to the pivot than the character's top is tall never casts the top onto
    // the ground (the top stands 59.5 px above the ground line).
    p.set("light_distance", 50);
    const ShadowRig near = makeRig(p, 200, 150, ref);
    why.clear();
    EXPECT_FALSE(solveTip(near, {120, 110}, &why));
    EXPECT_NE(why.find("light_distance"), std::string::npos) << why;
}

TEST(ShadowControls, ShiftHandleRoundTrips)
{
    const AlphaStats ref = measureAlpha(figure());
    for (double declination : {90.0, 60.0, 120.0}) {
        ShadowParams p(Registry::global());
        p.set("declination", declination);
        const ShadowRig rig = makeRig(p, 200, 150, ref);
        const auto foot = footPoint(rig);
        ASSERT_TRUE(foot);
        EXPECT_NEAR(foot->y, 100, 1e-9) << "the pivot sits on the ground line";
        const auto shift = shiftForFoot(rig, *foot + glm::dvec2(12, 8));
        ASSERT_TRUE(shift);
        p.set("shift", shift->x, shift->y);
        const auto moved = footPoint(makeRig(p, 200, 150, ref));
        EXPECT_NEAR(moved->x, foot->x + 12, 1e-6);
        EXPECT_NEAR(moved->y, foot->y + 8, 1e-6);
    }
}

// The predicted tip is where ShadowMapProject's rendered shadow ends: shadow just before it along
// the shadow's direction, none just beyond.
TEST(ShadowControls, PredictedTipMatchesTheRenderedShadow)
{
    const Image fig = figure();
    const AlphaStats ref = measureAlpha(fig);
    ShadowParams p(Registry::global());
    p.set("light_azimuth", 25).set("light_elevation", 35);
    const ShadowRig rig = makeRig(p, 200, 150, ref);
    const auto tip = tipPoint(rig);
    const auto foot = footPoint(rig);
    ASSERT_TRUE(tip && foot);
    kage::testing::NodeHarness n("ShadowMapProject");
    n.input("occluder", fig).set("light_azimuth", 25).set("light_elevation", 35).set("pcf_radius", "0");
    const ImagePtr out = n.evaluate();
    const glm::dvec2 along = glm::normalize(*tip - *foot);
    const auto coverage = [&](glm::dvec2 q) { return out->at(int(std::floor(q.x)), int(std::floor(q.y)), 3); };
    EXPECT_GT(coverage(*tip - 3.0 * along), 0.5f) << "inside the shadow, short of the tip";
    EXPECT_LT(coverage(*tip + 3.0 * along), 0.5f) << "beyond the tip";
}

TEST(ShadowControls, ReadsTheShadowGroupsParameters)
{
    kage::testing::TempDir tmp("view_shadow");
    const std::string path = tmp.write("g.kage", R"({"kage": 1, "nodes": {
      "bg": {"type": "Constant", "params": {"width": 32, "height": 32}},
      "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "bg"},
                 "params": {"light_azimuth": 12, "ground_row": 20, "shift": [3, 4]}}}})");
    Document doc(Registry::global());
    doc.open(path);
    EXPECT_TRUE(isShadowNode(doc, "shadow"));
    EXPECT_FALSE(isShadowNode(doc, "bg"));
    EXPECT_EQ(shadowSourceLink(doc, "shadow"), "bg");
    const ShadowParams p(doc, "shadow", 1);
    const shadow::SceneParams& h = p.handles();
    EXPECT_EQ(p.get(h.lightAzimuth), 12);
    EXPECT_EQ(p.get(h.lightElevation), 45);  // the model's default, through the group
    EXPECT_EQ(p.unlessAuto(h.groundRow), 20);
    EXPECT_FALSE(p.unlessAuto(h.lightDistance));  // auto
    EXPECT_EQ(p.get(h.shift), (Vec2{3, 4}));
}

TEST(ShadowControls, EffectiveValuesOfAutoParameters)
{
    const AlphaStats ref = measureAlpha(figure());
    const ShadowRig rig = makeRig(ShadowParams(Registry::global()), 200, 150, ref);
    EXPECT_EQ(effectiveValue(rig, "ground_row"), 100);  // below the lowest opaque row, 99
    EXPECT_EQ(effectiveValue(rig, "light_distance"), 300);  // 2 H
    EXPECT_EQ(effectiveValue(rig, "camera_distance"), 450);  // 3 H
    EXPECT_EQ(effectiveValue(rig, "horizon_row"), 75);  // H / 2
    EXPECT_FALSE(effectiveValue(rig, "opacity"));
}

// The handles stand where the node casts for every parameter of the scene: with the character at
// a depth, with the light placed by light_position, and with a light that tracks the character.
// Each case sets the same values on the controls' parameters and on the node, predicts the tip,
// checks it against the rendered shadow, then drags the tip (solves for the light), renders again
// and checks the shadow now ends where it was dragged.
namespace {

struct Case {
    const char* name;
    std::vector<std::pair<std::string, std::string>> values;  // as in a graph file
    bool tracked = false;  // the figure moves 30 columns right at frame 2, the frame shown
};

// The figure at frame 1, and 30 columns to the right at frame 2.
Image figureAt(double frame) { return kage::testing::filled(200, 150, {frame >= 2 ? 125 : 95, 40, frame >= 2 ? 135 : 105, 100}, 1, 1, 1, 1); }

ImagePtr render(const Case& c, double azimuth, double elevation)
{
    kage::testing::NodeHarness n("ShadowMapProject");
    n.input("occluder", figureAt, kage::FrameRange{1, 2}).set("pcf_radius", "0").set("light_azimuth", azimuth).set("light_elevation", elevation);
    for (const auto& [param, text] : c.values) n.set(param, text);
    return n.evaluate(c.tracked ? 2 : 1);
}

ShadowRig rigFor(const Case& c, double azimuth, double elevation)
{
    ShadowParams p(Registry::global());
    const NodeType& type = p.type();
    p.set("light_azimuth", azimuth).set("light_elevation", elevation);
    for (const auto& [param, text] : c.values) p.set(param, parseParamValue(text, *type.param(param), "test").constant());
    const AlphaStats ref = measureAlpha(figureAt(1));
    return makeRig(p, 200, 150, ref, measureAlpha(figureAt(c.tracked ? 2 : 1)));
}

// Shadow short of the tip along the shadow's direction, none beyond it.
void expectShadowEndsAt(const Image& out, glm::dvec2 tip, glm::dvec2 foot, const char* name)
{
    const glm::dvec2 along = glm::normalize(tip - foot);
    const auto coverage = [&](glm::dvec2 q) { return out.at(int(std::floor(q.x)), int(std::floor(q.y)), 3); };
    EXPECT_GT(coverage(tip - 3.0 * along), 0.5f) << name << ": inside the shadow, short of the tip";
    EXPECT_LT(coverage(tip + 3.0 * along), 0.5f) << name << ": beyond the tip";
}

} // namespace

TEST(ShadowControls, HandlesMatchTheRenderWithDepthLightPositionAndTracking)
{
    const std::vector<Case> cases = {
        {"depth", {{"depth", "-40"}}},
        {"depth in front", {{"depth", "30"}, {"camera_distance", "400"}}},
        {"light_position", {{"light_position", "[60, 150, -150]"}}},
        {"track", {{"track", "\"on\""}}, true},
    };
    for (const Case& c : cases) {
        // A light behind the character, so the shadow comes toward the viewer and is large enough
        // on this small ground to find its end by its pixels.
        const ShadowRig rig = rigFor(c, 160, 40);
        const auto tip = tipPoint(rig), foot = footPoint(rig);
        ASSERT_TRUE(tip && foot) << c.name;
        const ImagePtr out = render(c, 160, 40);
        expectShadowEndsAt(*out, *tip, *foot, c.name);
        if (rig.placed) continue;  // light_position: azimuth and elevation do nothing, no tip drag
        const glm::dvec2 wanted = *tip + glm::dvec2(-10, 3);
        std::string why;
        const auto solved = solveTip(rig, wanted, &why);
        ASSERT_TRUE(solved) << c.name << ": " << why;
        const ShadowRig after = rigFor(c, solved->azimuth, solved->elevation);
        const auto again = tipPoint(after);
        ASSERT_TRUE(again) << c.name;
        EXPECT_NEAR(again->x, wanted.x, 1e-6) << c.name;
        EXPECT_NEAR(again->y, wanted.y, 1e-6) << c.name;
        expectShadowEndsAt(*render(c, solved->azimuth, solved->elevation), wanted, *footPoint(after), c.name);
    }
}

// What the old copy of the rig lacked: with depth, light_position or tracking set, the handles
// move, so a rig that ignored them would draw them elsewhere.
TEST(ShadowControls, DepthLightPositionAndTrackingMoveTheHandles)
{
    const std::vector<std::pair<Case, Case>> pairs = {
        {{"depth", {{"depth", "-40"}}}, {"no depth", {}}},
        {{"light_position", {{"light_position", "[60, 150, -150]"}}}, {"no light_position", {}}},
        {{"track", {{"track", "\"on\""}}, true}, {"no track", {{"track", "\"off\""}}, true}},
    };
    for (const auto& [with, without] : pairs) {
        const glm::dvec2 a = *tipPoint(rigFor(with, 160, 40)), b = *tipPoint(rigFor(without, 160, 40));
        EXPECT_GT(glm::length(a - b), 2) << with.name;
    }
}
