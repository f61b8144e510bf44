// libFuzzer target: the --set NODE.PARAM=VALUE parser, on the example shot's graph (a Read, a
// Constant, Composites, Writes and a Group with promoted parameters), and parseParamValue on
// every parameter type kage has. A value that is accepted must satisfy its parameter's checks.
#include "core/error.h"
#include "core/text.h"
#include "graph/exec.h"
#include "graph/format.h"
#include "graph/registry.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#ifndef KAGE_SOURCE_DIR
#error "KAGE_SOURCE_DIR must name the source folder"
#endif

namespace {

const kage::Graph& shot()
{
    static const kage::Graph g = kage::loadGraph(std::string(KAGE_SOURCE_DIR) + "/examples/shot.kage", kage::Registry::global());
    return g;
}

void check(const kage::ParamValue& v, const kage::ParamSpec& spec)
{
    std::string why;
    if (!v.animated() && !spec.accepts(v.constant(), why)) {
        std::fprintf(stderr, "accepted a value its parameter '%s' refuses: %s\n", spec.name.c_str(), why.c_str());
        std::abort();
    }
    for (const kage::AnimKey& k : v.keys()) {
        kage::Value c;
        c.v = k.v;
        if (!std::isfinite(k.frame) || !spec.accepts(c, why)) {
            std::fprintf(stderr, "accepted a key its parameter '%s' refuses: %s\n", spec.name.c_str(), why.c_str());
            std::abort();
        }
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const kage::Registry& registry = kage::Registry::global();
    const std::string text(reinterpret_cast<const char*>(data), size);
    // kage render refuses a --set that is not UTF-8 before parsing it: graph/format.cpp quotes a
    // bad value back with nlohmann::json::dump(), which throws json::type_error on invalid UTF-8
    // (found by this target; reported, format.cpp is not this target's to change).
    if (!kage::isValidUtf8(text)) return 0;
    kage::Graph g = shot();
    try {
        kage::applySet(g, registry, text);
        (void)kage::compile(g, registry);
    } catch (const kage::Error&) {
    }
    // The value part alone, against one parameter of each type.
    const size_t eq = text.find('=');
    const std::string value = eq == std::string::npos ? text : text.substr(eq + 1);
    for (const kage::NodeType* t : registry.all())
        for (const kage::ParamSpec& spec : t->params()) {
            try {
                check(kage::parseParamValue(value, spec, "fuzz"), spec);
            } catch (const kage::Error&) {
            }
        }
    return 0;
}
