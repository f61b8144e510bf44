// The text format (graph/format.h): round trips and validation errors with file:line:column.
#include "core/error.h"
#include "graph/format.h"
#include "graph/graph.h"
#include "graph/node_type.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

using namespace kage;
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

namespace {

// A fresh folder under $KAGE_TEST_TMP (or the system's temporary folder), removed afterwards.
// A fresh folder for the test, removed afterwards.
class TempDir : public kage::testing::TempDir {
public:
    TempDir() : kage::testing::TempDir("kage_format_test") {}
};

std::string readText(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    EXPECT_TRUE(bool(in)) << path;
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// "line:column" (both from 1) of the `nth` occurrence of `needle` in `text`.
std::string lineColOf(const std::string& text, const std::string& needle, int nth = 1)
{
    size_t at = std::string::npos;
    for (int i = 0; i < nth; ++i) at = text.find(needle, at == std::string::npos ? 0 : at + 1);
    EXPECT_NE(at, std::string::npos) << "'" << needle << "' not in the test text";
    if (at == std::string::npos) return "?:?";
    int line = 1, col = 1;
    for (size_t i = 0; i < at; ++i) {
        if (text[i] == '\n') {
            ++line;
            col = 1;
        } else {
            ++col;
        }
    }
    return std::to_string(line) + ":" + std::to_string(col);
}

// Parses `text`, expecting it to fail with one kage::Error; returns the message.
std::string loadError(const std::string& text, const std::string& path, const Registry& registry = Registry::global())
{
    try {
        parseGraph(text, path, registry);
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw something other than kage::Error: " << e.what();
        return "";
    }
    ADD_FAILURE() << "no error for:\n" << text;
    return "";
}

std::string loadFileError(const std::string& path)
{
    try {
        loadGraph(path, Registry::global());
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw something other than kage::Error: " << e.what();
        return "";
    }
    ADD_FAILURE() << "no error loading " << path;
    return "";
}

const std::string shotPath = std::string(KAGE_SOURCE_DIR) + "/examples/shot.kage";
const std::string shadowPath = std::string(KAGE_SOURCE_DIR) + "/nodes/shadow.kage";

// A node type whose output is not an image, for port type checks.
class PointsSource : public NodeType {
public:
    PointsSource() : NodeType("PointsSource", 1, "emits points")
    {
        addOutput({"out", "points", false, "a point cloud"});
    }
    Result compute(const Context&, int) const override { return {}; }
};

class PointsSink : public NodeType {
public:
    PointsSink() : NodeType("PointsSink", 1, "takes points")
    {
        addInput({"points", "points", false, "a point cloud"});
        addOutput({"out", imagePort, false, "an image"});
    }
    Result compute(const Context&, int) const override { return {}; }
};

} // namespace

// ---- Round trips ------------------------------------------------------------------------------

TEST(FormatRoundTrip, SavedGraphReloadsAndSavesByteIdentically)
{
    const std::string text = R"({
  "kage": 1,
  "settings": {"frames": "1-48x2,60", "ocio_config": "studio.ocio"},
  "nodes": {
    "src": {"type": "Read", "params": {"file": "plates/a.####.exr", "frame_offset": -3, "missing": "hold"}},
    "soft": {"type": "Blur", "inputs": {"in": "src"}, "params": {"sigma": {"keys": [[1, 0], [10, 4.25, "smooth"], [20, 2, "constant"]]}},
             "ui": {"x": 120, "y": -40.5, "collapsed": true, "label": "soft \"edge\""}},
    "bg": {"type": "Checker", "params": {"color1": [0.1, 0.2, 0.3], "size": 16}},
    "comp": {"type": "Composite", "inputs": {"A": "soft.out", "B": "bg"}, "params": {"operation": "screen"}},
    "out": {"type": "Write", "inputs": {"in": "comp", "in2": "src"}, "params": {"file": "out.####.exr", "layers": "comp,src"}}
  }
})";
    const Graph g1 = parseGraph(text, "roundtrip.kage", Registry::global());
    const std::string saved1 = saveGraph(g1, Registry::global());
    const Graph g2 = parseGraph(saved1, "roundtrip.kage", Registry::global());
    const std::string saved2 = saveGraph(g2, Registry::global());
    EXPECT_EQ(saved1, saved2);

    // The reloaded document is the same document.
    EXPECT_EQ(g1.settings, g2.settings);
    EXPECT_EQ(g2.settings.frames, "1-48x2,60");
    EXPECT_EQ(g2.settings.ocioConfig, "studio.ocio");
    ASSERT_EQ(g1.nodes.size(), g2.nodes.size());
    for (const auto& [name, n1] : g1.nodes) {
        const NodeDesc* n2 = g2.find(name);
        ASSERT_NE(n2, nullptr) << name;
        EXPECT_EQ(n1.type, n2->type) << name;
        EXPECT_EQ(n1.params, n2->params) << name;
        EXPECT_EQ(n1.inputs, n2->inputs) << name;
        EXPECT_EQ(n1.metadata, n2->metadata) << name;
    }
    EXPECT_EQ(g2.find("comp")->inputs.at("A"), (Link{"soft", "out"}));
    EXPECT_EQ(g2.find("src")->params.at("frame_offset").constant().x(), -3);

    // Saving the saved text once more changes nothing either (a fixed point).
    EXPECT_EQ(saveGraph(parseGraph(saved2, "again.kage", Registry::global()), Registry::global()), saved2);
}

TEST(FormatRoundTrip, ExactSavedText)
{
    // Keys sorted at every level, two-space indent, only non-default parameters, floats as floats,
    // ints as ints, keys with their interpolation written out.
    const std::string text = R"({"nodes": {
      "z": {"ui": {"y": 2, "x": 1}, "type": "Blur", "inputs": {"in": "a"},
            "params": {"sigma": {"keys": [[1, 0], [5, 2.5, "smooth"]]}}},
      "a": {"type": "Constant", "params": {"width": 64, "height": 1080, "color": [1, 0.5, 0.5], "alpha": 1}}
    }, "kage": 1})";
    const std::string expected = R"({
  "kage": 1,
  "nodes": {
    "a": {
      "params": {
        "color": [
          1.0,
          0.5,
          0.5
        ],
        "width": 64
      },
      "type": "Constant"
    },
    "z": {
      "inputs": {
        "in": "a"
      },
      "params": {
        "sigma": {
          "keys": [
            [
              1.0,
              0.0,
              "linear"
            ],
            [
              5.0,
              2.5,
              "smooth"
            ]
          ]
        }
      },
      "type": "Blur",
      "ui": {
        "x": 1,
        "y": 2
      }
    }
  }
}
)";
    const std::string saved = saveGraph(parseGraph(text, "exact.kage", Registry::global()), Registry::global());
    EXPECT_EQ(saved, expected);
    EXPECT_EQ(saveGraph(parseGraph(saved, "exact.kage", Registry::global()), Registry::global()), expected);
}

TEST(FormatRoundTrip, ParametersEqualToTheirDefaultsAreNotWritten)
{
    const std::string text = R"({"kage": 1, "nodes": {
      "c": {"type": "Constant", "params": {"color": [0.5, 0.5, 0.5], "alpha": 1.0, "width": 1920, "height": 540}},
      "b": {"type": "Blur", "inputs": {"in": "c"}, "params": {"sigma": 0}},
      "p": {"type": "ShadowMapProject", "inputs": {"occluder": "c"},
            "params": {"camera_distance": "auto", "light_type": "point", "bias": 0.1, "light_azimuth": 31}},
      "w": {"type": "Write", "inputs": {"in": "b"}, "params": {"file": "", "colorspace": "auto", "data_type": "auto"}}
    }})";
    Graph g = parseGraph(text, "defaults.kage", Registry::global());
    // Set through the API as well: a default value stays unwritten however it got there.
    g.find("c")->params["width"] = ParamValue(Registry::global().find("Constant")->param("width")->defaultValue);
    const std::string saved = saveGraph(g, Registry::global());

    EXPECT_THAT(saved, HasSubstr("\"height\": 540"));
    EXPECT_THAT(saved, HasSubstr("\"light_azimuth\": 31.0"));
    for (const char* absent : {"\"color\"", "\"alpha\"", "\"width\"", "\"sigma\"", "\"camera_distance\"", "\"light_type\"",
                               "\"bias\"", "\"file\"", "\"colorspace\"", "\"data_type\""})
        EXPECT_THAT(saved, Not(HasSubstr(absent))) << saved;
    // A node with nothing but defaults has no "params" at all.
    const Graph reloaded = parseGraph(saved, "defaults.kage", Registry::global());
    EXPECT_TRUE(reloaded.find("b")->params.empty());
    EXPECT_TRUE(reloaded.find("w")->params.empty());
    EXPECT_EQ(reloaded.find("c")->params.size(), 1u);
    EXPECT_EQ(reloaded.find("p")->params.size(), 1u);
    // An explicit "auto" that is not the default is written.
    const std::string autoText = R"({"kage": 1, "nodes": {"r": {"type": "Read", "params": {"colorspace": "auto"}},
      "p": {"type": "ShadowMapProject", "inputs": {"occluder": "r"}, "params": {"camera_distance": 100}}}})";
    const std::string autoSaved = saveGraph(parseGraph(autoText, "auto.kage", Registry::global()), Registry::global());
    EXPECT_THAT(autoSaved, HasSubstr("\"camera_distance\": 100.0"));
    EXPECT_THAT(autoSaved, Not(HasSubstr("colorspace")));
}

TEST(FormatRoundTrip, KeysAreWrittenInSortedOrder)
{
    const std::string text = R"({"nodes": {
      "zeta": {"type": "Tint", "params": {"opacity": 0.5, "color": [1, 0, 0]}, "inputs": {"in": "alpha"}, "ui": {"b": 1, "a": 2}},
      "alpha": {"type": "Constant"},
      "mid": {"type": "Composite", "inputs": {"B": "alpha", "A": "zeta"}}
    }, "settings": {"ocio_config": "x.ocio", "frames": "1-3"}, "kage": 1})";
    const std::string saved = saveGraph(parseGraph(text, "sorted.kage", Registry::global()), Registry::global());
    const auto before = [&](const std::string& a, const std::string& b) {
        const size_t pa = saved.find(a), pb = saved.find(b);
        ASSERT_NE(pa, std::string::npos) << a << "\n" << saved;
        ASSERT_NE(pb, std::string::npos) << b << "\n" << saved;
        EXPECT_LT(pa, pb) << a << " should come before " << b << "\n" << saved;
    };
    before("\"kage\"", "\"nodes\"");
    before("\"nodes\"", "\"settings\"");
    before("\"frames\"", "\"ocio_config\"");
    before("\"alpha\": {", "\"mid\": {");
    before("\"mid\": {", "\"zeta\": {");
    before("\"A\": \"zeta\"", "\"B\": \"alpha\"");
    before("\"color\": [", "\"opacity\": 0.5");
    before("\"in\": \"alpha\"", "\"opacity\"");  // zeta: inputs < params < type < ui
    before("\"opacity\"", "\"type\": \"Tint\"");
    before("\"type\": \"Tint\"", "\"ui\"");
    before("\"a\": 2", "\"b\": 1");
}

TEST(FormatRoundTrip, KeyedParametersRoundTrip)
{
    const std::string text = R"({"kage": 1, "nodes": {
      "c": {"type": "Constant", "params": {"color": {"keys": [[1, [1, 0, 0], "constant"], [12.5, [0, 1, 0.25], "spline"], [30, [0, 0, 1]]]}}},
      "p": {"type": "ShadowMapProject", "inputs": {"occluder": "c"},
            "params": {"shift": {"keys": [[-5, [0, 0], "smooth"], [5, [10, -20], "linear"]]},
                       "map_resolution": {"keys": [[1, 512, "constant"], [2, 1024]]}}}
    }})";
    const Graph g = parseGraph(text, "keys.kage", Registry::global());
    const ParamValue& color = g.find("c")->params.at("color");
    ASSERT_TRUE(color.animated());
    ASSERT_EQ(color.keys().size(), 3u);
    EXPECT_EQ(color.keys()[0], (AnimKey{1, {1, 0, 0}, Interp::Constant}));
    EXPECT_EQ(color.keys()[1], (AnimKey{12.5, {0, 1, 0.25}, Interp::Spline}));
    EXPECT_EQ(color.keys()[2], (AnimKey{30, {0, 0, 1}, Interp::Linear}));  // linear when not written
    const ParamValue& shift = g.find("p")->params.at("shift");
    ASSERT_EQ(shift.keys().size(), 2u);
    EXPECT_EQ(shift.keys()[0], (AnimKey{-5, {0, 0, 0}, Interp::Smooth}));
    EXPECT_EQ(shift.keys()[1], (AnimKey{5, {10, -20, 0}, Interp::Linear}));

    const std::string saved = saveGraph(g, Registry::global());
    EXPECT_THAT(saved, HasSubstr("\"keys\""));
    EXPECT_THAT(saved, HasSubstr("\"spline\""));
    const Graph g2 = parseGraph(saved, "keys.kage", Registry::global());
    EXPECT_EQ(g2.find("c")->params.at("color"), color);
    EXPECT_EQ(g2.find("p")->params.at("shift"), shift);
    EXPECT_EQ(g2.find("p")->params.at("map_resolution"), g.find("p")->params.at("map_resolution"));
    EXPECT_EQ(saveGraph(g2, Registry::global()), saved);
    // Int keys stay whole numbers in the text.
    EXPECT_THAT(saved, HasSubstr("1024,"));
    EXPECT_THAT(saved, Not(HasSubstr("1024.0")));
}

TEST(FormatRoundTrip, UiMetadataRoundTrips)
{
    const std::string text = R"({"kage": 1, "nodes": {
      "c": {"type": "Constant", "ui": {"pos": [10, -20.5], "collapsed": true, "note": "key \"light\"", "color": null, "nested": {"z": 1, "a": [1, 2]}}},
      "d": {"type": "Constant", "ui": "just a string"},
      "e": {"type": "Constant"}
    }})";
    const Graph g = parseGraph(text, "ui.kage", Registry::global());
    EXPECT_EQ(g.find("c")->metadata, R"({"collapsed":true,"color":null,"nested":{"a":[1,2],"z":1},"note":"key \"light\"","pos":[10,-20.5]})");
    EXPECT_EQ(g.find("d")->metadata, "\"just a string\"");
    EXPECT_EQ(g.find("e")->metadata, "");
    const std::string saved = saveGraph(g, Registry::global());
    const Graph g2 = parseGraph(saved, "ui.kage", Registry::global());
    for (const char* n : {"c", "d", "e"}) EXPECT_EQ(g2.find(n)->metadata, g.find(n)->metadata) << n;
    EXPECT_EQ(saveGraph(g2, Registry::global()), saved);
    // A node without metadata gets no "ui".
    const size_t e = saved.find("\"e\": {");
    ASSERT_NE(e, std::string::npos);
    EXPECT_EQ(saved.find("\"ui\"", e), std::string::npos);
}

TEST(FormatRoundTrip, ShotExampleReloadsToTheSameSavedText)
{
    const Graph shot = loadGraph(shotPath, Registry::global());
    ASSERT_NE(shot.find("shadow"), nullptr);
    ASSERT_TRUE(shot.find("shadow")->group);
    const ParamValue& az = shot.find("shadow")->params.at("light_azimuth");
    ASSERT_EQ(az.keys().size(), 2u);
    EXPECT_EQ(az.keys()[0], (AnimKey{1, {-40, 0, 0}, Interp::Smooth}));
    EXPECT_EQ(az.keys()[1], (AnimKey{24, {40, 0, 0}, Interp::Linear}));

    const std::string saved = saveGraph(shot, Registry::global());
    // The background colour is the Constant's default: not written.
    EXPECT_THAT(saved, Not(HasSubstr("\"color\"")));
    EXPECT_THAT(saved, HasSubstr("\"file\": \"shadow.kage\""));
    const Graph again = parseGraph(saved, shotPath, Registry::global());
    EXPECT_EQ(saveGraph(again, Registry::global()), saved);
    for (const auto& [name, n] : shot.nodes) {
        const NodeDesc* m = again.find(name);
        ASSERT_NE(m, nullptr) << name;
        EXPECT_EQ(m->inputs, n.inputs) << name;
        EXPECT_LE(m->params.size(), n.params.size()) << name;
        for (const auto& [p, v] : m->params) EXPECT_EQ(v, n.params.at(p)) << name << "." << p;
    }
}

TEST(FormatRoundTrip, EveryExampleReloadsToTheSameSavedText)
{
    int count = 0;
    for (const auto& e : fs::directory_iterator(std::string(KAGE_SOURCE_DIR) + "/examples")) {
        if (e.path().extension() != ".kage") continue;
        ++count;
        const std::string path = e.path().string();
        const std::string saved = saveGraph(loadGraph(path, Registry::global()), Registry::global());
        EXPECT_EQ(saveGraph(parseGraph(saved, path, Registry::global()), Registry::global()), saved) << path;
    }
    EXPECT_GE(count, 1);
}

TEST(FormatRoundTrip, LibraryGroupFileIsKageWrittenAndSavesByteIdentically)
{
    const std::string original = readText(shadowPath);
    const Graph group = loadGraph(shadowPath, Registry::global());
    ASSERT_TRUE(group.interface);
    EXPECT_EQ(saveGraph(group, Registry::global()), original);
}

TEST(FormatRoundTrip, WriteGraphWritesWhatSaveGraphSaysAtomically)
{
    TempDir tmp;
    const Graph shot = loadGraph(shotPath, Registry::global());
    const std::string path = tmp.file("written.kage");
    writeGraph(shot, Registry::global(), path);
    const std::string text = readText(path);
    EXPECT_EQ(text, saveGraph(shot, Registry::global()));
    // Written again over itself: same bytes, and no temporary file left behind.
    writeGraph(loadGraph(path, Registry::global()), Registry::global(), path);
    EXPECT_EQ(readText(path), text);
    int files = 0;
    for (const auto& e : fs::directory_iterator(tmp.path())) {
        (void)e;
        ++files;
    }
    EXPECT_EQ(files, 1);
    // A folder that does not exist: an error naming the file.
    try {
        writeGraph(shot, Registry::global(), tmp.file("no/such/dir/x.kage"));
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_THAT(std::string(e.what()), HasSubstr("x.kage"));
    }
}

// ---- Validation -------------------------------------------------------------------------------

TEST(FormatErrors, MalformedJsonPointsAtTheBadCharacter)
{
    const std::string text = "{\n  \"kage\": 1,\n  \"nodes\": {\n    \"a\": {\"type\": @\"Blur\"}\n  }\n}\n";
    const std::string msg = loadError(text, "bad.kage");
    EXPECT_THAT(msg, StartsWith("bad.kage:" + lineColOf(text, "@") + ":")) << msg;
    EXPECT_THAT(msg, StartsWith("bad.kage:4:19:")) << msg;
    EXPECT_THAT(msg, HasSubstr("malformed JSON"));

    // A trailing comma: the closing brace that follows it is the bad character.
    const std::string trailing = "{\"kage\": 1,\n \"nodes\": {\"a\": {\"type\": \"Blur\"},\n }}";
    EXPECT_THAT(loadError(trailing, "trailing.kage"), StartsWith("trailing.kage:3:2:"));

    // A missing comma: the key that should have followed one.
    const std::string comma = "{\"kage\": 1\n  \"nodes\": {}}";
    EXPECT_THAT(loadError(comma, "comma.kage"), StartsWith("comma.kage:" + lineColOf(comma, "\"nodes\"") + ":"));

    // NaN is not JSON.
    const std::string nan = "{\"kage\": 1, \"nodes\": {\"b\": {\"type\": \"Blur\", \"params\": {\"sigma\": NaN}}}}";
    const std::string nanMsg = loadError(nan, "nan.kage");
    EXPECT_THAT(nanMsg, StartsWith("nan.kage:" + lineColOf(nan, "NaN") + ":")) << nanMsg;
    EXPECT_THAT(nanMsg, HasSubstr("malformed JSON"));

    // Empty text and text cut short.
    EXPECT_THAT(loadError("", "empty.kage"), StartsWith("empty.kage:1:1:"));
    EXPECT_THAT(loadError("{\"kage\": 1, \"nodes\": {", "cut.kage"), StartsWith("cut.kage:1:"));
    // Not an object.
    EXPECT_THAT(loadError("[1, 2]", "array.kage"), StartsWith("array.kage:1:1:"));
}

TEST(FormatErrors, NumberTooLargeForADouble)
{
    // nlohmann reports this one as out_of_range, not parse_error; it must still be a kage::Error
    // at the number's position.
    const std::string text = "{\"kage\": 1, \"nodes\": {\"b\": {\"type\": \"Blur\",\n  \"params\": {\"sigma\": 1e999}}}}";
    const std::string msg = loadError(text, "huge.kage");
    EXPECT_THAT(msg, StartsWith("huge.kage:" + lineColOf(text, "1e999") + ":")) << msg;
}

TEST(FormatErrors, MissingVersion)
{
    const std::string msg = loadError("{\"nodes\": {}}", "noversion.kage");
    EXPECT_THAT(msg, StartsWith("noversion.kage:1:1:"));
    EXPECT_THAT(msg, HasSubstr("\"kage\""));
}

TEST(FormatErrors, VersionNewerThanThisKage)
{
    const std::string text = "{\n  \"nodes\": {},\n  \"kage\": " + std::to_string(formatVersion + 1) + "\n}";
    const std::string msg = loadError(text, "future.kage");
    EXPECT_THAT(msg, StartsWith("future.kage:3:3:")) << msg;
    EXPECT_THAT(msg, HasSubstr("format version " + std::to_string(formatVersion + 1)));
    EXPECT_THAT(msg, HasSubstr("newer"));

    EXPECT_THAT(loadError("{\"kage\": 0, \"nodes\": {}}", "zero.kage"), StartsWith("zero.kage:1:2:"));
    EXPECT_THAT(loadError("{\"kage\": \"1\", \"nodes\": {}}", "string.kage"), StartsWith("string.kage:1:2:"));
    EXPECT_THAT(loadError("{\"kage\": 1.5, \"nodes\": {}}", "float.kage"), StartsWith("float.kage:1:2:"));
}

TEST(FormatErrors, UnknownSection)
{
    const std::string text = "{\n  \"kage\": 1,\n  \"nodes\": {},\n  \"node\": {}\n}";
    const std::string msg = loadError(text, "section.kage");
    EXPECT_THAT(msg, StartsWith("section.kage:4:3:")) << msg;
    EXPECT_THAT(msg, HasSubstr("unknown section 'node'"));
    EXPECT_THAT(msg, HasSubstr("did you mean 'nodes'"));

    const std::string setting = "{\"kage\": 1, \"nodes\": {},\n \"settings\": {\"frames\": \"1-2\", \"fps\": \"24\"}}";
    const std::string smsg = loadError(setting, "setting.kage");
    EXPECT_THAT(smsg, StartsWith("setting.kage:" + lineColOf(setting, "\"fps\"") + ":")) << smsg;
    EXPECT_THAT(smsg, HasSubstr("'fps'"));
}

TEST(FormatErrors, UnknownNodeTypeSuggestsANearMiss)
{
    const std::string text = R"({
  "kage": 1,
  "nodes": {
    "plate": {"type": "Read"},
    "soft": {"inputs": {"in": "plate"},
             "type": "Blurr"}
  }
})";
    const std::string msg = loadError(text, "type.kage");
    EXPECT_THAT(msg, StartsWith("type.kage:" + lineColOf(text, "\"type\": \"Blurr\"") + ":")) << msg;
    EXPECT_THAT(msg, StartsWith("type.kage:6:14:")) << msg;
    EXPECT_THAT(msg, HasSubstr("'soft'"));
    EXPECT_THAT(msg, HasSubstr("'Blurr'"));
    EXPECT_THAT(msg, HasSubstr("did you mean 'Blur'"));

    const std::string far = R"({"kage": 1, "nodes": {"x": {"type": "Frobnicator"}}})";
    const std::string farMsg = loadError(far, "far.kage");
    EXPECT_THAT(farMsg, HasSubstr("'Frobnicator'"));
    EXPECT_THAT(farMsg, Not(HasSubstr("did you mean")));

    const std::string field = "{\"kage\": 1, \"nodes\": {\"x\": {\"type\": \"Blur\",\n \"input\": {}}}}";
    const std::string fmsg = loadError(field, "field.kage");
    EXPECT_THAT(fmsg, StartsWith("field.kage:2:2:")) << fmsg;
    EXPECT_THAT(fmsg, HasSubstr("did you mean 'inputs'"));
}

TEST(FormatErrors, UnknownParameter)
{
    const std::string text = R"({"kage": 1, "nodes": {
  "plate": {"type": "Read"},
  "soft": {"type": "Blur", "inputs": {"in": "plate"},
           "params": {"sigmaa": 2}}
}})";
    const std::string msg = loadError(text, "param.kage");
    EXPECT_THAT(msg, StartsWith("param.kage:4:23:")) << msg;
    EXPECT_THAT(msg, HasSubstr("'soft'"));
    EXPECT_THAT(msg, HasSubstr("unknown parameter 'sigmaa'"));
    EXPECT_THAT(msg, HasSubstr("did you mean 'sigma'"));
}

TEST(FormatErrors, WrongValueType)
{
    const std::string text = R"({"kage": 1, "nodes": {
  "soft": {"type": "Blur", "params": {"sigma": "NaN"}}
}})";
    const std::string msg = loadError(text, "wrongtype.kage");
    EXPECT_THAT(msg, StartsWith("wrongtype.kage:" + lineColOf(text, "\"sigma\"") + ":")) << msg;
    EXPECT_THAT(msg, HasSubstr("'soft'"));
    EXPECT_THAT(msg, HasSubstr("'sigma'"));
    EXPECT_THAT(msg, HasSubstr("expects a float"));

    // An array of the wrong size, a number for a string, a number for a bool, a float for an int.
    const struct {
        const char* params;
        const char* type;
        const char* param;
    } cases[] = {
        {R"({"color": [1, 0.5]})", "Constant", "color"},
        {R"({"color": 0.5})", "Constant", "color"},
        {R"({"color": [1, "x", 0]})", "Constant", "color"},
        {R"({"file": 7})", "Read", "file"},
        {R"({"width": 10.5})", "Constant", "width"},
        {R"({"width": true})", "Constant", "width"},
        {R"({"missing": ["hold"]})", "Read", "missing"},
    };
    for (const auto& c : cases) {
        const std::string t = std::string("{\"kage\": 1, \"nodes\": {\"n\": {\"type\": \"") + c.type +
                              "\",\n  \"params\": " + c.params + "}}}";
        const std::string m = loadError(t, "case.kage");
        EXPECT_THAT(m, StartsWith("case.kage:" + lineColOf(t, std::string("\"") + c.param + "\"") + ":")) << m;
        EXPECT_THAT(m, HasSubstr(std::string("'") + c.param + "'")) << m;
    }
}

TEST(FormatErrors, OutOfRangeValue)
{
    const std::string text = R"({"kage": 1, "nodes": {
  "soft": {"type": "Blur",
           "params": {"sigma": -1}}
}})";
    const std::string msg = loadError(text, "range.kage");
    EXPECT_THAT(msg, StartsWith("range.kage:3:23:")) << msg;
    EXPECT_THAT(msg, HasSubstr("'soft'"));
    EXPECT_THAT(msg, HasSubstr("'sigma'"));
    EXPECT_THAT(msg, HasSubstr("out of range"));

    // Out of range inside keys too.
    const std::string keyed = R"({"kage": 1, "nodes": {"soft": {"type": "Blur", "params": {"sigma": {"keys": [[1, 2], [5, -3]]}}}}})";
    const std::string kmsg = loadError(keyed, "keyrange.kage");
    EXPECT_THAT(kmsg, StartsWith("keyrange.kage:" + lineColOf(keyed, "\"sigma\"") + ":")) << kmsg;
    EXPECT_THAT(kmsg, HasSubstr("out of range"));
    EXPECT_THAT(kmsg, HasSubstr("frame 5"));
}

TEST(FormatErrors, OddEnumValue)
{
    const std::string text = R"({"kage": 1, "nodes": {
  "bg": {"type": "Constant"},
  "comp": {"type": "Composite", "inputs": {"B": "bg"}, "params": {"operation": "overr"}}
}})";
    const std::string msg = loadError(text, "enum.kage");
    EXPECT_THAT(msg, StartsWith("enum.kage:" + lineColOf(text, "\"operation\"") + ":")) << msg;
    EXPECT_THAT(msg, HasSubstr("'comp'"));
    EXPECT_THAT(msg, HasSubstr("'operation'"));
    EXPECT_THAT(msg, HasSubstr("\"overr\" is not one of over under multiply screen plus"));
}

TEST(FormatErrors, UnknownInputPort)
{
    const std::string text = R"({"kage": 1, "nodes": {
  "bg": {"type": "Constant"},
  "soft": {"type": "Blur", "inputs": {
    "inn": "bg"}}
}})";
    const std::string msg = loadError(text, "port.kage");
    EXPECT_THAT(msg, StartsWith("port.kage:4:5:")) << msg;
    EXPECT_THAT(msg, HasSubstr("'soft'"));
    EXPECT_THAT(msg, HasSubstr("unknown input 'inn'"));
    EXPECT_THAT(msg, HasSubstr("did you mean 'in'"));
    // On a group node: the group's ports.
    const std::string group = R"({"kage": 1, "nodes": {"bg": {"type": "Constant"},
  "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"sorce": "bg"}}}})";
    const std::string gmsg = loadError(group, "groupport.kage");
    EXPECT_THAT(gmsg, StartsWith("groupport.kage:" + lineColOf(group, "\"sorce\"") + ":")) << gmsg;
    EXPECT_THAT(gmsg, HasSubstr("'shadow'"));
    EXPECT_THAT(gmsg, HasSubstr("did you mean 'source'"));
}

TEST(FormatErrors, LinkToAMissingNode)
{
    const std::string text = R"({"kage": 1, "nodes": {
  "background": {"type": "Constant"},
  "soft": {"type": "Blur", "inputs": {"in": "backgroud"}}
}})";
    const std::string msg = loadError(text, "missing.kage");
    EXPECT_THAT(msg, StartsWith("missing.kage:3:39:")) << msg;
    EXPECT_THAT(msg, HasSubstr("'soft'"));
    EXPECT_THAT(msg, HasSubstr("'in'"));
    EXPECT_THAT(msg, HasSubstr("missing node 'backgroud'"));
    EXPECT_THAT(msg, HasSubstr("did you mean 'background'"));

    // A missing output of an existing node.
    const std::string out = R"({"kage": 1, "nodes": {"bg": {"type": "Constant"}, "soft": {"type": "Blur", "inputs": {"in": "bg.alpha"}}}})";
    const std::string omsg = loadError(out, "output.kage");
    EXPECT_THAT(omsg, StartsWith("output.kage:" + lineColOf(out, "\"in\"") + ":")) << omsg;
    EXPECT_THAT(omsg, HasSubstr("'bg.alpha'"));

    // "@port" outside a group.
    const std::string at = R"({"kage": 1, "nodes": {"soft": {"type": "Blur", "inputs": {"in": "@source"}}}})";
    const std::string amsg = loadError(at, "at.kage");
    EXPECT_THAT(amsg, StartsWith("at.kage:" + lineColOf(at, "\"in\"") + ":")) << amsg;
    EXPECT_THAT(amsg, HasSubstr("'@source'"));
}

TEST(FormatErrors, SelfLink)
{
    const std::string text = R"({"kage": 1, "nodes": {
  "loop": {"type": "Blur", "inputs": {"in": "loop"}}
}})";
    const std::string msg = loadError(text, "self.kage");
    EXPECT_THAT(msg, StartsWith("self.kage:" + lineColOf(text, "\"in\"") + ":")) << msg;
    EXPECT_THAT(msg, HasSubstr("'loop'"));
    EXPECT_THAT(msg, HasSubstr("'in'"));
    EXPECT_THAT(msg, HasSubstr("itself"));
}

TEST(FormatErrors, PortTypeMismatch)
{
    Registry reg(&Registry::global());
    reg.add(std::make_unique<PointsSource>());
    reg.add(std::make_unique<PointsSink>());
    const std::string text = R"({"kage": 1, "nodes": {
  "pts": {"type": "PointsSource"},
  "soft": {"type": "Blur", "inputs": {"in": "pts"}}
}})";
    const std::string msg = loadError(text, "mismatch.kage", reg);
    EXPECT_THAT(msg, StartsWith("mismatch.kage:" + lineColOf(text, "\"in\"") + ":")) << msg;
    EXPECT_THAT(msg, HasSubstr("'soft'"));
    EXPECT_THAT(msg, HasSubstr("'in'"));
    EXPECT_THAT(msg, HasSubstr("takes image"));
    EXPECT_THAT(msg, HasSubstr("gives points"));

    // The other way round, and the right way round loads.
    const std::string back = R"({"kage": 1, "nodes": {"img": {"type": "Constant"}, "sink": {"type": "PointsSink", "inputs": {"points": "img"}}}})";
    EXPECT_THAT(loadError(back, "back.kage", reg), HasSubstr("takes points, but 'img' gives image"));
    const std::string good = R"({"kage": 1, "nodes": {"pts": {"type": "PointsSource"}, "sink": {"type": "PointsSink", "inputs": {"points": "pts"}}}})";
    EXPECT_NO_THROW(parseGraph(good, "good.kage", reg));
    // The global registry does not know the local types.
    EXPECT_THAT(loadError(good, "global.kage"), HasSubstr("unknown node type 'PointsSource'"));
}

// Found by fuzz_graph: a group's name given as a list was nlohmann's own type_error, uncaught.
// Each member of the interface of the wrong kind is one error naming it, and a port's its port.
TEST(FormatErrors, GroupInterfaceMembersOfTheWrongKind)
{
    const auto group = [](const std::string& members) {
        return R"({"kage": 1, "group": {)" + members + R"(, "outputs": [{"name": "out", "from": "b"}]},
 "nodes": {"b": {"type": "Blur", "inputs": {"in": "@src"}}}})";
    };
    EXPECT_THAT(loadError(group(R"("name": [1], "inputs": [{"name": "src"}])"), "g.kage"), HasSubstr("group \"name\" is a string, not"));
    EXPECT_THAT(loadError(group(R"("doc": 3, "inputs": [{"name": "src"}])"), "g.kage"), HasSubstr("group \"doc\" is a string, not"));
    EXPECT_THAT(loadError(group(R"("inputs": [{"name": "src", "type": 7}])"), "g.kage"), HasSubstr("group port 'src': \"type\" is a string, not"));
    EXPECT_THAT(loadError(group(R"("inputs": [{"name": "src", "optional": "yes"}])"), "g.kage"),
                HasSubstr("group port 'src': \"optional\" is true or false, not"));
    EXPECT_THAT(loadError(group(R"("inputs": [{"name": "src", "doc": {}}])"), "g.kage"), HasSubstr("group port 'src': \"doc\" is a string, not"));
}

TEST(FormatErrors, GroupOutputTypeMismatch)
{
    // A group's output must carry the type it declares, or a consumer would get points as an image.
    TempDir tmp;
    Registry reg(&Registry::global());
    reg.add(std::make_unique<PointsSource>());
    const std::string group = R"({"kage": 1, "nodes": {"pts": {"type": "PointsSource"}},
  "group": {"outputs": [{"name": "out", "from": "pts"}]}})";
    const std::string gpath = tmp.write("pts_group.kage", group);
    try {
        loadGraph(gpath, reg);
        ADD_FAILURE() << "a group output declared image but fed points loaded";
    } catch (const Error& e) {
        EXPECT_THAT(std::string(e.what()), StartsWith(gpath + ":" + lineColOf(group, "\"outputs\"") + ":")) << e.what();
        EXPECT_THAT(std::string(e.what()), HasSubstr("points"));
    }
    // A group output from a missing output of an existing inner node.
    const std::string missing = R"({"kage": 1, "nodes": {"c": {"type": "Constant"}},
  "group": {"outputs": [{"name": "out", "from": "c.nope"}]}})";
    const std::string mpath = tmp.write("missing_out.kage", missing);
    const std::string msg = loadFileError(mpath);
    EXPECT_THAT(msg, StartsWith(mpath + ":" + lineColOf(missing, "\"outputs\"") + ":")) << msg;
    EXPECT_THAT(msg, HasSubstr("c.nope"));
    // Straight from a group input: it must be one.
    const std::string port = R"({"kage": 1, "nodes": {"c": {"type": "Constant"}},
  "group": {"inputs": [{"name": "source"}], "outputs": [{"name": "out", "from": "@sauce"}]}})";
    const std::string ppath = tmp.write("missing_port.kage", port);
    const std::string pmsg = loadFileError(ppath);
    EXPECT_THAT(pmsg, StartsWith(ppath + ":" + lineColOf(port, "\"outputs\"") + ":")) << pmsg;
    EXPECT_THAT(pmsg, HasSubstr("'@sauce'"));
    // And of the declared type.
    const std::string typed = R"({"kage": 1, "nodes": {"c": {"type": "Constant"}},
  "group": {"inputs": [{"name": "source", "type": "points"}], "outputs": [{"name": "out", "from": "@source"}]}})";
    const std::string tpath = tmp.write("typed_port.kage", typed);
    EXPECT_THAT(loadFileError(tpath), HasSubstr("is image, but '@source' gives points"));
}

TEST(FormatErrors, KeysOutOfOrder)
{
    const std::string text = R"({"kage": 1, "nodes": {
  "soft": {"type": "Blur",
    "params": {
      "sigma": {"keys": [[10, 1], [5, 2]]}}}
}})";
    const std::string msg = loadError(text, "order.kage");
    EXPECT_THAT(msg, StartsWith("order.kage:4:7:")) << msg;
    EXPECT_THAT(msg, HasSubstr("'soft'"));
    EXPECT_THAT(msg, HasSubstr("'sigma'"));
    EXPECT_THAT(msg, HasSubstr("increasing frame order"));

    // Two keys on one frame, a bad interpolation, a malformed key, keys on a string, empty keys.
    for (const char* params : {R"({"sigma": {"keys": [[1, 1], [1, 2]]}})", R"({"sigma": {"keys": [[1, 1, "bouncy"]]}})",
                               R"({"sigma": {"keys": [[1]]}})", R"({"sigma": {"keys": []}})", R"({"sigma": {"key": [[1, 1]]}})",
                               R"({"sigma": {"keys": [["1", 1]]}})"}) {
        const std::string t = std::string("{\"kage\": 1, \"nodes\": {\"soft\": {\"type\": \"Blur\",\n \"params\": ") + params + "}}}";
        const std::string m = loadError(t, "keys.kage");
        EXPECT_THAT(m, StartsWith("keys.kage:2:13:")) << m;
        EXPECT_THAT(m, HasSubstr("'sigma'")) << m;
    }
    const std::string str = R"({"kage": 1, "nodes": {"r": {"type": "Read", "params": {"file": {"keys": [[1, "a.png"]]}}}}})";
    EXPECT_THAT(loadError(str, "strkeys.kage"), HasSubstr("cannot be keyed"));
}

TEST(FormatErrors, GroupFileThatIncludesItselfDirectly)
{
    TempDir tmp;
    const std::string loop = R"({"kage": 1,
  "nodes": {"again": {"type": "Group",
                      "file": "loop.kage"}},
  "group": {"outputs": [{"name": "out", "from": "again"}]}})";
    const std::string loopPath = tmp.write("loop.kage", loop);
    const std::string shot = R"({"kage": 1, "nodes": {
  "g": {"type": "Group",
        "file": "loop.kage"}
}})";
    const std::string shotFile = tmp.file("shot.kage");
    const std::string msg = loadError(shot, shotFile);
    EXPECT_THAT(msg, StartsWith(shotFile + ":3:9:")) << msg;
    EXPECT_THAT(msg, HasSubstr("'g'"));
    EXPECT_THAT(msg, HasSubstr("includes itself"));
    EXPECT_THAT(msg, HasSubstr("loop.kage:3:23:"));  // where the group file refers to itself
    // Loading the group file on its own fails the same way.
    const std::string own = loadFileError(loopPath);
    EXPECT_THAT(own, StartsWith(loopPath + ":3:23:")) << own;
    EXPECT_THAT(own, HasSubstr("includes itself"));
}

TEST(FormatErrors, GroupFileThatIncludesItselfThroughAnother)
{
    TempDir tmp;
    const std::string a = R"({"kage": 1, "nodes": {
  "b": {"type": "Group", "file": "b.kage"}},
  "group": {"outputs": [{"name": "out", "from": "b"}]}})";
    const std::string b = R"({"kage": 1, "nodes": {
  "a": {"type": "Group", "file": "a.kage"}},
  "group": {"outputs": [{"name": "out", "from": "a"}]}})";
    tmp.write("a.kage", a);
    tmp.write("b.kage", b);
    const std::string shot = R"({"kage": 1, "nodes": {"g": {"type": "Group", "file": "a.kage"}}})";
    const std::string shotFile = tmp.file("shot.kage");
    const std::string msg = loadError(shot, shotFile);
    EXPECT_THAT(msg, StartsWith(shotFile + ":" + lineColOf(shot, "\"file\"") + ":")) << msg;
    EXPECT_THAT(msg, HasSubstr("includes itself"));
    EXPECT_THAT(msg, HasSubstr("a.kage:" + lineColOf(a, "\"file\"") + ":"));
    EXPECT_THAT(msg, HasSubstr("b.kage:" + lineColOf(b, "\"file\"") + ":"));
}

TEST(FormatErrors, MissingGroupFile)
{
    TempDir tmp;
    const std::string shot = R"({"kage": 1, "nodes": {
  "c": {"type": "Constant"},
  "g": {"type": "Group", "inputs": {"source": "c"},
        "file": "no_such_group.kage"}
}})";
    const std::string shotFile = tmp.file("shot.kage");
    const std::string msg = loadError(shot, shotFile);
    EXPECT_THAT(msg, StartsWith(shotFile + ":4:9:")) << msg;
    EXPECT_THAT(msg, HasSubstr("'g'"));
    EXPECT_THAT(msg, HasSubstr("'no_such_group.kage' not found"));

    // A Group without a file, and a plain graph used as a group.
    EXPECT_THAT(loadError(R"({"kage": 1, "nodes": {"g": {"type": "Group"}}})", shotFile), HasSubstr("needs a \"file\""));
    tmp.write("plain.kage", R"({"kage": 1, "nodes": {"c": {"type": "Constant"}}})");
    EXPECT_THAT(loadError(R"({"kage": 1, "nodes": {"g": {"type": "Group", "file": "plain.kage"}}})", shotFile),
                HasSubstr("not a group"));
}

TEST(FormatErrors, ErrorsInsideAGroupFileNameThatFile)
{
    TempDir tmp;
    const std::string group = R"({"kage": 1, "nodes": {
  "soft": {"type": "Blur", "inputs": {"in": "@source"},
    "params": {"sigma": -2}}},
  "group": {"inputs": [{"name": "source"}], "outputs": [{"name": "out", "from": "soft"}]}})";
    const std::string gpath = tmp.write("bad_group.kage", group);
    const std::string shot = R"({"kage": 1, "nodes": {"g": {"type": "Group", "file": "bad_group.kage"}}})";
    const std::string msg = loadError(shot, tmp.file("shot.kage"));
    EXPECT_THAT(msg, HasSubstr(gpath + ":3:16:")) << msg;
    EXPECT_THAT(msg, HasSubstr("out of range"));

    // An unknown promoted parameter set on the group node, and an unknown group input port.
    const std::string ok = R"({"kage": 1, "nodes": {"soft": {"type": "Blur", "inputs": {"in": "@source"}}},
  "group": {"inputs": [{"name": "source"}], "outputs": [{"name": "out", "from": "soft"}], "parameters": {"size": "soft.sigma"}}})";
    tmp.write("ok_group.kage", ok);
    const std::string p = R"({"kage": 1, "nodes": {"g": {"type": "Group", "file": "ok_group.kage", "params": {"sigma": 1}}}})";
    const std::string pmsg = loadError(p, tmp.file("shot.kage"));
    EXPECT_THAT(pmsg, StartsWith(tmp.file("shot.kage") + ":" + lineColOf(p, "\"sigma\"") + ":")) << pmsg;
    EXPECT_THAT(pmsg, HasSubstr("unknown parameter 'sigma'"));
    const std::string i = R"({"kage": 1, "nodes": {"c": {"type": "Constant"}, "g": {"type": "Group", "file": "ok_group.kage", "inputs": {"src": "c"}}}})";
    const std::string imsg = loadError(i, tmp.file("shot.kage"));
    EXPECT_THAT(imsg, StartsWith(tmp.file("shot.kage") + ":" + lineColOf(i, "\"src\"") + ":")) << imsg;
    EXPECT_THAT(imsg, HasSubstr("unknown input 'src'"));
    // A promoted parameter aimed at nothing.
    const std::string bad = R"({"kage": 1, "nodes": {"soft": {"type": "Blur", "inputs": {"in": "@source"}}},
  "group": {"inputs": [{"name": "source"}], "outputs": [{"name": "out", "from": "soft"}], "parameters": {"size": "soft.sigmaa"}}})";
    const std::string bpath = tmp.write("bad_promo.kage", bad);
    const std::string bmsg = loadFileError(bpath);
    EXPECT_THAT(bmsg, StartsWith(bpath + ":" + lineColOf(bad, "\"size\"") + ":")) << bmsg;
    EXPECT_THAT(bmsg, HasSubstr("soft.sigmaa"));
}

// ---- Promoted parameters in the text ----------------------------------------------------------

TEST(FormatRoundTrip, PromotedOverrideOfAKeyedInnerValueSurvivesSaving)
{
    // Inside the group the sigma is keyed; the group node sets it to a constant that happens to be
    // Blur's default. Saving must keep that setting, or the reloaded graph animates again.
    TempDir tmp;
    tmp.write("keyed.kage", R"({"kage": 1, "nodes": {"soft": {"type": "Blur", "inputs": {"in": "@source"},
    "params": {"sigma": {"keys": [[1, 0], [10, 8]]}}}},
  "group": {"inputs": [{"name": "source"}], "outputs": [{"name": "out", "from": "soft"}], "parameters": {"size": "soft.sigma"}}})");
    const std::string shotFile = tmp.file("shot.kage");
    Graph g = parseGraph(R"({"kage": 1, "nodes": {"c": {"type": "Constant"},
      "g": {"type": "Group", "file": "keyed.kage", "inputs": {"source": "c"}, "params": {"size": 0}}}})",
                         shotFile, Registry::global());
    ASSERT_EQ(g.find("g")->params.count("size"), 1u);
    const Graph again = parseGraph(saveGraph(g, Registry::global()), shotFile, Registry::global());
    ASSERT_EQ(again.find("g")->params.count("size"), 1u) << saveGraph(g, Registry::global());
    EXPECT_EQ(again.find("g")->params.at("size"), g.find("g")->params.at("size"));
}

TEST(FormatRoundTrip, PromotedOverrideOfSeveralTargetsSurvivesSaving)
{
    // One promoted parameter drives two inner values that differ inside the group; setting it to
    // the first one's value still sets both, so it must be written.
    TempDir tmp;
    tmp.write("two.kage", R"({"kage": 1, "nodes": {
    "a": {"type": "Blur", "inputs": {"in": "@source"}, "params": {"sigma": 1}},
    "b": {"type": "Blur", "inputs": {"in": "a"}, "params": {"sigma": 3}}},
  "group": {"inputs": [{"name": "source"}], "outputs": [{"name": "out", "from": "b"}], "parameters": {"size": ["a.sigma", "b.sigma"]}}})");
    const std::string shotFile = tmp.file("shot.kage");
    Graph g = parseGraph(R"({"kage": 1, "nodes": {"c": {"type": "Constant"},
      "g": {"type": "Group", "file": "two.kage", "inputs": {"source": "c"}, "params": {"size": 1}}}})",
                         shotFile, Registry::global());
    const std::string saved = saveGraph(g, Registry::global());
    const Graph again = parseGraph(saved, shotFile, Registry::global());
    ASSERT_EQ(again.find("g")->params.count("size"), 1u) << saved;
    // When the value is the inside value of every target, it is the default: not written.
    tmp.write("same.kage", R"({"kage": 1, "nodes": {
    "a": {"type": "Blur", "inputs": {"in": "@source"}, "params": {"sigma": 2}},
    "b": {"type": "Blur", "inputs": {"in": "a"}, "params": {"sigma": 2}}},
  "group": {"inputs": [{"name": "source"}], "outputs": [{"name": "out", "from": "b"}], "parameters": {"size": ["a.sigma", "b.sigma"]}}})");
    const Graph same = parseGraph(R"({"kage": 1, "nodes": {"c": {"type": "Constant"},
      "g": {"type": "Group", "file": "same.kage", "inputs": {"source": "c"}, "params": {"size": 2}}}})",
                                  shotFile, Registry::global());
    EXPECT_THAT(saveGraph(same, Registry::global()), Not(HasSubstr("\"params\""))) << saveGraph(same, Registry::global());
}

TEST(FormatErrors, ABadFrameListInTheSettingsIsCaughtOnLoad)
{
    const std::string text = "{\n  \"kage\": 1,\n  \"settings\": {\"frames\": \"1-x\"},\n  \"nodes\": {}\n}\n";
    try {
        kage::parseGraph(text, "frames.kage", kage::Registry::global());
        FAIL();
    } catch (const kage::Error& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.rfind("frames.kage:3:16:", 0), 0u) << m;
        EXPECT_NE(m.find("'1-x'"), std::string::npos) << m;
    }
}

TEST(FormatErrors, AnIntegerBeyond32BitsIsRefused)
{
    const std::string text = R"({"kage": 1, "nodes": {"p": {"type": "ShadowMapProject", "params": {"reference_frame": 1e19}}}})";
    EXPECT_THROW(kage::parseGraph(text, "big.kage", kage::Registry::global()), kage::Error);
}

// One rule for every name a file gives (graph.h validName), so that none can hold the '.' of a
// link or the '=' of --set: node names, and the ports and promoted parameters of a group.
TEST(FormatErrors, NodeGroupPortAndPromotedParameterNamesFollowOneRule)
{
    const std::string rule = "may hold only ASCII letters and digits, '_' and '-'";
    EXPECT_THAT(loadError(R"({"kage": 1, "nodes": {"my.blur": {"type": "Blur"}}})", "n.kage"), HasSubstr("node name 'my.blur' " + rule));
    const auto group = [](const std::string& inputs, const std::string& output, const std::string& param) {
        return R"({"kage": 1, "nodes": {"b": {"type": "Blur", "inputs": {"in": "@src"}}},
  "group": {"inputs": [{"name": ")" + inputs + R"("}], "outputs": [{"name": ")" + output + R"(", "from": "b"}],
            "parameters": {")" + param + R"(": "b.sigma"}}})";
    };
    EXPECT_NO_THROW(parseGraph(group("src", "out", "blur_sigma"), "g.kage", Registry::global()));
    EXPECT_THAT(loadError(group("src", "out.rgb", "blur_sigma"), "g.kage"), HasSubstr("group output 'out.rgb' " + rule));
    EXPECT_THAT(loadError(group("src", "out", "sigma=2"), "g.kage"), HasSubstr("promoted parameter 'sigma=2' " + rule));
    // An input port that breaks the rule cannot be linked to at all: refused as it is declared.
    const std::string badInput = R"({"kage": 1, "nodes": {"b": {"type": "Blur"}},
  "group": {"inputs": [{"name": "my src"}], "outputs": [{"name": "out", "from": "b"}]}})";
    EXPECT_THAT(loadError(badInput, "g.kage"), HasSubstr("group input 'my src' " + rule));
}

// ---- Limits: nesting and keys given twice --------------------------------------------------------

// nlohmann's dump() recurses a level at a time: a value nested 100,000 deep overflowed the stack
// when the graph was written back. The document is refused as it loads, at the bracket that goes
// one level past the limit.
TEST(FormatLimits, ADocumentNested100000DeepIsRefusedWithOneError)
{
    const auto nested = [](int depth) {
        return R"({"kage": 1, "nodes": {"c": {"type": "Constant", "ui": )" + std::string(size_t(depth), '[') + std::string(size_t(depth), ']') + "}}}";
    };
    const std::string text = nested(100000);
    const std::string msg = loadError(text, "deep.kage");
    // The top object, "nodes" and "c" are three levels: the 98th bracket of "ui" is the 101st.
    EXPECT_EQ(msg, "deep.kage:1:" + std::to_string(text.find('[') + 97 + 1) + ": nested more than 100 levels deep (a graph file's objects and arrays nest at most 100 levels, \"ui\" metadata included)");
    // At the limit it loads and is written back.
    const Graph g = parseGraph(nested(97), "ok.kage", Registry::global());
    EXPECT_EQ(g.nodes.at("c").metadata, std::string(97, '[') + std::string(97, ']'));
    EXPECT_EQ(parseGraph(saveGraph(g, Registry::global()), "ok.kage", Registry::global()).nodes.at("c").metadata, g.nodes.at("c").metadata);
    EXPECT_THAT(loadError(nested(98), "over.kage"), HasSubstr("nested more than 100 levels deep"));
}

// A key given twice kept the second silently: a node defined twice lost the first, and the error
// then spoke of an input left unconnected.
TEST(FormatLimits, AKeyGivenTwiceIsRefusedWhereItIsGivenAgain)
{
    const std::string twice = R"({"kage": 1, "nodes": {
  "blur": {"type": "Blur"},
  "blur": {"type": "Invert"}}})";
    EXPECT_EQ(loadError(twice, "two.kage"), "two.kage:3:3: node 'blur' is defined twice: each node has a name of its own (the second would replace the first)");
    const std::string param = R"({"kage": 1, "nodes": {"blur": {"type": "Blur", "params": {"sigma": 1, "sigma": 2}}}})";
    EXPECT_EQ(loadError(param, "p.kage"), "p.kage:" + lineColOf(param, "\"sigma\"", 2) + ": key 'sigma' is given twice in \"params\": each key is given once (the second would replace the first)");
    // The same key in two different objects is no repeat.
    EXPECT_NO_THROW(parseGraph(R"({"kage": 1, "nodes": {"a": {"type": "Blur", "params": {"sigma": 1}}, "b": {"type": "Blur", "params": {"sigma": 1}}}})", "ok.kage", Registry::global()));
}

TEST(FormatLimits, MessagesSayWhatIsWrong)
{
    EXPECT_EQ(loadError(R"({"kage": 1, "nodes": []})", "n.kage"), "n.kage:1:13: \"nodes\" is an object of nodes by name, not []");
    EXPECT_EQ(loadError(R"({"kage": 1})", "n.kage"), "n.kage:1:1: missing \"nodes\": an object of nodes by name");
    EXPECT_THAT(loadError(R"({"kage": 1, "nodes": {"c": {"type": "Constant", "params": {"width": "x"}}}})", "n.kage"), HasSubstr("parameter 'width' expects an int, got \"x\""));
    EXPECT_THAT(loadError(R"({"kage": 1, "nodes": {"m": {"type": "Merge", "params": {"operation": {"keys": [[1, 0]]}}}}})", "n.kage"), HasSubstr("an enum parameter cannot be keyed"));
    EXPECT_THAT(loadError(R"({"kage": 1, "nodes": {"b": {"type": "Blur", "params": {"sigma": {"keys": [[1e12, 1]]}}}}})", "n.kage"),
                HasSubstr("key at frame 1000000000000 is beyond the frames kage renders (frames run from -100000000 to 100000000)"));
}
