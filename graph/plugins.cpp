#include "graph/plugins.h"

#include "core/error.h"
#include "core/files.h"
#include "graph/plugin.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <utility>

namespace kage {

namespace fs = std::filesystem;

namespace {

std::mutex& loadMutex()
{
    static std::mutex m;
    return m;
}

// Every file loaded into some registry, in load order.
std::vector<std::string>& loadOrder()
{
    static std::vector<std::string> v;
    return v;
}

// dlopen's own message for a file that is no library at all is "invalid ELF header" or "file too
// short"; a user is told in words what the file is not.
bool isElfFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    char magic[4] = {};
    return in.read(magic, 4) && std::memcmp(magic, "\x7f" "ELF", 4) == 0;
}

void loadLocked(const std::string& path, Registry& registry)
{
    checkInputFile(path, "cannot load plugin");
    std::error_code ec;
    const std::string file = fs::canonical(path, ec).string();
    if (registry.hasMerged(file)) return;
    if (!isElfFile(file)) throw Error(path + ": not a plugin: not a shared library");

    // RTLD_NOW: a plugin missing a symbol is refused here rather than failing in the middle of a
    // render; RTLD_LOCAL: two plugins' own symbols do not bind to each other. A handle that fails
    // below is never closed: the exception it threw (and its type's code) may still be in flight,
    // and kage stops on the error anyway.
    void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* why = dlerror();
        throw Error(path + ": cannot load the plugin: " + (why ? why : "dlopen failed"));
    }
    dlerror();
    auto* registerFn = reinterpret_cast<KagePluginRegisterFn>(dlsym(handle, KAGE_PLUGIN_REGISTER_SYMBOL));
    if (!registerFn)
        throw Error(path + ": not a kage plugin: it exports no " KAGE_PLUGIN_REGISTER_SYMBOL
                           " function (define it with KAGE_PLUGIN from <kage/plugin.h>)");

    Registry scratch;
    int builtAgainst = 0;
    try {
        builtAgainst = registerFn(KAGE_PLUGIN_API_VERSION, &scratch);
    } catch (const std::exception& e) {
        throw Error(path + ": the plugin's registration failed: " + e.what());
    } catch (...) {
        throw Error(path + ": the plugin's registration failed (it threw something that is not a std::exception)");
    }
    if (builtAgainst != KAGE_PLUGIN_API_VERSION)
        throw Error(path + ": built against kage plugin API version " + std::to_string(builtAgainst) +
                    ", but this kage speaks version " + std::to_string(KAGE_PLUGIN_API_VERSION) +
                    ": rebuild the plugin against this kage's SDK");
    try {
        registry.merge(std::move(scratch), file);
    } catch (const Error& e) {
        throw Error(path + ": " + e.what() + ": none of the plugin's types is registered");
    }
    if (std::find(loadOrder().begin(), loadOrder().end(), file) == loadOrder().end()) loadOrder().push_back(file);
}

} // namespace

void loadPlugin(const std::string& path, Registry& registry)
{
    const std::lock_guard lock(loadMutex());
    loadLocked(path, registry);
}

void loadPluginsFromEnvironment(Registry& registry)
{
    const char* env = std::getenv("KAGE_PLUGIN_PATH");
    if (!env) return;
    const std::string s = env;
    std::vector<std::string> entries;
    for (size_t start = 0; start <= s.size();) {
        const size_t colon = s.find(':', start);
        const std::string part = s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
        if (!part.empty()) entries.push_back(part);
        if (colon == std::string::npos) break;
        start = colon + 1;
    }
    const std::lock_guard lock(loadMutex());
    for (const std::string& entry : entries) {
        std::error_code ec;
        if (!fs::exists(entry, ec)) throw Error("KAGE_PLUGIN_PATH: " + entry + ": no such file or folder");
        if (!fs::is_directory(entry, ec)) {
            loadLocked(entry, registry);
            continue;
        }
        std::vector<std::string> files;
        for (const fs::directory_entry& f : fs::directory_iterator(entry, ec))
            if (f.path().extension() == ".so" && !f.is_directory(ec)) files.push_back(f.path().string());
        if (ec) throw Error("KAGE_PLUGIN_PATH: " + entry + ": cannot list the folder: " + ec.message());
        std::sort(files.begin(), files.end());
        for (const std::string& f : files) loadLocked(f, registry);
    }
}

std::vector<std::string> loadedPlugins()
{
    const std::lock_guard lock(loadMutex());
    return loadOrder();
}

} // namespace kage
