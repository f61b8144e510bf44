// The viewer's document: edits, their refusals, undo and redo, keys, dirty state and saving, with
// no window.
#include "apps/kage-view/model/document.h"
#include "apps/kage/render.h"
#include "core/error.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace kage;
using kage::view::Document;
using kage::view::numberValue;

namespace {

const char* smallGraph = R"({
  "kage": 1,
  "settings": {"frames": "3-17"},
  "nodes": {
    "bg": {"type": "Constant", "params": {"width": 64, "height": 32}},
    "tint": {"type": "Tint", "inputs": {"in": "bg"}},
    "blur": {"type": "Blur", "inputs": {"in": "tint"}},
    "out": {"type": "Write", "inputs": {"in": "blur"}, "params": {"file": "out.####.png"}}
  }
}
)";

std::string readText(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

// A node type with a port of another type than "image", for the type check.
class NumberSource final : public NodeType {
public:
    NumberSource() : NodeType("NumberSource", 1, "gives a number")
    {
        addOutput({"out", "number", false, "a number"});
    }
    Result compute(const Context&, int) const override { return {}; }
};

struct DocumentTest : ::testing::Test {
    kage::testing::TempDir tmp{"view_document"};
    std::string path = tmp.write("small.kage", smallGraph);
    Document doc{Registry::global()};
    void SetUp() override { doc.open(path); }
};

} // namespace

TEST_F(DocumentTest, OpensWithTheGraphsFramesAndIsClean)
{
    EXPECT_EQ(doc.graph().nodes.size(), 4u);
    EXPECT_EQ(doc.frameRange(), (FrameRange{3, 17}));
    EXPECT_EQ(doc.frame(), 3);
    EXPECT_FALSE(doc.dirty());
    EXPECT_FALSE(doc.canUndo());
    // The viewed node is what the Write writes.
    EXPECT_EQ(doc.viewed(), "blur");
}

TEST_F(DocumentTest, MissingGraphFileNamesIt)
{
    Document d(Registry::global());
    const std::string msg = kage::testing::errorMessage([&] { d.open(tmp.file("nope.kage")); });
    EXPECT_NE(msg.find("nope.kage"), std::string::npos) << msg;
}

TEST_F(DocumentTest, SetParamThenUndoRedoRestoresEachState)
{
    doc.setParam("blur", "sigma", numberValue(2.5));
    EXPECT_TRUE(doc.dirty());
    EXPECT_DOUBLE_EQ(doc.paramAt("blur", "sigma").x(), 2.5);
    doc.setParam("blur", "sigma", numberValue(4));
    doc.undo();
    EXPECT_DOUBLE_EQ(doc.paramAt("blur", "sigma").x(), 2.5);
    doc.undo();
    EXPECT_DOUBLE_EQ(doc.paramAt("blur", "sigma").x(), 0);
    EXPECT_FALSE(doc.isSet("blur", "sigma"));
    EXPECT_FALSE(doc.dirty()) << "undone back to the saved state";
    doc.redo();
    doc.redo();
    EXPECT_DOUBLE_EQ(doc.paramAt("blur", "sigma").x(), 4);
    EXPECT_TRUE(doc.dirty());
    EXPECT_FALSE(doc.canRedo());
}

TEST_F(DocumentTest, OutOfRangeAndUnknownParametersAreRefusedAndChangeNothing)
{
    std::string msg = kage::testing::errorMessage([&] { doc.setParam("blur", "sigma", numberValue(-1)); });
    EXPECT_NE(msg.find("sigma"), std::string::npos) << msg;
    msg = kage::testing::errorMessage([&] { doc.setParam("blur", "sigmaa", numberValue(1)); });
    EXPECT_NE(msg.find("no parameter 'sigmaa'"), std::string::npos) << msg;
    EXPECT_FALSE(doc.canUndo());
    EXPECT_FALSE(doc.dirty());
}

TEST_F(DocumentTest, AGestureIsOneUndoStep)
{
    doc.beginGesture("drag sigma");
    for (int i = 1; i <= 10; ++i) doc.setParam("blur", "sigma", numberValue(double(i)));
    doc.endGesture();
    EXPECT_EQ(doc.undoLabel(), "drag sigma");
    doc.undo();
    EXPECT_DOUBLE_EQ(doc.paramAt("blur", "sigma").x(), 0);
    EXPECT_FALSE(doc.canUndo());
}

TEST_F(DocumentTest, KeysAtTheCurrentFrameAnimateAndEditsOfAnAnimatedParameterSetKeys)
{
    doc.setFrame(5);
    doc.setParam("tint", "opacity", numberValue(0.2));
    doc.setKey("tint", "opacity");
    EXPECT_TRUE(doc.animated("tint", "opacity"));
    EXPECT_TRUE(doc.hasKeyAt("tint", "opacity", 5));
    doc.setFrame(15);
    doc.setParam("tint", "opacity", numberValue(0.8));  // keyed: a new key at 15
    EXPECT_TRUE(doc.hasKeyAt("tint", "opacity", 15));
    EXPECT_NEAR(doc.paramAt("tint", "opacity", 10).x(), 0.5, 1e-9);
    EXPECT_NEAR(doc.paramAt("tint", "opacity", 5).x(), 0.2, 1e-9);
    doc.removeKey("tint", "opacity");
    EXPECT_FALSE(doc.hasKeyAt("tint", "opacity", 15));
    EXPECT_NEAR(doc.paramAt("tint", "opacity", 15).x(), 0.2, 1e-9) << "one key left: it holds";
    doc.setFrame(5);
    doc.removeKey("tint", "opacity");
    EXPECT_FALSE(doc.animated("tint", "opacity"));
    EXPECT_NEAR(doc.paramAt("tint", "opacity", 9).x(), 0.2, 1e-9) << "the last key's value stays as the constant";
    EXPECT_NE(kage::testing::errorMessage([&] { doc.removeKey("tint", "opacity"); }).find("no key at frame 5"), std::string::npos);
    // Undo walks back through the key edits.
    doc.undo();
    doc.undo();
    EXPECT_TRUE(doc.hasKeyAt("tint", "opacity", 15));
}

TEST_F(DocumentTest, AddConnectDisconnectDelete)
{
    const std::string n = doc.addNode("Blur", "", kage::view::NodePosition{10, 20});
    EXPECT_EQ(n, "blur2") << "made unique";
    EXPECT_EQ(doc.position(n)->x, 10);
    doc.connect("blur", "", n, "in");
    EXPECT_EQ(doc.graph().find(n)->inputs.at("in").node, "blur");
    doc.connect(n, "", "out", "in");
    EXPECT_EQ(doc.graph().find("out")->inputs.at("in").node, n);
    doc.disconnect("out", "in");
    EXPECT_FALSE(doc.graph().find("out")->inputs.count("in"));
    doc.deleteNodes({"blur"});
    EXPECT_FALSE(doc.graph().find("blur"));
    EXPECT_FALSE(doc.graph().find(n)->inputs.count("in")) << "links from a deleted node go with it";
    for (int i = 0; i < 4; ++i) doc.undo();
    EXPECT_TRUE(doc.graph().find(n)) << "four undos leave the node added";
    doc.undo();
    EXPECT_FALSE(doc.graph().find(n));
    EXPECT_FALSE(doc.canUndo());
    EXPECT_EQ(doc.graph().find("out")->inputs.at("in").node, "blur");
}

TEST_F(DocumentTest, DeletingTheSelectionItself)
{
    // What the node editor's Del does: the selection, passed as it is, is emptied by the delete.
    doc.select("blur");
    doc.select("out", true);
    ASSERT_EQ(doc.selection().size(), 2u);
    doc.deleteNodes(doc.selection());
    EXPECT_FALSE(doc.graph().find("blur"));
    EXPECT_FALSE(doc.graph().find("out"));
    EXPECT_TRUE(doc.selection().empty());
}

TEST_F(DocumentTest, CyclesAreRefusedWithAMessage)
{
    const std::string msg = kage::testing::errorMessage([&] { doc.connect("blur", "", "tint", "in"); });
    EXPECT_NE(msg.find("cycle"), std::string::npos) << msg;
    EXPECT_NE(kage::testing::errorMessage([&] { doc.connect("tint", "", "tint", "in"); }).find("cycle"), std::string::npos);
    EXPECT_EQ(doc.graph().find("tint")->inputs.at("in").node, "bg");
    EXPECT_FALSE(doc.canUndo());
}

TEST_F(DocumentTest, PortTypeMismatchIsRefused)
{
    Registry local(&Registry::global());
    local.add(std::make_unique<NumberSource>());
    Document d(local);
    d.open(path);
    const std::string num = d.addNode("NumberSource");
    const std::string msg = kage::testing::errorMessage([&] { d.connect(num, "", "blur", "in"); });
    EXPECT_NE(msg.find("gives number"), std::string::npos) << msg;
    EXPECT_NE(msg.find("takes image"), std::string::npos) << msg;
    EXPECT_NE(kage::testing::errorMessage([&] { d.connect("bg", "", "blur", "nope"); }).find("no input 'nope'"), std::string::npos);
}

TEST_F(DocumentTest, RenameUpdatesLinksAndRefusesTakenOrBadNames)
{
    doc.renameNode("tint", "grade");
    EXPECT_EQ(doc.graph().find("blur")->inputs.at("in").node, "grade");
    EXPECT_NE(kage::testing::errorMessage([&] { doc.renameNode("grade", "bg"); }).find("exists"), std::string::npos);
    EXPECT_NE(kage::testing::errorMessage([&] { doc.renameNode("grade", "a b"); }).find("letters"), std::string::npos);
    doc.undo();
    EXPECT_TRUE(doc.graph().find("tint"));
    EXPECT_EQ(doc.graph().find("blur")->inputs.at("in").node, "tint");
}

TEST_F(DocumentTest, SaveWritesTheTextFormatThatReloadsAndClearsDirty)
{
    doc.setParam("blur", "sigma", numberValue(3));
    doc.moveNode("blur", {100, 50});
    const std::string out = tmp.file("saved.kage");
    doc.saveAs(out);
    EXPECT_FALSE(doc.dirty());
    EXPECT_EQ(doc.path(), out);
    const Graph g = loadGraph(out, Registry::global());
    EXPECT_DOUBLE_EQ(g.find("blur")->params.at("sigma").constant().x(), 3);
    EXPECT_NE(g.find("blur")->metadata.find("100"), std::string::npos);
    // Byte-identical with what the format writes for the same graph.
    EXPECT_EQ(readText(out), saveGraph(g, Registry::global()));
    doc.setParam("blur", "sigma", numberValue(5));
    EXPECT_TRUE(doc.dirty());
    doc.save();
    EXPECT_FALSE(doc.dirty());
    EXPECT_DOUBLE_EQ(loadGraph(out, Registry::global()).find("blur")->params.at("sigma").constant().x(), 5);
}

TEST_F(DocumentTest, UnchangedGraphSavesByteIdentically)
{
    const std::string out = tmp.file("same.kage");
    doc.saveAs(out);
    EXPECT_EQ(readText(out), saveGraph(loadGraph(path, Registry::global()), Registry::global()));
}

TEST(DocumentGroups, EnterAndLeaveTheShadowGroupReadOnly)
{
    kage::testing::TempDir tmp("view_groups");
    const std::string path = tmp.write("g.kage", R"({"kage": 1, "nodes": {
      "bg": {"type": "Constant", "params": {"width": 32, "height": 32}},
      "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "bg"}}}})");
    Document doc(Registry::global());
    doc.open(path);
    doc.setParam("shadow", "light_azimuth", numberValue(60));
    EXPECT_DOUBLE_EQ(doc.paramAt("shadow", "light_azimuth").x(), 60);
    EXPECT_NE(doc.paramSpec("shadow", "ground_row"), nullptr);
    doc.enterGroup("shadow");
    EXPECT_TRUE(doc.insideGroup());
    EXPECT_TRUE(doc.shownGraph().find("project"));
    EXPECT_FALSE(doc.shownGraph().find("bg"));
    doc.select("project");
    EXPECT_NE(kage::testing::errorMessage([&] { doc.addNode("Blur"); }).find("read-only"), std::string::npos);
    doc.leaveGroup();
    EXPECT_FALSE(doc.insideGroup());
    EXPECT_EQ(doc.selected(), "shadow");
    EXPECT_NE(kage::testing::errorMessage([&] { doc.enterGroup("bg"); }).find("not a group"), std::string::npos);
    // A group from the library is added as a graph file names it.
    const std::string added = doc.addNode("shadow.kage");
    EXPECT_EQ(added, "shadow2");
    EXPECT_TRUE(doc.graph().find(added)->group);
}

TEST(DocumentViewed, StartsOnTheWrittenNodeThatGathersMost)
{
    kage::testing::TempDir tmp("view_viewed");
    const std::string path = tmp.write("g.kage", R"({"kage": 1, "nodes": {
      "bg": {"type": "Constant", "params": {"width": 16, "height": 16}},
      "fg": {"type": "Constant", "params": {"width": 16, "height": 16, "alpha": 0.5}},
      "comp": {"type": "Composite", "inputs": {"A": "fg", "B": "bg"}},
      "a_layer": {"type": "Write", "inputs": {"in": "fg"}, "params": {"file": "fg.png"}},
      "z_comp": {"type": "Write", "inputs": {"in": "comp"}, "params": {"file": "comp.png"}}}})");
    Document doc(Registry::global());
    doc.open(path);
    EXPECT_EQ(doc.viewed(), "comp");
}

namespace {

// Frames first..last (at most 9) of a 4 x 4 sequence `name`.####.png in the folder.
void writeSequence(const kage::testing::TempDir& tmp, const std::string& name, int first, int last)
{
    for (int f = first; f <= last; ++f) {
        const std::string file = tmp.file(name + ".000" + std::to_string(f) + ".png");
        auto out = OIIO::ImageOutput::create(file);
        ASSERT_TRUE(out);
        const unsigned char px[4 * 4 * 4] = {};
        ASSERT_TRUE(out->open(file, OIIO::ImageSpec(4, 4, 4, OIIO::TypeDesc::UINT8)));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px));
        out->close();
    }
}

} // namespace

TEST(DocumentFrames, WithoutSettingsTheRangeIsTheInputs)
{
    kage::testing::TempDir tmp("view_frames");
    writeSequence(tmp, "f", 3, 5);
    const std::string path = tmp.write("g.kage", R"({"kage": 1, "nodes": {"r": {"type": "Read", "params": {"file": "f.####.png"}}}})");
    Document doc(Registry::global());
    doc.open(path);
    EXPECT_EQ(doc.frameRange(), (FrameRange{3, 5}));
    EXPECT_EQ(doc.frame(), 3) << "it opens on the first frame";
}

// The parameters panel groups by the sections the node type declares: the shadow's fifty
// parameters are not one flat list.
TEST(Document, ParametersComeInTheirNodeTypesSections)
{
    Document doc(Registry::global());
    doc.addNode("ShadowMapProject", "project");
    const std::vector<Document::ParamSection> sections = doc.paramSections("project");
    std::vector<std::string> names;
    size_t count = 0;
    for (const auto& s : sections) {
        names.push_back(s.name);
        count += s.params.size();
        for (const ParamSpec* p : s.params) EXPECT_EQ(p->section, s.name) << p->name;
    }
    EXPECT_EQ(names, (std::vector<std::string>{"camera", "ground", "light", "shadow map", "receivers", "layers", "softness", "shape"}));
    EXPECT_EQ(count, doc.paramSpecs("project").size());
    // A node type without sections is one group with no name.
    doc.addNode("Blur", "blur");
    const auto blur = doc.paramSections("blur");
    ASSERT_EQ(blur.size(), 1u);
    EXPECT_EQ(blur[0].name, "");
}

// A reference plate longer than the shot, feeding no Write: the timeline is what `kage render`
// renders, the shot's frames, not the plate's. (The viewer took every node's range, the render
// its Write nodes', and the two disagreed here.)
TEST(DocumentFrames, TheTimelineIsTheRangeKageRenderRenders)
{
    kage::testing::TempDir tmp("view_frames_render");
    writeSequence(tmp, "shot", 3, 5);
    writeSequence(tmp, "plate", 1, 8);
    const std::string path = tmp.write("g.kage", R"({"kage": 1, "nodes": {
      "shot": {"type": "Read", "params": {"file": "shot.####.png"}},
      "plate": {"type": "Read", "params": {"file": "plate.####.png"}},
      "out": {"type": "Write", "inputs": {"in": "shot"}, "params": {"file": "out.####.png"}}}})");
    RenderOptions options;
    options.graphPath = path;
    options.outputDir = tmp.file("out");
    const RenderSummary summary = render(options);
    std::vector<int> rendered;
    for (const FrameReport& f : summary.frames) rendered.push_back(f.frame);
    EXPECT_EQ(rendered, (std::vector<int>{3, 4, 5}));
    Document doc(Registry::global());
    doc.open(path);
    EXPECT_EQ(doc.frameRange(), (FrameRange{3, 5}));
}
