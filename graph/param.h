#pragma once
// Public (SDK), installed as <kage/graph/param.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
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
#include <type_traits>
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
    // The group the viewer shows it in ("light", "ground", ...); "" for none.
    std::string section;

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

// ---- Declaring parameters -------------------------------------------------------------------
//
// A node type declares each parameter once, from these helpers, and keeps the handle that
// NodeType::add() returns (graph/node_type.h); compute() then reads the value through the handle,
// typed, never by its name, so a misspelt parameter does not compile. Each helper says, in its
// return type, the C++ type a node reads the value as:
//   float -> double, int -> int, bool -> bool, string and path -> std::string,
//   vec2 -> Vec2, vec3 and color -> Vec3, enum -> a C++ enum whose values are the choices' indices
//   (or std::string, the choice's name, for enumParam with a string default).
using Vec2 = std::array<double, 2>;
using Vec3 = std::array<double, 3>;

template <class T>
struct ParamDecl : ParamSpec {};

// Whether a parameter of type `t` can be read as T.
template <class T>
constexpr bool readableAs(ParamType t)
{
    if constexpr (std::is_enum_v<T>) return t == ParamType::Enum;
    else if constexpr (std::is_same_v<T, double>) return t == ParamType::Float;
    else if constexpr (std::is_same_v<T, int>) return t == ParamType::Int;
    else if constexpr (std::is_same_v<T, bool>) return t == ParamType::Bool;
    else if constexpr (std::is_same_v<T, std::string>) return t == ParamType::String || t == ParamType::Path || t == ParamType::Enum;
    else if constexpr (std::is_same_v<T, Vec2>) return t == ParamType::Vec2;
    else if constexpr (std::is_same_v<T, Vec3>) return t == ParamType::Vec3 || t == ParamType::Color;
    else return false;
}

// The index of an enum value's choice, or -1 (ParamSpec::accepts has refused anything else).
int choiceIndex(const ParamSpec& spec, const std::string& choice);

// A value read as T (readableAs<T>(spec.type) holds).
template <class T>
T valueAs(const ParamSpec& spec, const Value& v)
{
    if constexpr (std::is_enum_v<T>) return T(choiceIndex(spec, v.s));
    else if constexpr (std::is_same_v<T, double>) return v.v[0];
    else if constexpr (std::is_same_v<T, int>) return int(v.v[0]);
    else if constexpr (std::is_same_v<T, bool>) return v.v[0] != 0;
    else if constexpr (std::is_same_v<T, std::string>) return v.s;
    else if constexpr (std::is_same_v<T, Vec2>) return Vec2{v.v[0], v.v[1]};
    else return Vec3{v.v[0], v.v[1], v.v[2]};
}

ParamDecl<double> floatParam(std::string name, double def, std::optional<double> min, std::optional<double> max, std::string doc);
ParamDecl<int> intParam(std::string name, int def, std::optional<double> min, std::optional<double> max, std::string doc);
ParamDecl<bool> boolParam(std::string name, bool def, std::string doc);
ParamDecl<std::string> enumParam(std::string name, std::vector<std::string> choices, std::string def, std::string doc);
// An enum read as E: choice i is E(i), so E lists its values in the choices' order.
template <class E>
    requires std::is_enum_v<E>
ParamDecl<E> enumParam(std::string name, std::vector<std::string> choices, E def, std::string doc)
{
    const auto i = size_t(def);
    std::string defName = i < choices.size() ? choices[i] : std::string();
    ParamDecl<E> d;
    static_cast<ParamSpec&>(d) = enumParam(std::move(name), std::move(choices), std::move(defName), std::move(doc));
    return d;
}
ParamDecl<std::string> stringParam(std::string name, std::string def, std::string doc, ParamType t = ParamType::String);
ParamDecl<Vec2> vec2Param(std::string name, Vec2 def, std::string doc);
ParamDecl<Vec3> vec3Param(std::string name, Vec3 def, std::string doc);
ParamDecl<Vec3> colorParam(std::string name, Vec3 def, std::string doc);
// `spec` with "auto" allowed and made its default.
template <class S>
S autoDefault(S spec)
{
    spec.allowAuto = true;
    spec.defaultValue.automatic = true;
    return spec;
}
// Marks a parameter as measured in pixels (ParamSpec::pixels).
template <class S>
S inPixels(S spec)
{
    spec.pixels = true;
    return spec;
}

} // namespace kage
