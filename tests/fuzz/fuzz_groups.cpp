// libFuzzer target: group expansion. The bytes are a recipe for up to eight group files, written
// into a folder of this process's own: each file instances others (any of them, itself included,
// so cycles of files happen) a number of times, in a row or side by side, hands its input through
// or inverts it, and may be a folder instead of a file. A top-level graph instances the first. It
// is loaded and compiled: refused with a kage::Error when it includes itself, nests groups past
// limits::groupDepth, flattens past limits::flatNodes or chains past limits::chainDepth, else
// compiled. Nothing may crash, overflow the stack, run out of memory or hang.
#include "core/error.h"
#include "graph/exec.h"
#include "graph/format.h"
#include "graph/registry.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

// Made once a process, removed as it exits (the path is never destroyed, so that the handler may
// still read it).
const fs::path& folder()
{
    static const fs::path* const dir = [] {
        auto* d = new fs::path(fs::temp_directory_path() / ("kage_fuzz_groups_" + std::to_string(::getpid())));
        fs::create_directories(*d);
        std::atexit([] {
            std::error_code ec;
            fs::remove_all(folder(), ec);
        });
        return d;
    }();
    return *dir;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const kage::Registry& registry = kage::Registry::global();
    size_t at = 0;
    const auto byte = [&]() -> unsigned { return at < size ? data[at++] : 0; };
    const fs::path& dir = folder();
    const unsigned files = 1 + byte() % 8;
    for (unsigned f = 0; f < files; ++f) {
        const fs::path path = dir / ("g" + std::to_string(f) + ".kage");
        std::error_code ec;
        fs::remove_all(path, ec);
        const unsigned shape = byte();
        if (shape == 0xff) {  // a folder where the file goes
            fs::create_directories(path, ec);
            continue;
        }
        // Instances of other files, 0 to 11, each of one file the recipe picks; in a row (each fed
        // by the one before) or side by side (each fed by the group's input).
        const unsigned instances = shape % 12;
        const bool inRow = shape & 0x10;
        std::string nodes, previous = "@in";
        for (unsigned i = 0; i < instances; ++i) {
            const std::string name = "i" + std::to_string(i);
            nodes += (nodes.empty() ? "" : ", ") + ("\"" + name + "\": {\"type\": \"Group\", \"file\": \"g" + std::to_string(byte() % files) +
                                                     ".kage\", \"inputs\": {\"in\": \"" + (inRow ? previous : std::string("@in")) + "\"}}");
            previous = name;
        }
        if (shape & 0x20 || instances == 0) {
            nodes += std::string(nodes.empty() ? "" : ", ") + "\"x\": {\"type\": \"Invert\", \"inputs\": {\"in\": \"" + previous + "\"}}";
            previous = "x";
        }
        std::ofstream(path) << R"({"kage": 1, "group": {"inputs": [{"name": "in"}], "outputs": [{"name": "out", "from": ")" << previous
                            << R"("}]}, "nodes": {)" << nodes << "}}\n";
    }
    const std::string top = R"({"kage": 1, "nodes": {"c": {"type": "Constant"}, "top": {"type": "Group", "file": "g0.kage", "inputs": {"in": "c"}},
        "write": {"type": "Write", "inputs": {"in": "top"}, "params": {"file": "out.####.exr"}}}})";
    try {
        const kage::Graph g = kage::parseGraph(top, (dir / "top.kage").string(), registry);
        (void)kage::compile(g, registry);
    } catch (const kage::Error&) {
    }
    return 0;
}
