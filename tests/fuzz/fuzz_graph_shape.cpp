// libFuzzer target: graph documents deep and wide. fuzz_graph mutates the text of small graphs,
// where a mutation rarely makes a document thousands of nodes long or hundreds of levels deep;
// here the bytes are a recipe for one: how many nodes and of which types, which earlier node feeds
// each (a long chain, a wide fan, anything between), names given twice, and values and "ui"
// metadata nested around the depth limit (graph/limits.h). The document is loaded, compiled,
// saved and loaded again, and evaluated when it is small. It may be refused with a kage::Error;
// nothing may crash, overflow the stack, leak or hang.
#include "core/cache.h"
#include "core/error.h"
#include "graph/evaluator.h"
#include "graph/exec.h"
#include "graph/format.h"
#include "graph/limits.h"
#include "graph/registry.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

// Reads the recipe a byte at a time; past the end, zeros.
class Recipe {
public:
    Recipe(const uint8_t* data, size_t size) : data_(data), size_(size) {}
    unsigned byte() { return at_ < size_ ? data_[at_++] : 0; }
    unsigned upTo(unsigned n) { return n == 0 ? 0 : (byte() << 8 | byte()) % (n + 1); }

private:
    const uint8_t* data_;
    size_t size_, at_ = 0;
};

std::string nested(unsigned depth, bool object)
{
    std::string open, close;
    for (unsigned i = 0; i < depth; ++i) {
        open += object ? "{\"k\": " : "[";
        close += object ? "}" : "]";
    }
    return open + "1" + close;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const kage::Registry& registry = kage::Registry::global();
    Recipe r(data, size);
    // Up to a chain three times the depth limit, so that both sides of it are reached.
    const unsigned count = 1 + r.upTo(3 * kage::limits::chainDepth);
    const unsigned reach = r.byte();  // how far back an input may link: 0 a chain, more a fan
    static const char* const types[] = {"Invert", "Blur", "Merge", "TimeOffset", "Grade", "Crop"};
    std::string nodes = R"("n0": {"type": "Constant", "params": {"width": 4, "height": 4}})";
    for (unsigned i = 1; i < count; ++i) {
        const unsigned kind = r.byte();
        const std::string name = (kind & 0x80) && (kind & 0x40) ? "n" + std::to_string(i - 1) : "n" + std::to_string(i);  // now and then, a name given twice
        const std::string type = types[kind % 6];
        const auto from = [&] { return "n" + std::to_string(i - 1 - (reach ? r.upTo(std::min(reach, i - 1)) : 0)); };
        std::string node = "\"" + name + "\": {\"type\": \"" + type + "\", \"inputs\": {";
        node += type == "Merge" ? "\"A\": \"" + from() + "\", \"B\": \"" + from() + "\"" : "\"in\": \"" + from() + "\"";
        node += "}";
        if (kind & 0x20) node += ", \"ui\": " + nested(kage::limits::jsonDepth - 8 + r.byte() % 16, kind & 0x10);
        if (type == "TimeOffset") node += ", \"params\": {\"offset\": " + std::to_string(int(r.byte()) - 128) + "}";
        nodes += ", " + node + "}";
    }
    const std::string text = R"({"kage": 1, "nodes": {)" + nodes + R"(, "write": {"type": "Write", "inputs": {"in": "n)" + std::to_string(count - 1) +
                             R"("}, "params": {"file": "/nonexistent/out.####.exr"}}}})";
    kage::Graph g;
    try {
        g = kage::parseGraph(text, "/nonexistent/fuzz.kage", registry);
    } catch (const kage::Error&) {
        return 0;
    }
    try {
        const kage::ExecGraph exec = kage::compile(g, registry);
        // Small enough to evaluate every frame's worth quickly: hash and pull the last node.
        if (exec.nodes.size() <= 64) {
            kage::Cache cache;
            kage::Evaluator eval(exec, cache);
            if (const auto last = exec.resolve("n" + std::to_string(count - 1))) (void)eval.pull(*last, 1, 0);
        }
    } catch (const kage::Error&) {
    }
    const std::string saved = kage::saveGraph(g, registry);
    try {
        if (kage::saveGraph(kage::parseGraph(saved, "/nonexistent/fuzz.kage", registry), registry) != saved) {
            std::fprintf(stderr, "saving is not stable\n");
            std::abort();
        }
    } catch (const kage::Error& e) {
        std::fprintf(stderr, "a saved graph does not load again: %s\n", e.what());
        std::abort();
    }
    return 0;
}
