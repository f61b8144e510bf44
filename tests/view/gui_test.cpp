// kage-view's scripted mode, in a real window: each test starts Xvfb with xvfb-run (Mesa's
// software OpenGL draws), runs a list of UI actions on the example shot, and checks the graph
// the app saved and the screenshot it wrote.
#include "apps/kage-view/app/layout.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "tests/apps/kage_process.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

using namespace kage;
using kage_test::contains;
namespace fs = std::filesystem;

namespace {

constexpr int screenW = 1600, screenH = 1000;

// Under the sanitizers, kage-view runs here without LeakSanitizer's check at exit: with Mesa's
// llvmpipe threads and oneTBB's workers still about as the process ends, LeakSanitizer's tracer
// itself crashes ("Tracer caught signal 11 ... LeakSanitizer has encountered a fatal error") and
// the exit code becomes 1: 3 runs in 21 of a script that fails at its first line, on a loaded
// machine (this session's fresh-clone run failed QuittingWithUnsavedChangesAsksFirst so). What
// these tests check is the UI; AddressSanitizer's and UBSan's checks stay on, and the viewer's
// model (document, render worker, scripts, controls) is leak-checked by the view_* unit tests.
#ifdef KAGE_SANITIZE
const std::string sanitizerEnv = "ASAN_OPTIONS=detect_leaks=0 ";
#else
const std::string sanitizerEnv;
#endif

struct ViewRun {
    int code = -1;
    std::string err;
};

// The example shot in a folder of its own, with its drawings.
class ViewerGui : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        dir_ = new fs::path(kage_test::scratch("view_gui"));
        fs::copy_file(fs::path(KAGE_SOURCE_DIR) / "examples/shot.kage", *dir_ / "shot.kage");
        // The drawings are made once for every case (CTest runs each in its own process, and
        // under the sanitizers drawing them takes a while), into a folder renamed into place
        // whole, so a case never sees half of them.
        const char* env = std::getenv("KAGE_TEST_TMP");
        const fs::path base = env && *env ? fs::path(env) : fs::temp_directory_path();
        const fs::path frames = base / "view_gui_frames";
        if (!fs::exists(frames / "walk.0024.png")) {
            const fs::path part = base / ("view_gui_frames." + std::to_string(::getpid()));
            const std::string cmd = std::string(KAGE_MAKE_CHARACTER) + " '" + part.string() + "' > /dev/null";
            ASSERT_EQ(std::system(cmd.c_str()), 0);
            std::error_code ec;
            fs::rename(part, frames, ec);  // another process may have won: its frames are the same
            fs::remove_all(part);
        }
        fs::create_directory_symlink(frames, *dir_ / "frames");
    }
    static void TearDownTestSuite()
    {
        fs::remove_all(*dir_);
        delete dir_;
    }
    static fs::path dir() { return *dir_; }

    // Runs kage-view under a fresh Xvfb with the script; --screenshot and --save into the folder.
    ViewRun view(const std::string& name, const std::string& script, bool withOutputs = true, const std::string& graph = "shot.kage")
    {
        std::ofstream(dir() / (name + ".txt")) << script;
        const std::string out = (dir() / name).string();
        // The X authority file in our own folder (-f): without it xvfb-run makes a temporary
        // folder of its own and exits 5, hiding kage-view's status, when removing that fails.
        const std::string cmd = "cd '" + dir().string() + "' && " + sanitizerEnv + "xvfb-run -a -f '" + out + ".xauth' -s '-screen 0 " + std::to_string(screenW) + "x" +
                                std::to_string(screenH) + "x24' " + KAGE_VIEW_BINARY + " " + graph + " --script " + name + ".txt" +
                                (withOutputs ? " --screenshot '" + out + ".png' --save '" + out + ".kage'" : "") + " > '" + out +
                                ".log' 2>&1";
        const int status = std::system(cmd.c_str());
        ViewRun r;
        r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        r.err = kage_test::slurp(out + ".log");
        return r;
    }

    const NodeDesc& shadowIn(const Graph& g) { return *g.find("shadow"); }

private:
    static fs::path* dir_;
};
fs::path* ViewerGui::dir_ = nullptr;

bool haveXvfb() { return std::system("command -v xvfb-run > /dev/null 2>&1") == 0; }

struct Pixels {
    int w = 0, h = 0;
    std::vector<unsigned char> rgb;
    const unsigned char* at(int x, int y) const { return &rgb[(size_t(y) * size_t(w) + size_t(x)) * 3]; }
};

Pixels readPng(const fs::path& p)
{
    Pixels px;
    auto in = OIIO::ImageInput::open(p.string());
    if (!in) return px;
    px.w = in->spec().width;
    px.h = in->spec().height;
    px.rgb.resize(size_t(px.w) * size_t(px.h) * 3);
    in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.rgb.data());
    return px;
}

// How many pixels of a region satisfy `f(r, g, b)`.
template <class F>
int count(const Pixels& px, const view::Rect& r, F f)
{
    int n = 0;
    for (int y = int(r.y); y < int(r.y + r.h) && y < px.h; ++y)
        for (int x = int(r.x); x < int(r.x + r.w) && x < px.w; ++x) {
            const unsigned char* p = px.at(x, y);
            n += f(int(p[0]), int(p[1]), int(p[2])) ? 1 : 0;
        }
    return n;
}

} // namespace

TEST_F(ViewerGui, DraggingTheLightHandleSetsAzimuthAndElevation)
{
    ASSERT_TRUE(haveXvfb()) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    // The handle goes to disc point (0.5, 0.3): azimuth atan2(0.5, 0.3) = 59.04 degrees, elevation
    // 90 (1 - |(0.5, 0.3)|) = 37.52 degrees, within a pixel of the 60-pixel disc.
    const ViewRun r = view("light", "select shadow\nwait-render\ndrag light-handle 0.5 0.3 16\nwait-render\n");
    ASSERT_EQ(r.code, 0) << r.err;
    const Graph g = loadGraph((dir() / "light.kage").string(), Registry::global());
    const NodeDesc& s = shadowIn(g);
    ASSERT_TRUE(s.params.count("light_elevation")) << "the elevation was not set";
    EXPECT_NEAR(s.params.at("light_elevation").constant().x(), 37.52, 1.0);
    // The azimuth is keyed in the shot: the drag keys it at the current frame (1), and the key at
    // 24 stays.
    const ParamValue& az = s.params.at("light_azimuth");
    ASSERT_TRUE(az.animated());
    EXPECT_NEAR(az.at(1).x(), 59.04, 1.5);
    EXPECT_DOUBLE_EQ(az.at(24).x(), 40);
    // Everything else is as it was.
    const Graph before = loadGraph((dir() / "shot.kage").string(), Registry::global());
    EXPECT_EQ(s.params.at("opacity"), shadowIn(before).params.at("opacity"));
    EXPECT_EQ(g.nodes.size(), before.nodes.size());

    // The screenshot shows the node editor and the picture, not a blank window.
    const Pixels px = readPng(dir() / "light.png");
    ASSERT_EQ(px.w, screenW);
    ASSERT_EQ(px.h, screenH);
    const view::Layout l = view::layoutFor(float(screenW), float(screenH));
    // Node boxes (their body colour) and links (yellowish) in the node editor.
    const int boxes = count(px, l.nodes, [](int r, int g, int b) { return r == 58 && g == 62 && b == 70; });
    const int links = count(px, l.nodes, [](int r, int g, int b) { return r > 150 && g > 150 && b < 140 && std::abs(r - g) < 30; });
    EXPECT_GT(boxes, 20000) << "node boxes";
    EXPECT_GT(links, 300) << "links";
    // The preview: its background (linear 0.5 grey, sRGB 188), the character's blue body, and
    // the shadow, darker grey than the background.
    const int background = count(px, l.viewer, [](int r, int g, int b) { return std::abs(r - 188) <= 2 && std::abs(g - 188) <= 2 && std::abs(b - 188) <= 2; });
    const int blue = count(px, l.viewer, [](int r, int, int b) { return b > r + 80; });
    const int shadow = count(px, l.viewer, [](int r, int g, int b) { return r == g && g == b && r > 100 && r < 180; });
    EXPECT_GT(background, 100000) << "the preview's background";
    EXPECT_GT(blue, 2000) << "the character";
    EXPECT_GT(shadow, 200) << "the shadow";
    // None of that is in the parameters panel's place, so the regions really differ.
    EXPECT_LT(count(px, l.params, [](int r, int g, int b) { return std::abs(r - 188) <= 2 && std::abs(g - 188) <= 2 && std::abs(b - 188) <= 2; }),
              background / 10);
}

TEST_F(ViewerGui, GroundLineShiftAndTipDrags)
{
    ASSERT_TRUE(haveXvfb()) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    const ViewRun r = view("ground", "select shadow\nwait-render\ndrag ground-line 470\nwait-render\n"
                                 "drag shift-handle 500 490\nwait-render\ndrag shadow-tip 700 480\nwait-render\n");
    ASSERT_EQ(r.code, 0) << r.err;
    const Graph g = loadGraph((dir() / "ground.kage").string(), Registry::global());
    const NodeDesc& s = shadowIn(g);
    ASSERT_TRUE(s.params.count("ground_row"));
    // The viewer shows the 960-pixel frame at under one screen pixel a pixel: within 1.5 rows.
    EXPECT_NEAR(s.params.at("ground_row").constant().x(), 470, 1.5);
    ASSERT_TRUE(s.params.count("shift"));
    const Value shift = s.params.at("shift").constant();
    EXPECT_GT(std::abs(shift.v[0]) + std::abs(shift.v[1]), 5) << "the shift moved";
    // The tip drag solved for a light: elevation set, azimuth keyed at frame 1 away from -40.
    ASSERT_TRUE(s.params.count("light_elevation"));
    EXPECT_NE(s.params.at("light_elevation").constant().x(), 45);
    EXPECT_GT(std::abs(s.params.at("light_azimuth").at(1).x() + 40), 1);
}

TEST_F(ViewerGui, UndoInTheScriptRevertsTheDrag)
{
    ASSERT_TRUE(haveXvfb()) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    const ViewRun r = view("undo", "select shadow\nwait-render\ndrag light-handle -0.2 0.6\nundo\nwait-render\n");
    ASSERT_EQ(r.code, 0) << r.err;
    const Graph g = loadGraph((dir() / "undo.kage").string(), Registry::global());
    const Graph before = loadGraph((dir() / "shot.kage").string(), Registry::global());
    EXPECT_EQ(shadowIn(g).params, shadowIn(before).params) << "one drag is one undo step";
}

TEST_F(ViewerGui, BadScriptsAndGraphsExit2WithTheLine)
{
    ASSERT_TRUE(haveXvfb()) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    ViewRun r = view("bad", "select shadow\nslect shadow\n", false);
    EXPECT_EQ(r.code, 2);
    EXPECT_TRUE(contains(r.err, "bad.txt:2: unknown action 'slect'")) << r.err;
    r = view("bad_node", "select nobody\n", false);
    EXPECT_EQ(r.code, 2);
    EXPECT_TRUE(contains(r.err, "bad_node.txt:1: no node 'nobody'")) << r.err;
    r = view("bad_drag", "select background\nwait-render\ndrag light-handle 0 0\n", false);
    EXPECT_EQ(r.code, 2);
    EXPECT_TRUE(contains(r.err, "bad_drag.txt:3: drag light-handle: the control is not on screen")) << r.err;
    const fs::path tmp = dir();
    const std::string cmd = std::string(KAGE_VIEW_BINARY) + " '" + (tmp / "missing.kage").string() + "' > '" + (tmp / "m.log").string() + "' 2>&1";
    const int status = std::system(cmd.c_str());
    EXPECT_EQ(WEXITSTATUS(status), 2);
    EXPECT_TRUE(contains(kage_test::slurp(tmp / "m.log"), "missing.kage: cannot open graph file")) << kage_test::slurp(tmp / "m.log");
}

TEST_F(ViewerGui, ConnectingByDraggingPortToPortAndACycleRefused)
{
    ASSERT_TRUE(haveXvfb()) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    // background -> preview.A replaces the character there; preview -> shadow.source would make a
    // cycle (the shadow feeds the preview) and is refused, leaving the shadow's source as it was.
    const ViewRun r = view("link", "wait-render\ndrag-link background preview.A\nwait-render\ndrag-link preview shadow.source\nwait 2\n");
    ASSERT_EQ(r.code, 0) << r.err;
    const Graph g = loadGraph((dir() / "link.kage").string(), Registry::global());
    EXPECT_EQ(g.find("preview")->inputs.at("A").node, "background");
    EXPECT_EQ(g.find("preview")->inputs.at("B").node, "shadow_over_background");
    EXPECT_EQ(g.find("shadow")->inputs.at("source").node, "character");
}

TEST_F(ViewerGui, KeyboardShortcutsUndoRedoAndSave)
{
    ASSERT_TRUE(haveXvfb()) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    // A copy of the shot of its own, since Ctrl+S writes the graph's own file.
    fs::copy_file(dir() / "shot.kage", dir() / "keys.kage", fs::copy_options::overwrite_existing);
    const ViewRun r = view("keys", "set shadow.opacity 0.3\npress ctrl+z\nset shadow.blur_sigma 7\npress ctrl+z\n"
                                   "press ctrl+shift+z\npress ctrl+s\n",
                           false, "keys.kage");
    ASSERT_EQ(r.code, 0) << r.err;
    const Graph g = loadGraph((dir() / "keys.kage").string(), Registry::global());
    const Graph before = loadGraph((dir() / "shot.kage").string(), Registry::global());
    const NodeDesc& s = shadowIn(g);
    EXPECT_EQ(s.params.at("opacity"), shadowIn(before).params.at("opacity")) << "Ctrl+Z undid the opacity";
    ASSERT_TRUE(s.params.count("blur_sigma"));
    EXPECT_DOUBLE_EQ(s.params.at("blur_sigma").constant().x(), 7) << "Ctrl+Shift+Z redid the blur, and Ctrl+S saved it";
}

TEST_F(ViewerGui, AddingANodeBySearchAndRenamingIt)
{
    ASSERT_TRUE(haveXvfb()) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    // A click on the node editor's empty corner gives it the keyboard; Tab opens the search,
    // "Satur" leaves one match and Enter adds it; F2 renames the new node (selected).
    const view::Layout l = view::layoutFor(float(screenW), float(screenH));
    const int x = int(l.nodes.x + l.nodes.w) - 12, y = int(l.nodes.y + l.nodes.h) - 12;
    const ViewRun r = view("addnode", "wait-render\nclick " + std::to_string(x) + " " + std::to_string(y) +
                                          "\npress tab\ntype Satur\npress enter\npress f2\npress ctrl+a\ntype soft_edges\npress enter\n");
    ASSERT_EQ(r.code, 0) << r.err;
    const Graph g = loadGraph((dir() / "addnode.kage").string(), Registry::global());
    const Graph before = loadGraph((dir() / "shot.kage").string(), Registry::global());
    EXPECT_EQ(g.nodes.size(), before.nodes.size() + 1);
    const NodeDesc* added = g.find("soft_edges");
    ASSERT_NE(added, nullptr) << "no node 'soft_edges' in the saved graph";
    EXPECT_EQ(added->type, "Saturation");
}

TEST_F(ViewerGui, QuittingWithUnsavedChangesAsksFirst)
{
    ASSERT_TRUE(haveXvfb()) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    fs::copy_file(dir() / "shot.kage", dir() / "quit.kage", fs::copy_options::overwrite_existing);
    const std::string original = kage_test::slurp(dir() / "quit.kage");
    // Cancel keeps the window open (the script goes on to ask again); Quit without saving closes
    // it before the screenshot, and the file is as it was.
    ViewRun r = view("quit", "set shadow.opacity 0.3\nclose\nexpect-dialog Unsaved changes\npress-button Cancel\nwait 3\n"
                             "screenshot quit_open.png\nclose\nexpect-dialog Unsaved changes\npress-button Quit without saving\nwait 5\nscreenshot quit_late.png\n",
                     false, "quit.kage");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir() / "quit_open.png")) << "Cancel closed the window";
    EXPECT_FALSE(fs::exists(dir() / "quit_late.png")) << "the window stayed open after Quit without saving";
    EXPECT_EQ(kage_test::slurp(dir() / "quit.kage"), original);
    // Nothing to save: closing closes at once.
    r = view("quit_clean", "close\nwait 5\nscreenshot quit_clean_late.png\n", false, "quit.kage");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(fs::exists(dir() / "quit_clean_late.png"));
    // And a dialog the script expects but that never opens fails the script, naming the line.
    r = view("no_dialog", "expect-dialog Unsaved changes\n", false, "quit.kage");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "no_dialog.txt:1: expect-dialog: no dialog 'Unsaved changes' is open")) << r.err;
}

TEST_F(ViewerGui, AtHalfResolutionThePictureFillsTheViewerAndTheControlsStillWorkInFramePixels)
{
    ASSERT_TRUE(haveXvfb()) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    const ViewRun r = view("proxy", "proxy 2\nselect shadow\nwait-render\ndrag ground-line 470\nwait-render\n"
                                    "drag light-handle 0.5 0.3 16\nwait-render\n");
    ASSERT_EQ(r.code, 0) << r.err;
    const Graph g = loadGraph((dir() / "proxy.kage").string(), Registry::global());
    const NodeDesc& s = shadowIn(g);
    ASSERT_TRUE(s.params.count("ground_row"));
    EXPECT_NEAR(s.params.at("ground_row").constant().x(), 470, 1.5) << "the ground line is placed in the frame's rows";
    EXPECT_NEAR(s.params.at("light_elevation").constant().x(), 37.52, 1.0);
    EXPECT_NEAR(s.params.at("light_azimuth").at(1).x(), 59.04, 1.5);
    // The half-size picture is drawn over the whole frame's place, as the full one is.
    const Pixels px = readPng(dir() / "proxy.png");
    const view::Layout l = view::layoutFor(float(screenW), float(screenH));
    const int background = count(px, l.viewer, [](int r, int g, int b) { return std::abs(r - 188) <= 2 && std::abs(g - 188) <= 2 && std::abs(b - 188) <= 2; });
    EXPECT_GT(background, 100000) << "the preview's background";
}

TEST_F(ViewerGui, DeleteMoveFrameAndEnterAGroupInTheNodeEditor)
{
    ASSERT_TRUE(haveXvfb()) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    // A click selects write_shadow and Del deletes it; a drag on background's title moves it; a
    // double click on the shadow group looks inside it (its inner nodes appear), and leave comes
    // back out; F frames the selected node in the middle of the editor.
    const ViewRun r = view("editor", "wait-render\nclick-node write_shadow\npress delete\ndrag-node background 60 40\n"
                                     "double-click-node shadow\nwait 2\nclick-node project\nleave\nwait 2\nclick-node preview\n"
                                     "click-node character\npress f\nwait 2\nexpect-centered character\n");
    ASSERT_EQ(r.code, 0) << r.err;
    const Graph g = loadGraph((dir() / "editor.kage").string(), Registry::global());
    const Graph before = loadGraph((dir() / "shot.kage").string(), Registry::global());
    EXPECT_EQ(g.find("write_shadow"), nullptr) << "Del deleted the selected node";
    EXPECT_EQ(g.nodes.size(), before.nodes.size() - 1);
    const NodeDesc* bg = g.find("background");
    ASSERT_NE(bg, nullptr);
    EXPECT_FALSE(contains(before.find("background")->metadata, "\"pos\""));
    EXPECT_TRUE(contains(bg->metadata, "\"pos\"")) << "the drag gave background a position: " << bg->metadata;
    // The script's click on the group's inner node 'project' needed the group open, and the one on
    // 'preview' needed it closed again; a node not on screen fails the script (exit 2).
    const ViewRun missing = view("editor_missing", "wait-render\nclick-node project\n", false);
    EXPECT_EQ(missing.code, 2);
    EXPECT_TRUE(contains(missing.err, "editor_missing.txt:2: click-node: no node 'project' in the node editor")) << missing.err;
}

// The paper's future work shaped in the viewer (issue 17): a local blur ellipse moved and sized,
// lattice points dragged (on the shadow's own bound, and on a box), the boundary line's width
// dragged where it is keyed; each drag one undo step; the saved graph renders the shaped shadow.
TEST_F(ViewerGui, ShapingTheShadowWithLocalBlurLatticeAndBoundaryHandles)
{
    ASSERT_TRUE(haveXvfb()) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    const ViewRun r = view("shaping",
                           "select shadow\nwait-render\n"
                           "set shadow.local_blur_sigma 4\nset shadow.local_blur_region1 true\nwait-render\n"
                           "drag blur-region1 250 400\nwait-render\n"
                           "drag blur-region1 300 470\nwait-render\n"
                           "undo\nwait-render\n"  // back to (250, 400): one drag, one step
                           "drag blur-region1-radius 330 440\nwait-render\n"
                           "drag lattice-3-0 420 520\nwait-render\n"  // on the cast's own bound
                           "key shadow.boundary_width\nframe 12\nwait-render\n"
                           "drag boundary-width 3\nwait-render\n"
                           "set shadow.lattice_placement box\nset shadow.lattice_box_center [480, 470]\n"
                           "set shadow.lattice_box_size [300, 120]\nwait-render\n"
                           "drag lattice-0-3 660 390\nwait-render\n"
                           "set shadow.local_blur_region2 true\nset shadow.local_blur_region2_shape polygon\n"
                           "set shadow.local_blur_region2_points \"500,440 600,440 560,500\"\nwait-render\n"
                           "drag blur-region2-point-1 620 430\nwait-render\n"
                           "drag blur-region-new 600 300 700 360\nwait-render\n");  // draws region 3
    ASSERT_EQ(r.code, 0) << r.err;
    const Graph g = loadGraph((dir() / "shaping.kage").string(), Registry::global());
    const NodeDesc& s = shadowIn(g);
    const auto vec = [&](const std::string& p) {
        EXPECT_TRUE(s.params.count(p)) << p << " was not set";
        return s.params.count(p) ? s.params.at(p).constant() : Value{};
    };
    // The viewer shows the 960-pixel frame at under one screen pixel a pixel: within 1.5 pixels.
    const Value centre = vec("local_blur_region1_center");
    EXPECT_NEAR(centre.v[0], 250, 1.5);
    EXPECT_NEAR(centre.v[1], 400, 1.5);
    const Value radius = vec("local_blur_region1_radius");
    EXPECT_NEAR(radius.v[0], 80, 1.5);
    EXPECT_NEAR(radius.v[1], 40, 1.5);
    const Value bottomLeft = vec("lattice_point_3_0");
    EXPECT_GT(std::abs(bottomLeft.v[0]) + std::abs(bottomLeft.v[1]), 1) << "the point on the cast's bound moved";
    // On the box [330, 410] - [630, 530] the top-right point rests at (630, 410): moved (30, -20).
    const Value topRight = vec("lattice_point_0_3");
    EXPECT_NEAR(topRight.v[0], 30, 1.5);
    EXPECT_NEAR(topRight.v[1], -20, 1.5);
    // The polygon's second corner dragged from (600, 440) to (620, 430); the others stay.
    ASSERT_TRUE(s.params.count("local_blur_region2_points"));
    double x0, y0, x1, y1, x2, y2;
    ASSERT_EQ(std::sscanf(s.params.at("local_blur_region2_points").constant().s.c_str(), "%lf,%lf %lf,%lf %lf,%lf", &x0, &y0, &x1, &y1, &x2, &y2), 6)
        << s.params.at("local_blur_region2_points").constant().s;
    EXPECT_EQ(x0, 500);
    EXPECT_EQ(y2, 500);
    EXPECT_NEAR(x1, 620, 1.5);
    EXPECT_NEAR(y1, 430, 1.5);
    // Region 3, drawn by a drag from (600, 300) to (700, 360): the ellipse inscribed in that box.
    ASSERT_TRUE(s.params.count("local_blur_region3"));
    EXPECT_EQ(s.params.at("local_blur_region3").constant().x(), 1);
    const Value drawn = vec("local_blur_region3_center"), drawnRadius = vec("local_blur_region3_radius");
    EXPECT_NEAR(drawn.v[0], 650, 1.5);
    EXPECT_NEAR(drawn.v[1], 330, 1.5);
    EXPECT_NEAR(drawnRadius.v[0], 50, 1.5);
    EXPECT_NEAR(drawnRadius.v[1], 30, 1.5);
    // The width was keyed at frame 1 (0) and dragged at frame 12: a key there.
    ASSERT_TRUE(s.params.count("boundary_width"));
    const ParamValue& width = s.params.at("boundary_width");
    ASSERT_TRUE(width.animated());
    EXPECT_DOUBLE_EQ(width.at(1).x(), 0);
    EXPECT_NEAR(width.at(12).x(), 3, 0.3);

    // The saved graph renders the shaped shadow: not the plain one (the shadow layer's colour is
    // black: its alpha is compared).
    const auto alphaAt12 = [&](const std::string& graph, const std::string& out) {
        const kage_test::Outcome o = kage_test::runKage("render '" + (dir() / graph).string() + "' --frames 12 --output-dir '" + (dir() / out).string() + "'", dir());
        EXPECT_EQ(o.code, 0) << o.err;
        std::vector<unsigned char> alpha;
        auto in = OIIO::ImageInput::open((dir() / out / "shadow.0012.png").string());
        if (!in) return alpha;
        alpha.resize(size_t(in->spec().image_pixels()));
        in->read_image(0, 0, 3, 4, OIIO::TypeDesc::UINT8, alpha.data());
        return alpha;
    };
    const std::vector<unsigned char> plain = alphaAt12("shot.kage", "plain_out"), shaped = alphaAt12("shaping.kage", "shaped_out");
    ASSERT_FALSE(plain.empty());
    ASSERT_EQ(plain.size(), shaped.size());
    long differ = 0;
    for (size_t i = 0; i < plain.size(); ++i) differ += std::abs(int(plain[i]) - int(shaped[i])) > 2;
    EXPECT_GT(differ, 1000);
}
