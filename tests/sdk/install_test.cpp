// The SDK from outside the tree, as a studio uses it: this build installed into a fresh prefix,
// examples/custom_node built there as a project of its own (find_package(kage 0.1)), its test
// run, and its plugin loaded by the installed kage (KAGE_PLUGIN_PATH, a graph's settings.plugins)
// and kage-view (scripted, under Xvfb). Runs only in the optimised preset (label sdk).
#include "apps/kage-view/app/layout.h"
#include "tests/apps/kage_process.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace fs = std::filesystem;
using kage_test::slurp;

namespace {

struct Step {
    int code = -1;
    std::string log;
};

// Runs a shell command with its output into `log` (kept, for a failing test to show).
Step sh(const std::string& command, const fs::path& log)
{
    const int status = std::system((command + " > '" + log.string() + "' 2>&1").c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(log)};
}

class Sdk : public ::testing::Test {
public:
    static void SetUpTestSuite()
    {
        dir_ = new fs::path(kage_test::scratch("sdk"));
        // Ninja, as kage's own build; -j1: the machines this runs on are shared.
        install_ = sh("cmake --install '" KAGE_BUILD_DIR "' --prefix '" + prefix().string() + "'", dir() / "install.log");
        if (install_.code != 0) return;
        configure_ = sh("cmake -S '" KAGE_SOURCE_DIR "/examples/custom_node' -B '" + example().string() + "' -G Ninja -DCMAKE_PREFIX_PATH='" +
                             prefix().string() + "'",
                         dir() / "configure.log");
        if (configure_.code == 0) build_ = sh("cmake --build '" + example().string() + "' -j1", dir() / "build.log");
    }
    static void TearDownTestSuite()
    {
        if (!::testing::UnitTest::GetInstance()->Failed()) fs::remove_all(dir());
        delete dir_;
    }

protected:
    static fs::path dir() { return *dir_; }
    static fs::path prefix() { return dir() / "prefix"; }
    static fs::path example() { return dir() / "exposure"; }
    static fs::path plugin() { return example() / "libexposure.so"; }
    static std::string kage() { return (prefix() / "bin" / "kage").string(); }

    void SetUp() override
    {
        ASSERT_EQ(install_.code, 0) << install_.log;
    }
    void requireExample()
    {
        ASSERT_EQ(configure_.code, 0) << configure_.log;
        ASSERT_EQ(build_.code, 0) << build_.log;
    }

    static inline fs::path* dir_ = nullptr;
    static inline Step install_, configure_, build_;
};

// A shot of one Exposure: a grey 8 x 8 frame, one stop up, written as float EXR.
std::string exposureGraph(const std::string& settings)
{
    return R"({"kage": 1, )" + settings + R"("nodes": {
  "grey": {"type": "Constant", "params": {"color": [0.25, 0.25, 0.25], "width": 8, "height": 8}},
  "bright": {"type": "Exposure", "inputs": {"in": "grey"}, "params": {"stops": 1}},
  "write": {"type": "Write", "inputs": {"in": "bright"}, "params": {"file": "out.####.exr", "data_type": "float"}}
}}
)";
}

// The red channel of an image file's first pixel, or -1.
float firstRed(const fs::path& p)
{
    auto in = OIIO::ImageInput::open(p.string());
    if (!in) return -1;
    std::vector<float> px(size_t(in->spec().image_pixels()) * size_t(in->spec().nchannels));
    if (!in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, px.data())) return -1;
    return px.empty() ? -1 : px[0];
}

} // namespace

TEST_F(Sdk, InstallsTheBinariesTheLibrariesThePublicHeadersAndThePackage)
{
    for (const char* f : {"bin/kage", "bin/kage-view", "lib/libkage.so", "lib/libkage_testing.so", "include/kage/plugin.h",
                          "include/kage/graph/node_type.h", "include/kage/graph/testing.h", "include/kage/core/image.h",
                          "lib/cmake/kage/kageConfig.cmake", "lib/cmake/kage/kageConfigVersion.cmake", "lib/cmake/kage/kageTargets.cmake",
                          "share/kage/nodes/shadow.kage"})
        EXPECT_TRUE(fs::exists(prefix() / f)) << f;
    // The engine's internals stay private.
    for (const char* f : {"include/kage/core/image_io.h", "include/kage/graph/limits.h", "include/kage/nodes"})
        EXPECT_FALSE(fs::exists(prefix() / f)) << f;
    // The installed kage runs on the installed library, wherever the build tree is.
    const Step ldd = sh("ldd '" + kage() + "'", dir() / "ldd.log");
    EXPECT_NE(ldd.log.find((prefix() / "bin" / "../lib/libkage.so").string()), std::string::npos) << ldd.log;
}

TEST_F(Sdk, TheInstalledKageReadsTheInstalledGroupLibrary)
{
    // Marked, so that the source's copy (the build tree's fallback) could not pass for it.
    const fs::path group = prefix() / "share/kage/nodes/shadow.kage";
    std::string text = slurp(group);
    const std::string from = "\"doc\": \"The paper's shadow:";
    ASSERT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), "\"doc\": \"INSTALLED COPY. The paper's shadow:");
    std::ofstream(group) << text;
    const Step r = sh(kage() + " nodes shadow.kage", dir() / "nodes_shadow.log");
    ASSERT_EQ(r.code, 0) << r.log;
    EXPECT_NE(r.log.find("INSTALLED COPY"), std::string::npos) << r.log;
}

TEST_F(Sdk, FindPackageTakesTheVersionAndRefusesAnotherMinor)
{
    for (const auto& [version, ok] : {std::pair{"0.1", true}, std::pair{"0.2", false}}) {
        const fs::path src = dir() / ("find_" + std::string(version));
        fs::create_directories(src);
        std::ofstream(src / "CMakeLists.txt") << "cmake_minimum_required(VERSION 3.25)\nproject(probe LANGUAGES CXX)\nfind_package(kage " << version
                                              << " REQUIRED)\nmessage(STATUS \"kage ${kage_VERSION}\")\n";
        const Step r = sh("cmake -S '" + src.string() + "' -B '" + (src / "build").string() + "' -G Ninja -DCMAKE_PREFIX_PATH='" + prefix().string() + "'",
                         src / "log");
        EXPECT_EQ(r.code == 0, ok) << version << "\n" << r.log;
        if (ok) EXPECT_NE(r.log.find("kage 0.1.0"), std::string::npos) << r.log;
    }
}

TEST_F(Sdk, TheExampleBuildsOutOfTreeAndItsTestPasses)
{
    requireExample();
    EXPECT_TRUE(fs::exists(plugin()));
    const Step r = sh("ctest --test-dir '" + example().string() + "' --output-on-failure", dir() / "ctest.log");
    EXPECT_EQ(r.code, 0) << r.log;
    EXPECT_NE(r.log.find("100% tests passed"), std::string::npos) << r.log;
    EXPECT_NE(r.log.find("ExposurePlugin.RegistersExposure"), std::string::npos) << r.log;
}

TEST_F(Sdk, TheInstalledKageListsAndRendersThePluginsNode)
{
    requireExample();
    const std::string env = "KAGE_PLUGIN_PATH='" + example().string() + "' ";  // a folder: its every *.so
    Step r = sh(env + kage() + " nodes Exposure", dir() / "nodes.log");
    ASSERT_EQ(r.code, 0) << r.log;
    EXPECT_NE(r.log.find("Exposure (version 1, plugin " + fs::canonical(plugin()).string() + ")"), std::string::npos) << r.log;
    EXPECT_NE(r.log.find("stops (float, default 0, [-20, 20])"), std::string::npos) << r.log;

    std::ofstream(dir() / "exposure.kage") << exposureGraph("");
    r = sh(env + kage() + " render '" + (dir() / "exposure.kage").string() + "' --frames 1 --output-dir '" + (dir() / "out").string() + "'",
           dir() / "render.log");
    ASSERT_EQ(r.code, 0) << r.log;
    EXPECT_FLOAT_EQ(firstRed(dir() / "out" / "out.0001.exr"), 0.5f);
    // --set reaches the plugin's parameter as a built-in's.
    r = sh(env + kage() + " render '" + (dir() / "exposure.kage").string() + "' --frames 1 --set bright.stops=2 --output-dir '" +
               (dir() / "out2").string() + "'",
           dir() / "render2.log");
    ASSERT_EQ(r.code, 0) << r.log;
    EXPECT_FLOAT_EQ(firstRed(dir() / "out2" / "out.0001.exr"), 1.0f);

    // Without the plugin, the graph names the type and where plugins come from.
    r = sh("env -u KAGE_PLUGIN_PATH " + kage() + " validate '" + (dir() / "exposure.kage").string() + "'", dir() / "noplugin.log");
    EXPECT_EQ(r.code, 2) << r.log;
    EXPECT_NE(r.log.find("unknown node type 'Exposure'"), std::string::npos) << r.log;
    EXPECT_NE(r.log.find("KAGE_PLUGIN_PATH"), std::string::npos) << r.log;
}

// The installed Python module, in Debian's interpreter, away from the build tree: it runs on the
// installed libkage.so, finds the out-of-tree plugin on KAGE_PLUGIN_PATH and renders its node.
TEST_F(Sdk, TheInstalledPythonModuleRendersThePluginsNode)
{
    requireExample();
    const fs::path module = prefix() / "lib/python3/dist-packages";
    ASSERT_FALSE(fs::is_empty(module)) << module;
    std::ofstream(dir() / "py.kage") << exposureGraph("");
    std::ofstream(dir() / "render.py") << "import kage, os\n"
                                          "print('module', kage.__file__)\n"
                                          "s = kage.render('py.kage', frames='1', sets=['bright.stops=2'], output_dir='pyout')\n"
                                          "print('frames', s['total'], s['failed'])\n";
    const Step r = sh("(cd '" + dir().string() + "' && env PYTHONPATH='" + module.string() + "' KAGE_PLUGIN_PATH='" + plugin().string() +
                          "' " KAGE_PYTHON " render.py && ldd '" + module.string() + "'/kage*.so)",
                      dir() / "python.log");
    ASSERT_EQ(r.code, 0) << r.log;
    EXPECT_NE(r.log.find("module " + module.string()), std::string::npos) << r.log;
    EXPECT_NE(r.log.find("frames 1 0"), std::string::npos) << r.log;
    EXPECT_NE(r.log.find((module / "../../libkage.so").string()), std::string::npos) << r.log;
    EXPECT_FLOAT_EQ(firstRed(dir() / "pyout" / "out.0001.exr"), 1.0f);
}

TEST_F(Sdk, AGraphsSettingsPluginsAreFoundBesideTheGraph)
{
    requireExample();
    const fs::path shot = dir() / "shot";
    fs::create_directories(shot / "plugins");
    fs::copy_file(plugin(), shot / "plugins" / "libexposure.so");
    std::ofstream(shot / "exposure.kage") << exposureGraph(R"("settings": {"plugins": ["plugins/libexposure.so"]}, )");
    const Step r = sh("cd / && env -u KAGE_PLUGIN_PATH " + kage() + " render '" + (shot / "exposure.kage").string() + "' --frames 1 --output-dir '" +
                         (shot / "out").string() + "'",
                     dir() / "settings.log");
    ASSERT_EQ(r.code, 0) << r.log;
    EXPECT_FLOAT_EQ(firstRed(shot / "out" / "out.0001.exr"), 0.5f);
}

TEST_F(Sdk, TheInstalledViewerAddsAndEditsThePluginsNode)
{
    requireExample();
    ASSERT_EQ(std::system("command -v xvfb-run > /dev/null 2>&1"), 0) << "xvfb-run is missing: scripts/setup.sh installs xvfb";
    const fs::path view = dir() / "view";
    fs::create_directories(view);
    std::ofstream(view / "exposure.kage") << exposureGraph("");
    // The add-node search finds the plugin's type ("Exposu" leaves one match); `set` edits its
    // parameter as the panel does. A click on the node editor's empty corner gives it the keyboard.
    const int w = 1600, h = 1000;
    const kage::view::Layout l = kage::view::layoutFor(float(w), float(h));
    const int x = int(l.nodes.x + l.nodes.w) - 12, y = int(l.nodes.y + l.nodes.h) - 12;
    std::ofstream(view / "script.txt") << "wait-render\nset bright.stops 3\nwait-render\nclick " << x << " " << y
                                       << "\npress tab\ntype Exposu\npress enter\n";
    const std::string cmd = "cd '" + view.string() + "' && KAGE_PLUGIN_PATH='" + plugin().string() + "' xvfb-run -a -f '" + (view / "xauth").string() +
                            "' -s '-screen 0 " + std::to_string(w) + "x" + std::to_string(h) + "x24' " + (prefix() / "bin" / "kage-view").string() +
                            " exposure.kage --script script.txt --size " + std::to_string(w) + "x" + std::to_string(h) + " --save saved.kage";
    const Step r = sh(cmd, view / "log");
    ASSERT_EQ(r.code, 0) << r.log;
    const std::string saved = slurp(view / "saved.kage");
    EXPECT_TRUE(std::regex_search(saved, std::regex(R"("stops": 3)"))) << saved;
    const std::regex exposureNode(R"("type": "Exposure")");
    EXPECT_EQ(std::distance(std::sregex_iterator(saved.begin(), saved.end(), exposureNode), std::sregex_iterator()), 2)
        << "the one added from the search beside the graph's own:\n" << saved;
}
