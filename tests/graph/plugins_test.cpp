// The plugin loader (graph/plugins.h): a good plugin's types registered with their origin, and
// every bad plugin refused with its file named and the registry exactly as it was.
#include "core/error.h"
#include "graph/format.h"
#include "graph/plugin.h"
#include "graph/plugins.h"
#include "graph/registry.h"
#include "tests/apps/kage_process.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

using namespace kage;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

const std::string exposure = KAGE_EXPOSURE_PLUGIN;
std::string testPlugin(const std::string& name) { return std::string(KAGE_TEST_PLUGINS) + "/" + name + ".so"; }

// The message loadPlugin throws for `path`, or "" when it loads.
std::string refusal(const std::string& path, Registry& r)
{
    try {
        loadPlugin(path, r);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

// Sets an environment variable for one scope.
class ScopedEnv {
public:
    ScopedEnv(const char* name, const std::string& value) : name_(name)
    {
        if (const char* old = std::getenv(name)) old_ = old;
        ::setenv(name, value.c_str(), 1);
    }
    ~ScopedEnv()
    {
        if (old_) ::setenv(name_, old_->c_str(), 1);
        else ::unsetenv(name_);
    }

private:
    const char* name_;
    std::optional<std::string> old_;
};

} // namespace

TEST(Plugins, AGoodPluginRegistersItsTypesWithItsFileAsTheirOrigin)
{
    Registry r;
    loadPlugin(exposure, r);
    ASSERT_NE(r.find("Exposure"), nullptr);
    EXPECT_EQ(r.names(), std::vector<std::string>{"Exposure"});
    EXPECT_EQ(r.origin("Exposure"), fs::canonical(exposure).string());
    EXPECT_THAT(loadedPlugins(), ::testing::Contains(fs::canonical(exposure).string()));
}

TEST(Plugins, AFileNamedTwiceIsLoadedOnce)
{
    Registry r;
    loadPlugin(exposure, r);
    const NodeType* first = r.find("Exposure");
    // By another spelling of the same file, too.
    EXPECT_EQ(refusal(fs::path(exposure).parent_path().string() + "/./" + fs::path(exposure).filename().string(), r), "");
    EXPECT_EQ(r.find("Exposure"), first);
}

TEST(Plugins, APluginsTypesAreNamedBesideTheBuiltIns)
{
    Registry r(&Registry::global());
    loadPlugin(exposure, r);
    EXPECT_NE(r.find("Exposure"), nullptr);
    EXPECT_NE(r.find("Blur"), nullptr);
    EXPECT_EQ(r.origin("Blur"), "");
    EXPECT_EQ(Registry::global().find("Exposure"), nullptr) << "loaded into its own registry, not the global one";
}

TEST(Plugins, AFileThatIsNoSharedLibraryIsRefused)
{
    const fs::path d = kage_test::scratch("plugins_not_elf");
    std::ofstream(d / "notes.so") << "not a library\n";
    Registry r;
    EXPECT_EQ(refusal((d / "notes.so").string(), r), (d / "notes.so").string() + ": not a plugin: not a shared library");
    EXPECT_TRUE(r.names().empty());
    EXPECT_THAT(refusal((d / "nosuch.so").string(), r), HasSubstr((d / "nosuch.so").string() + ": cannot load plugin: no such file"));
    fs::remove_all(d);
}

TEST(Plugins, ALibraryWithoutTheRegistrationFunctionIsRefused)
{
    Registry r;
    EXPECT_EQ(refusal(testPlugin("no_register"), r),
              testPlugin("no_register") + ": not a kage plugin: it exports no kage_plugin_register function (define it with KAGE_PLUGIN from <kage/plugin.h>)");
    EXPECT_TRUE(r.names().empty());
}

TEST(Plugins, APluginOfAnotherApiVersionIsRefused)
{
    Registry r;
    EXPECT_EQ(refusal(testPlugin("future_api"), r), testPlugin("future_api") + ": built against kage plugin API version " +
                                                         std::to_string(KAGE_PLUGIN_API_VERSION + 1) + ", but this kage speaks version " +
                                                         std::to_string(KAGE_PLUGIN_API_VERSION) + ": rebuild the plugin against this kage's SDK");
    EXPECT_TRUE(r.names().empty());
}

TEST(Plugins, ARegistrationThatThrowsRegistersNothing)
{
    Registry r;
    EXPECT_EQ(refusal(testPlugin("throws"), r), testPlugin("throws") + ": the plugin's registration failed: the licence server is unreachable");
    EXPECT_EQ(r.find("Leftover"), nullptr) << "the type it registered before throwing";
    EXPECT_TRUE(r.names().empty());
}

TEST(Plugins, ATypeNamedAsABuiltInRegistersNoneOfThePlugin)
{
    Registry r(&Registry::global());
    const std::vector<std::string> before = r.names();
    EXPECT_EQ(refusal(testPlugin("duplicate_builtin"), r),
              testPlugin("duplicate_builtin") + ": node type 'Blur' is already a built-in type: none of the plugin's types is registered");
    EXPECT_EQ(r.find("Sharpen"), nullptr);
    EXPECT_EQ(r.names(), before);
}

TEST(Plugins, ATypeNamedAsAnotherPluginsIsRefusedNamingBothFiles)
{
    Registry r;
    loadPlugin(exposure, r);
    const std::string message = refusal(testPlugin("exposure_again"), r);
    EXPECT_EQ(message, testPlugin("exposure_again") + ": node type 'Exposure' is already a type of the plugin " + fs::canonical(exposure).string() +
                           ": none of the plugin's types is registered");
    EXPECT_EQ(r.find("Exposure")->doc(), "Scales scene-linear RGB by 2^stops; alpha is kept.") << "the first plugin's type stays";
}

TEST(Plugins, ThePluginPathNamesFilesAndFoldersOfPlugins)
{
    const fs::path d = kage_test::scratch("plugins_path");
    fs::create_directories(d / "folder");
    fs::create_symlink(exposure, d / "folder" / "exposure.so");
    std::ofstream(d / "folder" / "README.txt") << "not a plugin, and not named .so: passed over\n";
    {
        Registry r;
        const ScopedEnv env("KAGE_PLUGIN_PATH", (d / "folder").string() + "::");
        loadPluginsFromEnvironment(r);
        EXPECT_EQ(r.names(), std::vector<std::string>{"Exposure"});
    }
    {
        Registry r;
        const ScopedEnv env("KAGE_PLUGIN_PATH", exposure + ":" + testPlugin("throws"));
        EXPECT_THROW(
            {
                try {
                    loadPluginsFromEnvironment(r);
                } catch (const Error& e) {
                    EXPECT_THAT(e.what(), HasSubstr(testPlugin("throws") + ": the plugin's registration failed"));
                    throw;
                }
            },
            Error);
        EXPECT_NE(r.find("Exposure"), nullptr) << "the plugins before the bad one stay loaded, whole";
        EXPECT_EQ(r.find("Leftover"), nullptr);
    }
    {
        Registry r;
        const ScopedEnv env("KAGE_PLUGIN_PATH", (d / "nosuch").string());
        EXPECT_THROW(
            {
                try {
                    loadPluginsFromEnvironment(r);
                } catch (const Error& e) {
                    EXPECT_EQ(std::string(e.what()), "KAGE_PLUGIN_PATH: " + (d / "nosuch").string() + ": no such file or folder");
                    throw;
                }
            },
            Error);
    }
    fs::remove_all(d);
}

TEST(Plugins, AGraphsSettingsPluginsAreLoadedRelativeToItsFolderAndSaved)
{
    const fs::path d = kage_test::scratch("plugins_graph");
    fs::create_directories(d / "plugins");
    fs::copy_file(exposure, d / "plugins" / "libexposure.so");
    const std::string text = R"({"kage": 1, "settings": {"plugins": ["plugins/libexposure.so"]}, "nodes": {)"
                             R"("c": {"type": "Constant"}, "e": {"type": "Exposure", "inputs": {"in": "c"}, "params": {"stops": 1.5}}}})";
    Registry r(&Registry::global());
    LoadOptions options;
    options.plugins = &r;
    const Graph g = parseGraph(text, (d / "g.kage").string(), r, options);
    EXPECT_EQ(g.settings.plugins, std::vector<std::string>{"plugins/libexposure.so"});
    ASSERT_NE(g.find("e"), nullptr);
    EXPECT_EQ(r.origin("Exposure"), fs::canonical(d / "plugins" / "libexposure.so").string());
    EXPECT_THAT(saveGraph(g, r), HasSubstr(R"("plugins": [)" "\n" R"(      "plugins/libexposure.so")"));
    EXPECT_EQ(parseGraph(saveGraph(g, r), (d / "g.kage").string(), r, options).settings, g.settings);

    // Without a registry to load into, the plugins are not loaded, and the type is unknown.
    Registry bare(&Registry::global());
    try {
        parseGraph(text, (d / "g.kage").string(), bare);
        ADD_FAILURE() << "loaded a graph whose type no plugin provides";
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("node 'e': unknown node type 'Exposure'"));
        EXPECT_THAT(e.what(), HasSubstr("KAGE_PLUGIN_PATH"));
    }
    // A plugin that cannot load is an error at the setting.
    const std::string missing = R"({"kage": 1, "settings": {"plugins": ["nosuch.so"]}, "nodes": {}})";
    try {
        parseGraph(missing, (d / "g.kage").string(), r, options);
        ADD_FAILURE() << "loaded a graph whose plugin does not exist";
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("g.kage:1:"));
        EXPECT_THAT(e.what(), HasSubstr("setting 'plugins': " + (d / "nosuch.so").string() + ": cannot load plugin: no such file"));
    }
    fs::remove_all(d);
}
