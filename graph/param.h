#pragma once
// Typed node parameters: their specification in the registry and their values in a graph.
//
// Every value is held as up to three doubles plus a string, read according to its type, so that
// hashing, keyframing and the text format treat all types alike. A numeric parameter is either a
// constant or a list of keys (shared/shadow-model.md, "Keyframes"); some parameters also accept
// "auto", meaning the node derives the value (ground_row from the reference frame, for instance).
#include "core/curve.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace kage {

class Hasher;

enum class ParamType { Float, Int, Bool, Enum, String, Path, Vec2, Vec3, Color };

const char* paramTypeName(ParamType t);
int componentCount(ParamType t);  // 0 for the string-valued types
inline bool isNumeric(ParamType t) { return componentCount(t) > 0 && t != ParamType::Bool; }

struct Value {
    std::array<double, 3> v{0, 0, 0};
    std::string s;
    bool automatic = false;

    double x() const { return v[0]; }
    bool operator==(const Value&) const = default;
};

struct ParamSpec {
    std::string name;
    ParamType type = ParamType::Float;
    Value defaultValue;
    std::optional<double> min, max;  // per component, inclusive
    std::vector<std::string> choices;  // Enum
    bool allowAuto = false;
    bool allowInfinity = false;
    bool even = false;  // Int: only even values (overhead_lights)
    // A length or position in the frame's pixels: at a proxy scale (Evaluator::setProxy) a node
    // sees it divided by the proxy factor, as its images are (inPixels below).
    bool pixels = false;
    std::string doc;

    // Whether `v` is a legal constant for this parameter; when not, `why` says what is wrong.
    bool accepts(const Value& v, std::string& why) const;
};

struct AnimKey {
    double frame = 0;
    std::array<double, 3> v{0, 0, 0};
    Interp interp = Interp::Linear;
    bool operator==(const AnimKey&) const = default;
};

// A parameter's value in a graph: a constant, or keys (numeric types only).
class ParamValue {
public:
    ParamValue() = default;
    explicit ParamValue(Value constant) : constant_(std::move(constant)) {}

    bool animated() const { return !keys_.empty(); }
    const Value& constant() const { return constant_; }
    const std::vector<AnimKey>& keys() const { return keys_; }

    void setConstant(Value v)
    {
        constant_ = std::move(v);
        keys_.clear();
    }
    // Sets or replaces the key at key.frame, keeping the keys sorted.
    void setKey(const AnimKey& key);
    bool removeKey(double frame);

    Value at(double frame) const;
    bool operator==(const ParamValue&) const = default;

private:
    Value constant_;
    std::vector<AnimKey> keys_;
};

// Hashes the value a parameter takes at one frame: what a result computed at that frame sees.
void hashValue(Hasher& h, ParamType type, const Value& v);

// Helpers for node authors declaring parameters.
ParamSpec floatParam(std::string name, double def, std::optional<double> min, std::optional<double> max,
                     std::string doc);
ParamSpec intParam(std::string name, int def, std::optional<double> min, std::optional<double> max,
                   std::string doc);
ParamSpec boolParam(std::string name, bool def, std::string doc);
ParamSpec enumParam(std::string name, std::vector<std::string> choices, std::string def, std::string doc);
ParamSpec stringParam(std::string name, std::string def, std::string doc, ParamType t = ParamType::String);
ParamSpec vec2Param(std::string name, std::array<double, 2> def, std::string doc);
ParamSpec vec3Param(std::string name, std::array<double, 3> def, std::string doc);
ParamSpec colorParam(std::string name, std::array<double, 3> def, std::string doc);
// `spec` with "auto" allowed and made its default.
ParamSpec autoDefault(ParamSpec spec);
// Marks a parameter as measured in pixels (ParamSpec::pixels).
ParamSpec inPixels(ParamSpec spec);

} // namespace kage
