// libFuzzer target: keyframe evaluation. The bytes are a parameter value as a graph file writes
// it ({"keys": [[frame, value, "interpolation"], ...]} or a constant), tried against parameters
// of each numeric kind. Where it is accepted, it is evaluated between and around its keys:
// constant, linear and smooth segments stay within their two keys, and what a node reads through
// its Context (here Tint's opacity, a factor on every channel) is finite and within the range.
#include "core/error.h"
#include "core/text.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

[[noreturn]] void fail(const char* what, double frame, double got)
{
    std::fprintf(stderr, "%s at frame %.17g: %.17g\n", what, frame, got);
    std::abort();
}

void checkSegments(const kage::ParamValue& pv, int components)
{
    const auto& keys = pv.keys();
    for (size_t i = 0; i + 1 < keys.size(); ++i) {
        const kage::AnimKey& a = keys[i];
        const kage::AnimKey& b = keys[i + 1];
        for (double t : {0.0, 0.25, 0.5, 0.999}) {
            const double f = a.frame + (b.frame - a.frame) * t;
            if (!(f >= a.frame && f < b.frame)) continue;
            const kage::Value v = pv.at(f);
            for (int c = 0; c < components; ++c) {
                const double lo = std::min(a.v[size_t(c)], b.v[size_t(c)]), hi = std::max(a.v[size_t(c)], b.v[size_t(c)]);
                const double x = v.v[size_t(c)];
                if (a.interp == kage::Interp::Spline) continue;  // Catmull-Rom may overshoot
                if (!std::isfinite(hi - lo)) continue;           // the keys' difference overflows
                const double slack = 1e-9 * std::max({1.0, std::abs(lo), std::abs(hi)});
                if (!(x >= lo - slack && x <= hi + slack)) fail("a segment leaves its keys", f, x);
            }
        }
    }
    // Before the first key and after the last the value holds.
    if (!keys.empty()) {
        const kage::Value before = pv.at(keys.front().frame - 1e6), after = pv.at(keys.back().frame + 1e6);
        for (int c = 0; c < components; ++c) {
            if (before.v[size_t(c)] != keys.front().v[size_t(c)]) fail("the value before the first key does not hold", keys.front().frame - 1e6, before.v[size_t(c)]);
            if (after.v[size_t(c)] != keys.back().v[size_t(c)]) fail("the value after the last key does not hold", keys.back().frame + 1e6, after.v[size_t(c)]);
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
    const std::pair<const char*, const char*> params[] = {
        {"Tint", "opacity"}, {"Blur", "sigma"}, {"ShadowMapProject", "map_resolution"}, {"ShadowMapProject", "light_distance"},
        {"ShadowMapProject", "light_position"}, {"ShadowMapProject", "shift"}, {"Constant", "color"}};
    for (const auto& [type, name] : params) {
        const kage::ParamSpec& spec = *registry.find(type)->param(name);
        kage::ParamValue pv;
        try {
            pv = kage::parseParamValue(text, spec, "fuzz");
        } catch (const kage::Error&) {
            continue;
        }
        checkSegments(pv, kage::componentCount(spec.type));
    }
    // What a node sees: Tint's opacity keyed, on a grey input with alpha 1.
    static kage::testing::NodeHarness tint("Tint");
    try {
        tint.set("opacity", text);
    } catch (const kage::Error&) {
        return 0;
    }
    static const kage::Image grey = kage::testing::filled(2, 2, kage::Box2i{0, 0, 2, 2}, 0.5f, 0.5f, 0.5f, 1.0f);
    static bool connected = false;
    if (!connected) {
        tint.input("in", grey);
        tint.cache().setBudget(size_t(1) << 20);  // results of past inputs are not needed again
        connected = true;
    }
    for (double f : {-3.0, 0.0, 1.0, 1.5, 2.0, 7.0, 24.0, 100.0, 1e9}) {
        const kage::ImagePtr out = tint.evaluate(f);
        const float a = out->dataWindow().empty() ? 0.0f : out->at(0, 0, 3);
        if (!(a >= 0.0f && a <= 1.0f)) fail("Tint's keyed opacity leaves [0, 1]", f, a);
    }
    return 0;
}
