// compile() (graph/exec.h): flattening groups, binding parameters and inputs, and the checks that
// need the whole flattened graph; and applySet, the command line's NODE.PARAM=VALUE.
#include "core/error.h"
#include "graph/evaluator.h"
#include "graph/exec.h"
#include "graph/format.h"
#include "graph/graph.h"
#include "graph/limits.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace kage;
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

namespace {

// A fresh folder for the test, removed afterwards.
class TempDir : public kage::testing::TempDir {
public:
    TempDir() : kage::testing::TempDir("kage_exec_test") {}
};

Graph parse(const std::string& text, const std::string& path = "exec.kage")
{
    return parseGraph(text, path, Registry::global());
}

std::string compileError(const Graph& g)
{
    try {
        compile(g, Registry::global());
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw something other than kage::Error: " << e.what();
        return "";
    }
    ADD_FAILURE() << "compile() did not fail";
    return "";
}

std::string setError(Graph& g, const std::string& assignment)
{
    try {
        applySet(g, Registry::global(), assignment);
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw something other than kage::Error: " << e.what();
        return "";
    }
    ADD_FAILURE() << "applySet('" << assignment << "') did not fail";
    return "";
}

// The value parameter `param` of the flattened node at `path` is bound to.
const ParamValue& bound(const ExecGraph& eg, const std::string& path, const std::string& param)
{
    const int i = eg.find(path);
    if (i < 0) throw std::runtime_error("no node " + path);
    const ExecNode& n = eg.nodes[size_t(i)];
    const int p = n.type->paramIndex(param);
    if (p < 0) throw std::runtime_error("no parameter " + param + " on " + path);
    return *n.params[size_t(p)];
}

const std::string shadowShot = R"({"kage": 1, "nodes": {
  "character": {"type": "Read", "params": {"file": "walk.####.png"}},
  "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
             "params": {"opacity": 0.6, "light_azimuth": {"keys": [[1, -40, "linear"], [21, 40, "linear"]]}}},
  "bg": {"type": "Constant"},
  "comp": {"type": "Composite", "inputs": {"A": "shadow", "B": "bg"}},
  "write": {"type": "Write", "inputs": {"in": "comp"}, "params": {"file": "out.####.png"}}
}})";

} // namespace

// ---- Checks -----------------------------------------------------------------------------------

TEST(Compile, CycleAcrossTwoNodesNamesThem)
{
    const Graph g = parse(R"({"kage": 1, "nodes": {
      "ping": {"type": "Blur", "inputs": {"in": "pong"}},
      "pong": {"type": "Blur", "inputs": {"in": "ping"}}
    }})");
    const std::string msg = compileError(g);
    EXPECT_THAT(msg, HasSubstr("cycle"));
    EXPECT_THAT(msg, HasSubstr("ping"));
    EXPECT_THAT(msg, HasSubstr("pong"));
}

TEST(Compile, CycleThroughAGroupNamesTheLeaves)
{
    TempDir tmp;
    tmp.write("pass.kage", R"({"kage": 1, "nodes": {"soft": {"type": "Blur", "inputs": {"in": "@source"}}},
      "group": {"inputs": [{"name": "source"}], "outputs": [{"name": "out", "from": "soft"}]}})");
    const Graph g = parse(R"({"kage": 1, "nodes": {
      "g": {"type": "Group", "file": "pass.kage", "inputs": {"source": "t"}},
      "t": {"type": "Tint", "inputs": {"in": "g"}}
    }})", tmp.file("shot.kage"));
    const std::string msg = compileError(g);
    EXPECT_THAT(msg, HasSubstr("cycle"));
    EXPECT_THAT(msg, HasSubstr("g/soft"));
    EXPECT_THAT(msg, HasSubstr("t"));
}

TEST(Compile, RequiredInputLeftUnconnected)
{
    const Graph g = parse(R"({"kage": 1, "nodes": {
      "bg": {"type": "Constant"},
      "comp": {"type": "Composite", "inputs": {"A": "bg"}}
    }})");
    const std::string msg = compileError(g);
    EXPECT_THAT(msg, HasSubstr("'comp'"));
    EXPECT_THAT(msg, HasSubstr("required input 'B'"));
    EXPECT_THAT(msg, HasSubstr("not connected"));

    // An optional input may stay unconnected.
    const Graph ok = parse(R"({"kage": 1, "nodes": {"bg": {"type": "Constant"}, "comp": {"type": "Composite", "inputs": {"B": "bg"}}}})");
    const ExecGraph eg = compile(ok, Registry::global());
    const ExecNode& comp = eg.nodes[size_t(eg.find("comp"))];
    ASSERT_EQ(comp.inputs.size(), 2u);
    EXPECT_FALSE(comp.inputs[0].has_value());  // A
    ASSERT_TRUE(comp.inputs[1].has_value());   // B
    EXPECT_EQ(comp.inputs[1]->node, eg.find("bg"));
}

TEST(Compile, RequiredInputFedThroughAnUnconnectedGroupInput)
{
    const Graph g = parse(R"({"kage": 1, "nodes": {
      "shadow": {"type": "Group", "file": "shadow.kage"}
    }})");
    const std::string msg = compileError(g);
    // simplify.in is required and comes from @source; the group node's "source" is not connected.
    EXPECT_THAT(msg, HasSubstr("'shadow/simplify'"));
    EXPECT_THAT(msg, HasSubstr("required input 'in'"));
    EXPECT_THAT(msg, HasSubstr("input 'source' of group node 'shadow'"));
    EXPECT_THAT(msg, HasSubstr("not connected"));
}

TEST(Compile, RequiredInputFedThroughTwoLevelsOfUnconnectedGroupInputs)
{
    TempDir tmp;
    tmp.write("outer.kage", R"({"kage": 1, "nodes": {"inner": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "@plate"}}},
      "group": {"inputs": [{"name": "plate"}], "outputs": [{"name": "out", "from": "inner"}]}})");
    const Graph g = parse(R"({"kage": 1, "nodes": {"o": {"type": "Group", "file": "outer.kage"}}})", tmp.file("shot.kage"));
    const std::string msg = compileError(g);
    EXPECT_THAT(msg, HasSubstr("'o/inner/simplify'"));
    EXPECT_THAT(msg, HasSubstr("required input 'in'"));
    EXPECT_THAT(msg, HasSubstr("input 'plate' of group node 'o'"));
}

// ---- Flattening -------------------------------------------------------------------------------

TEST(Compile, GroupsFlattenToLeafPaths)
{
    const Graph g = parse(shadowShot);
    const ExecGraph eg = compile(g, Registry::global());
    std::vector<std::string> paths;
    for (const ExecNode& n : eg.nodes) paths.push_back(n.path);
    // (shadow/light_blur and shadow/light make the group's second output, the light let through;
    // shadow/boundary draws the boundary line, and hands on shadow/color while it has no width;
    // shadow/deform and shadow/local_blur, with their light_ twins, pass through until used.)
    EXPECT_THAT(paths, ::testing::UnorderedElementsAre("bg", "character", "comp", "shadow/blur", "shadow/boundary", "shadow/color",
                                                       "shadow/deform", "shadow/light", "shadow/light_blur", "shadow/light_deform",
                                                       "shadow/light_local_blur", "shadow/local_blur", "shadow/project", "shadow/simplify", "write"));
    EXPECT_EQ(eg.find("shadow"), -1);  // the group itself is not a node
    EXPECT_EQ(eg.nodes[size_t(eg.find("shadow/project"))].type->name(), "ShadowMapProject");

    // Inner inputs bind to the leaves that feed them, through the group's input port.
    const ExecNode& simplify = eg.nodes[size_t(eg.find("shadow/simplify"))];
    ASSERT_TRUE(simplify.inputs[0]);
    EXPECT_EQ(simplify.inputs[0]->node, eg.find("character"));
    const ExecNode& project = eg.nodes[size_t(eg.find("shadow/project"))];
    const int occluder = project.type->inputIndex("occluder"), source = project.type->inputIndex("source");
    EXPECT_EQ(project.inputs[size_t(occluder)]->node, eg.find("shadow/simplify"));
    EXPECT_EQ(project.inputs[size_t(source)]->node, eg.find("character"));
    // And the group's consumer binds to the group's inner output.
    const ExecNode& comp = eg.nodes[size_t(eg.find("comp"))];
    ASSERT_TRUE(comp.inputs[0]);
    EXPECT_EQ(comp.inputs[0]->node, eg.find("shadow/boundary"));
    EXPECT_EQ(comp.inputs[0]->output, 0);

    // Only top-level Write nodes are outputs.
    ASSERT_EQ(eg.outputs.size(), 1u);
    EXPECT_EQ(eg.nodes[size_t(eg.outputs[0])].path, "write");
    // Inner nodes know the folder of the file that holds them.
    EXPECT_EQ(fs::path(project.directory), fs::path(std::string(KAGE_SOURCE_DIR) + "/nodes"));
}

TEST(Compile, ResolveGivesTheInnerLeafOutput)
{
    const Graph g = parse(shadowShot);
    const ExecGraph eg = compile(g, Registry::global());
    const auto s = eg.resolve("shadow");
    ASSERT_TRUE(s);
    EXPECT_EQ(s->node, eg.find("shadow/boundary"));
    EXPECT_EQ(s->output, 0);
    const auto named = eg.resolve("shadow", "out");
    ASSERT_TRUE(named);
    EXPECT_EQ(named->node, s->node);
    const auto leaf = eg.resolve("bg");
    ASSERT_TRUE(leaf);
    EXPECT_EQ(leaf->node, eg.find("bg"));
    EXPECT_FALSE(eg.resolve("nope"));
    EXPECT_FALSE(eg.resolve("shadow", "nope"));
    EXPECT_FALSE(eg.resolve("write"));  // no outputs
}

TEST(Compile, ResolveOfAGroupOutputFedByAnUnconnectedInputIsNothing)
{
    // A group whose second output hands its (optional) input straight on.
    TempDir tmp;
    tmp.write("wire.kage", R"({"kage": 1, "nodes": {"gen": {"type": "Constant"}},
      "group": {"inputs": [{"name": "source", "optional": true}],
                "outputs": [{"name": "out", "from": "gen"}, {"name": "raw", "from": "@source"}]}})");
    const std::string shotFile = tmp.file("shot.kage");
    const Graph g = parse(R"({"kage": 1, "nodes": {
      "c": {"type": "Constant"},
      "w": {"type": "Group", "file": "wire.kage", "inputs": {"source": "c"}},
      "open": {"type": "Group", "file": "wire.kage"}
    }})", shotFile);
    const ExecGraph eg = compile(g, Registry::global());
    const auto raw = eg.resolve("w", "raw");
    ASSERT_TRUE(raw);
    EXPECT_EQ(raw->node, eg.find("c"));
    EXPECT_EQ(eg.resolve("w")->node, eg.find("w/gen"));
    EXPECT_EQ(eg.resolve("open")->node, eg.find("open/gen"));
    EXPECT_FALSE(eg.resolve("open", "raw"));

    // A required input fed by that unconnected pass-through fails to compile, naming it.
    const Graph bad = parse(R"({"kage": 1, "nodes": {
      "open": {"type": "Group", "file": "wire.kage"},
      "soft": {"type": "Blur", "inputs": {"in": "open.raw"}}
    }})", shotFile);
    const std::string msg = compileError(bad);
    EXPECT_THAT(msg, HasSubstr("'soft'"));
    EXPECT_THAT(msg, HasSubstr("required input 'in'"));
    EXPECT_THAT(msg, HasSubstr("input 'source' of group node 'open'"));
}

// ---- Parameters -------------------------------------------------------------------------------

TEST(Compile, PromotedParameterSetOnTheGroupReachesTheInnerNode)
{
    const Graph g = parse(shadowShot);
    const ExecGraph eg = compile(g, Registry::global());
    // The inner node is bound to the very value the group node holds.
    EXPECT_EQ(&bound(eg, "shadow/color", "opacity"), &g.find("shadow")->params.at("opacity"));
    EXPECT_DOUBLE_EQ(bound(eg, "shadow/color", "opacity").at(1).x(), 0.6);
    const ParamValue& az = bound(eg, "shadow/project", "light_azimuth");
    EXPECT_EQ(&az, &g.find("shadow")->params.at("light_azimuth"));
    ASSERT_TRUE(az.animated());
    EXPECT_DOUBLE_EQ(az.at(1).x(), -40);
    EXPECT_DOUBLE_EQ(az.at(11).x(), 0);
    EXPECT_DOUBLE_EQ(az.at(21).x(), 40);
}

TEST(Compile, ApplySetOnAPromotedParameterReachesTheInnerNode)
{
    Graph g = parse(shadowShot);
    applySet(g, Registry::global(), "shadow.light_azimuth=40");
    applySet(g, Registry::global(), "shadow.light_type=directional");
    applySet(g, Registry::global(), "shadow.ground_row=auto");
    applySet(g, Registry::global(), "shadow.shift=[3, -4]");
    applySet(g, Registry::global(), "bg.width=640");
    const ExecGraph eg = compile(g, Registry::global());
    const ParamValue& az = bound(eg, "shadow/project", "light_azimuth");
    EXPECT_FALSE(az.animated());  // the keys were replaced by the constant
    EXPECT_DOUBLE_EQ(az.at(1).x(), 40);
    EXPECT_DOUBLE_EQ(az.at(24).x(), 40);
    EXPECT_EQ(bound(eg, "shadow/project", "light_type").constant().s, "directional");
    EXPECT_TRUE(bound(eg, "shadow/project", "ground_row").constant().automatic);
    EXPECT_EQ(bound(eg, "shadow/project", "shift").constant().v, (std::array<double, 3>{3, -4, 0}));
    EXPECT_DOUBLE_EQ(bound(eg, "bg", "width").constant().x(), 640);
    // Keys through --set as well.
    applySet(g, Registry::global(), R"(shadow.blur_sigma={"keys": [[1, 0], [11, 5]]})");
    const ExecGraph eg2 = compile(g, Registry::global());
    EXPECT_DOUBLE_EQ(bound(eg2, "shadow/blur", "sigma").at(6).x(), 2.5);
}

TEST(Compile, UnsetPromotedParameterTakesTheValueInsideTheGroup)
{
    const Graph g = parse(shadowShot);
    const ExecGraph eg = compile(g, Registry::global());
    // shadow.kage sets the Tint's colour to black; Tint's own default is white.
    const Value color = bound(eg, "shadow/color", "color").at(1);
    EXPECT_EQ(color.v, (std::array<double, 3>{0, 0, 0}));
    EXPECT_EQ(Registry::global().find("Tint")->param("color")->defaultValue.v, (std::array<double, 3>{1, 1, 1}));
    // Set nowhere: the type's default.
    EXPECT_DOUBLE_EQ(bound(eg, "shadow/project", "bias").at(1).x(), 0.1);
    EXPECT_DOUBLE_EQ(bound(eg, "shadow/blur", "sigma").at(1).x(), 0);
    EXPECT_TRUE(bound(eg, "shadow/project", "camera_distance").at(1).automatic);
    // The promoted parameter's default, as the group node reports it, is the value inside too.
    const PromotedParam* pp = g.find("shadow")->group->param("color");
    ASSERT_NE(pp, nullptr);
    EXPECT_EQ(pp->spec.defaultValue.v, (std::array<double, 3>{0, 0, 0}));
    EXPECT_EQ(pp->targets, (std::vector<std::pair<std::string, std::string>>{{"color", "color"}}));
}

TEST(Compile, NestedGroupsResolvePromotionsFromTheOutermostSetting)
{
    TempDir tmp;
    // outer.kage holds the library shadow group and sets some of its values itself.
    tmp.write("outer.kage", R"({"kage": 1,
      "nodes": {
        "inner": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "@plate"},
                  "params": {"light_azimuth": 20, "light_elevation": 10, "opacity": 0.25}},
        "grade": {"type": "Tint", "inputs": {"in": "inner"}}
      },
      "group": {"inputs": [{"name": "plate"}], "outputs": [{"name": "out", "from": "grade"}],
                "parameters": {"azimuth": "inner.light_azimuth", "elevation": "inner.light_elevation",
                               "tint": "inner.color", "both_opacity": ["inner.opacity", "grade.opacity"]}}})");
    const std::string shotFile = tmp.file("shot.kage");
    const std::string text = R"({"kage": 1, "nodes": {
      "plate": {"type": "Read", "params": {"file": "p.####.exr"}},
      "o": {"type": "Group", "file": "outer.kage", "inputs": {"plate": "plate"}, "params": {"azimuth": 50}}
    }})";
    Graph g = parse(text, shotFile);
    {
        const ExecGraph eg = compile(g, Registry::global());
        EXPECT_NE(eg.find("o/inner/project"), -1);
        EXPECT_NE(eg.find("o/grade"), -1);
        // Set at the top: wins over the value outer.kage gives it.
        EXPECT_DOUBLE_EQ(bound(eg, "o/inner/project", "light_azimuth").at(1).x(), 50);
        EXPECT_EQ(&bound(eg, "o/inner/project", "light_azimuth"), &g.find("o")->params.at("azimuth"));
        // Not set at the top: the value in outer.kage.
        EXPECT_DOUBLE_EQ(bound(eg, "o/inner/project", "light_elevation").at(1).x(), 10);
        // Set nowhere above shadow.kage: the value inside shadow.kage (black), then the type default.
        EXPECT_EQ(bound(eg, "o/inner/color", "color").at(1).v, (std::array<double, 3>{0, 0, 0}));
        EXPECT_TRUE(bound(eg, "o/inner/project", "light_distance").at(1).automatic);
        // A promotion with two targets: each takes its own inside value while unset.
        EXPECT_DOUBLE_EQ(bound(eg, "o/inner/color", "opacity").at(1).x(), 0.25);
        EXPECT_DOUBLE_EQ(bound(eg, "o/grade", "opacity").at(1).x(), 1);
        // The inner input binds through both group ports to the top-level plate.
        EXPECT_EQ(eg.nodes[size_t(eg.find("o/inner/simplify"))].inputs[0]->node, eg.find("plate"));
        EXPECT_EQ(eg.resolve("o")->node, eg.find("o/grade"));
    }
    // The outer group's promoted defaults are the values inside it.
    const GroupDef& outer = *g.find("o")->group;
    EXPECT_DOUBLE_EQ(outer.param("azimuth")->spec.defaultValue.x(), 20);
    EXPECT_EQ(outer.param("tint")->spec.defaultValue.v, (std::array<double, 3>{0, 0, 0}));

    applySet(g, Registry::global(), "o.elevation=70");
    applySet(g, Registry::global(), "o.tint=[1, 0, 0]");
    applySet(g, Registry::global(), "o.both_opacity=0.5");
    const ExecGraph eg = compile(g, Registry::global());
    EXPECT_DOUBLE_EQ(bound(eg, "o/inner/project", "light_elevation").at(1).x(), 70);
    EXPECT_EQ(bound(eg, "o/inner/color", "color").at(1).v, (std::array<double, 3>{1, 0, 0}));
    EXPECT_DOUBLE_EQ(bound(eg, "o/inner/color", "opacity").at(1).x(), 0.5);
    EXPECT_DOUBLE_EQ(bound(eg, "o/grade", "opacity").at(1).x(), 0.5);
    // Out of range for the innermost target is refused at the outermost level.
    EXPECT_THAT(setError(g, "o.elevation=100"), HasSubstr("out of range"));
}

TEST(Compile, CompiledShotExample)
{
    const Graph g = loadGraph(std::string(KAGE_SOURCE_DIR) + "/examples/shot.kage", Registry::global());
    const ExecGraph eg = compile(g, Registry::global());
    EXPECT_EQ(eg.outputs.size(), 4u);
    std::vector<std::string> outs;
    for (int i : eg.outputs) outs.push_back(eg.nodes[size_t(i)].path);
    EXPECT_EQ(outs, (std::vector<std::string>{"write_character", "write_layers", "write_preview", "write_shadow"}));
    EXPECT_DOUBLE_EQ(bound(eg, "shadow/blur", "sigma").at(1).x(), 2.0);
    EXPECT_DOUBLE_EQ(bound(eg, "shadow/simplify", "sigma").at(1).x(), 1.5);
    EXPECT_DOUBLE_EQ(bound(eg, "shadow/project", "light_azimuth").at(24).x(), 40);
    EXPECT_EQ(bound(eg, "shadow/color", "color").at(1).v, (std::array<double, 3>{0, 0, 0}));
}

// ---- applySet ---------------------------------------------------------------------------------

TEST(ApplySet, UnknownNode)
{
    Graph g = parse(shadowShot);
    const std::string msg = setError(g, "shadw.opacity=0.5");
    EXPECT_THAT(msg, HasSubstr("no node 'shadw'"));
    EXPECT_THAT(msg, HasSubstr("did you mean 'shadow'"));
    // Only top-level nodes: an inner node is set through its group's promoted parameters.
    EXPECT_THAT(setError(g, "shadow/blur.sigma=1"), HasSubstr("no node 'shadow/blur'"));
}

TEST(ApplySet, UnknownParameter)
{
    Graph g = parse(shadowShot);
    const std::string msg = setError(g, "shadow.light_azimut=40");
    EXPECT_THAT(msg, HasSubstr("'shadow'"));
    EXPECT_THAT(msg, HasSubstr("no parameter 'light_azimut'"));
    EXPECT_THAT(msg, HasSubstr("did you mean 'light_azimuth'"));
    const std::string leaf = setError(g, "bg.colour=[1, 1, 1]");
    EXPECT_THAT(leaf, HasSubstr("'bg'"));
    EXPECT_THAT(leaf, HasSubstr("no parameter 'colour'"));
    // A group node has only its promoted parameters, not its inner nodes' others.
    EXPECT_THAT(setError(g, "shadow.sigma=1"), HasSubstr("no parameter 'sigma'"));
}

TEST(ApplySet, BadValue)
{
    Graph g = parse(shadowShot);
    const Graph before = parse(shadowShot);
    const std::string msg = setError(g, "shadow.blur_sigma=-1");
    EXPECT_THAT(msg, HasSubstr("shadow.blur_sigma"));
    EXPECT_THAT(msg, HasSubstr("out of range"));
    EXPECT_THAT(setError(g, "shadow.light_type=spot"), HasSubstr("\"spot\" is not one of point directional"));
    EXPECT_THAT(setError(g, "shadow.opacity=lots"), HasSubstr("expects a float"));
    EXPECT_THAT(setError(g, "shadow.opacity=auto"), HasSubstr("expects a float"));
    EXPECT_THAT(setError(g, "shadow.shift=[1]"), HasSubstr("shadow.shift"));
    EXPECT_THAT(setError(g, "bg.width=0.5"), HasSubstr("whole number"));
    EXPECT_THAT(setError(g, "bg.width="), HasSubstr("bg.width"));
    EXPECT_THAT(setError(g, "shadow.opacity=1e999"), HasSubstr("shadow.opacity"));
    // A failed --set leaves the graph as it was.
    EXPECT_EQ(g.find("shadow")->params, before.find("shadow")->params);
    EXPECT_EQ(g.find("bg")->params, before.find("bg")->params);
}

TEST(ApplySet, MalformedAssignment)
{
    Graph g = parse(shadowShot);
    for (const char* bad : {"shadow.opacity", "shadow=0.5", "=0.5", ".opacity=0.5", "shadow.=0.5", ""}) {
        const std::string msg = setError(g, bad);
        EXPECT_THAT(msg, HasSubstr("NODE.PARAM=VALUE")) << bad;
        EXPECT_THAT(msg, HasSubstr(std::string("'") + bad + "'")) << bad;
    }
}

TEST(ApplySet, ValuesAsOnTheCommandLine)
{
    Graph g = parse(shadowShot);
    applySet(g, Registry::global(), "character.file=plates/take 2/a.%04d.exr");
    applySet(g, Registry::global(), "write.file=a=b.####.png");  // only the first '=' splits
    applySet(g, Registry::global(), "comp.operation=screen");
    applySet(g, Registry::global(), "write.layers=123");  // a number is still the string typed
    EXPECT_EQ(g.find("character")->params.at("file").constant().s, "plates/take 2/a.%04d.exr");
    EXPECT_EQ(g.find("write")->params.at("file").constant().s, "a=b.####.png");
    EXPECT_EQ(g.find("comp")->params.at("operation").constant().s, "screen");
    EXPECT_EQ(g.find("write")->params.at("layers").constant().s, "123");
}

// ---- Limits (graph/limits.h): walks that do not recurse, and sizes that are bounded -----------

namespace {

// A Constant, then `length` - 1 Inverts each fed by the one before: `length` nodes deep.
std::string chainText(int length)
{
    std::string nodes = R"("n0": {"type": "Constant", "params": {"width": 4, "height": 4, "color": [0.25, 0.5, 0.75]}})";
    for (int i = 1; i < length; ++i)
        nodes += ", \"n" + std::to_string(i) + R"(": {"type": "Invert", "inputs": {"in": "n)" + std::to_string(i - 1) + "\"}}";
    return R"({"kage": 1, "nodes": {)" + nodes + "}}";
}

} // namespace

// A chain of 150,000 nodes overflowed the stack in the recursive cycle check. It loads and is
// written back whole; compile() refuses it with the limit, naming both ends of the chain.
TEST(Limits, AChainOf150000NodesLoadsIsWrittenBackAndIsRefusedWithTheDepthLimit)
{
    const Graph g = parse(chainText(150000));
    ASSERT_EQ(g.nodes.size(), 150000u);
    const Graph again = parse(saveGraph(g, Registry::global()));
    EXPECT_EQ(again.nodes.size(), 150000u);
    EXPECT_EQ(again.nodes.at("n149999").inputs.at("in").node, "n149998");
    const std::string msg = compileError(g);
    EXPECT_THAT(msg, HasSubstr("ends a chain of inputs 1001 nodes long, from 'n0'"));
    EXPECT_THAT(msg, HasSubstr("a chain may be at most 1000 nodes long"));
}

// At the limit, the chain compiles and evaluates: hashing and pulling go down all of it.
TEST(Limits, AChainAtTheDepthLimitEvaluates)
{
    const Graph g = parse(chainText(limits::chainDepth));
    const ExecGraph exec = compile(g, Registry::global());
    Cache cache;
    Evaluator eval(exec, cache);
    const ImagePtr first = eval.pullImage(*exec.resolve("n0"), 1);
    const ImagePtr last = eval.pullImage(*exec.resolve("n" + std::to_string(limits::chainDepth - 1)), 1);
    ASSERT_TRUE(first && last);
    // An odd number of Inverts: the colour turned once.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(last->at(1, 1, c), 1 - first->at(1, 1, c), 1e-5) << c;
    EXPECT_THAT(compileError(parse(chainText(limits::chainDepth + 1))), HasSubstr("at most 1000 nodes long"));
}

// Two groups that hand their input to their output, each fed by the other: resolving either's
// output went round for ever, by recursion, until the stack overflowed.
TEST(Limits, ACycleThroughGroupPortsIsRefused)
{
    TempDir dir;
    dir.write("pass.kage", R"({"kage": 1, "group": {"inputs": [{"name": "in"}], "outputs": [{"name": "out", "from": "@in"}]}, "nodes": {}})");
    const Graph g = parse(R"({"kage": 1, "nodes": {
        "a": {"type": "Group", "file": "pass.kage", "inputs": {"in": "b"}},
        "b": {"type": "Group", "file": "pass.kage", "inputs": {"in": "a"}}}})", dir.file("g.kage"));
    EXPECT_THAT(compileError(g), HasSubstr("cycle through group ports: "));
}

// Group files each instancing the next ten times: counted before any is expanded, and the error
// names the chain of group nodes that holds them.
TEST(Limits, GroupsThatExpandPastTheNodeLimitAreRefusedNamingTheChain)
{
    TempDir dir;
    const int levels = 7;  // 10^6 Inverts, and the Constant: one past the limit
    for (int l = 0; l < levels; ++l) {
        std::string nodes, previous = "@in";
        if (l == levels - 1) {
            nodes = R"("x": {"type": "Invert", "inputs": {"in": "@in"}})";
            previous = "x";
        } else {
            for (int i = 0; i < 10; ++i) {
                nodes += std::string(i ? ", " : "") + "\"g" + std::to_string(i) + R"(": {"type": "Group", "file": "e)" + std::to_string(l + 1) +
                         R"(.kage", "inputs": {"in": ")" + previous + "\"}}";
                previous = "g" + std::to_string(i);
            }
        }
        dir.write("e" + std::to_string(l) + ".kage", R"({"kage": 1, "group": {"inputs": [{"name": "in"}], "outputs": [{"name": "out", "from": ")" +
                                                         previous + R"("}]}, "nodes": {)" + nodes + "}}");
    }
    const Graph g = parse(R"({"kage": 1, "nodes": {"c": {"type": "Constant"}, "top": {"type": "Group", "file": "e0.kage", "inputs": {"in": "c"}}}})",
                          dir.file("g.kage"));
    const std::string msg = compileError(g);
    EXPECT_THAT(msg, HasSubstr("the groups expand to more than 1000000 nodes"));
    EXPECT_THAT(msg, HasSubstr("group node 'top' (e0.kage, 1000000 nodes) > 'g0' (e1.kage, 100000 nodes) >"));
    // One level fewer flattens to 100,001 nodes, under the node limit; as the copies are in a
    // row, that is a chain 100,001 deep, which the depth limit refuses instead.
    const Graph smaller = parse(R"({"kage": 1, "nodes": {"c": {"type": "Constant"}, "top": {"type": "Group", "file": "e1.kage", "inputs": {"in": "c"}}}})",
                                dir.file("g.kage"));
    EXPECT_THAT(compileError(smaller), HasSubstr("a chain may be at most 1000 nodes long"));
}

// A row of 30,000 group nodes that each hand their input through: resolving a link through them
// recursed (a stack overflow at 150,000) and was walked again from every node (20,000 took 77 s).
// Each link is now followed once. The bound tells the two apart with room for any load: the
// quadratic walk would take some 170 s here; the linear one takes well under a second optimised
// and 5 s under AddressSanitizer on a loaded 2-core machine (5 s was the bound once, and failed).
TEST(Limits, ARowOf30000PassThroughGroupsResolvesOnce)
{
    TempDir dir;
    dir.write("pass.kage", R"({"kage": 1, "group": {"inputs": [{"name": "in"}], "outputs": [{"name": "out", "from": "@in"}]}, "nodes": {}})");
    std::string nodes = R"("c": {"type": "Constant"})", previous = "c";
    for (int i = 0; i < 30000; ++i) {
        const std::string name = "p" + std::to_string(i);
        nodes += ", \"" + name + R"(": {"type": "Group", "file": "pass.kage", "inputs": {"in": ")" + previous + "\"}}";
        previous = name;
    }
    const Graph g = parse(R"({"kage": 1, "nodes": {)" + nodes + "}}", dir.file("g.kage"));
    const auto start = std::chrono::steady_clock::now();
    const ExecGraph exec = compile(g, Registry::global());
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 60.0);
    ASSERT_EQ(exec.nodes.size(), 1u);
    const auto src = exec.resolve("p29999");
    ASSERT_TRUE(src);
    EXPECT_EQ(exec.nodes[size_t(src->node)].path, "c");
}

// Merge takes the most stack a node of those measured (graph/limits.h): a chain of them at the
// limit still evaluates on this thread.
TEST(Limits, AChainOfMergesAtTheDepthLimitEvaluates)
{
    std::string nodes = R"("n0": {"type": "Constant", "params": {"width": 4, "height": 4, "color": [0.1, 0.1, 0.1], "alpha": 0.1}})";
    for (int i = 1; i < limits::chainDepth; ++i)
        nodes += ", \"n" + std::to_string(i) + R"(": {"type": "Merge", "inputs": {"A": "n)" + std::to_string(i - 1) + R"(", "B": "n0"}})";
    const Graph g = parse(R"({"kage": 1, "nodes": {)" + nodes + "}}");  // the compiled graph reads its values
    const ExecGraph exec = compile(g, Registry::global());
    Cache cache;
    Evaluator eval(exec, cache);
    const ImagePtr last = eval.pullImage(*exec.resolve("n" + std::to_string(limits::chainDepth - 1)), 1);
    ASSERT_TRUE(last);
    // A over B, a thousand times, of alpha 0.1: the alpha tends to 1.
    EXPECT_NEAR(last->at(1, 1, 3), 1.0f, 1e-4);
}
