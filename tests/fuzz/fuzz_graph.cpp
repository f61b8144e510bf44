// libFuzzer target: loading a graph file. The bytes are parsed as a graph (format version,
// sections, nodes, parameters, keys, links, groups found in kage's own library), compiled
// (groups flattened, inputs bound, cycles found), and a graph that loads is saved and loaded
// again: it must load, and save to the same text (README: "a file kage wrote reloads and saves
// byte for byte"). Any input may be refused with a kage::Error; nothing may crash, leak or hang.
#include "core/error.h"
#include "graph/exec.h"
#include "graph/format.h"
#include "graph/registry.h"

#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const kage::Registry& registry = kage::Registry::global();
    const std::string text(reinterpret_cast<const char*>(data), size);
    kage::Graph g;
    try {
        g = kage::parseGraph(text, "/nonexistent/fuzz.kage", registry);
    } catch (const kage::Error&) {
        return 0;
    }
    try {
        if (!g.interface) (void)kage::compile(g, registry);
    } catch (const kage::Error&) {
    }
    const std::string saved = kage::saveGraph(g, registry);
    kage::Graph again;
    try {
        again = kage::parseGraph(saved, "/nonexistent/fuzz.kage", registry);
    } catch (const kage::Error& e) {
        std::fprintf(stderr, "a saved graph does not load again: %s\n--- saved:\n%s\n", e.what(), saved.c_str());
        std::abort();
    }
    const std::string resaved = kage::saveGraph(again, registry);
    if (resaved != saved) {
        std::fprintf(stderr, "saving is not stable\n--- first:\n%s\n--- second:\n%s\n", saved.c_str(), resaved.c_str());
        std::abort();
    }
    return 0;
}
