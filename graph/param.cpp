#include "graph/param.h"

#include "core/hash.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace kage {

const char* paramTypeName(ParamType t)
{
    switch (t) {
    case ParamType::Float: return "float";
    case ParamType::Int: return "int";
    case ParamType::Bool: return "bool";
    case ParamType::Enum: return "enum";
    case ParamType::String: return "string";
    case ParamType::Path: return "path";
    case ParamType::Vec2: return "vec2";
    case ParamType::Vec3: return "vec3";
    case ParamType::Color: return "color";
    }
    return "?";
}

int componentCount(ParamType t)
{
    switch (t) {
    case ParamType::Float:
    case ParamType::Int:
    case ParamType::Bool: return 1;
    case ParamType::Vec2: return 2;
    case ParamType::Vec3:
    case ParamType::Color: return 3;
    default: return 0;
    }
}

bool ParamSpec::accepts(const Value& val, std::string& why) const
{
    if (val.automatic) {
        if (allowAuto) return true;
        why = "does not accept \"auto\"";
        return false;
    }
    if (type == ParamType::Enum) {
        if (std::find(choices.begin(), choices.end(), val.s) != choices.end()) return true;
        std::ostringstream os;
        os << "\"" << val.s << "\" is not one of";
        for (const auto& c : choices) os << " " << c;
        why = os.str();
        return false;
    }
    for (int c = 0; c < componentCount(type); ++c) {
        const double x = val.v[size_t(c)];
        std::ostringstream os;
        if (std::isnan(x) || (std::isinf(x) && !allowInfinity)) {
            os << "must be a finite number, not " << x;
            why = os.str();
            return false;
        }
        if (type == ParamType::Int && (x != std::floor(x) || std::abs(x) > 2147483647.0)) {
            os << "must be a whole number within 32 bits, not " << x;
            why = os.str();
            return false;
        }
        if (type == ParamType::Int && even && std::fmod(x, 2.0) != 0) {
            os << "must be even, not " << x;
            why = os.str();
            return false;
        }
        if ((min && x < *min) || (max && x > *max)) {
            os << x << " is out of range";
            if (min && max) os << " [" << *min << ", " << *max << "]";
            else if (min) os << " (at least " << *min << ")";
            else os << " (at most " << *max << ")";
            why = os.str();
            return false;
        }
    }
    return true;
}

void ParamValue::setKey(const AnimKey& key)
{
    auto it = std::lower_bound(keys_.begin(), keys_.end(), key.frame,
                               [](const AnimKey& k, double f) { return k.frame < f; });
    if (it != keys_.end() && it->frame == key.frame) *it = key;
    else keys_.insert(it, key);
}

bool ParamValue::removeKey(double frame)
{
    auto it = std::find_if(keys_.begin(), keys_.end(), [&](const AnimKey& k) { return k.frame == frame; });
    if (it == keys_.end()) return false;
    constant_.v = it->v;
    keys_.erase(it);
    return true;
}

Value ParamValue::at(double frame) const
{
    if (keys_.empty()) return constant_;
    Value out = constant_;
    out.automatic = false;
    std::vector<Key> curve(keys_.size());
    for (size_t c = 0; c < 3; ++c) {
        for (size_t i = 0; i < keys_.size(); ++i) curve[i] = {keys_[i].frame, keys_[i].v[c], keys_[i].interp};
        out.v[c] = evaluateCurve(curve, frame);
    }
    return out;
}

void hashValue(Hasher& h, ParamType type, const Value& v)
{
    if (v.automatic) {
        h.append("auto");
        return;
    }
    const int n = componentCount(type);
    if (n == 0) h.append(v.s);
    for (int c = 0; c < n; ++c) h.append(v.v[size_t(c)]);
}

namespace {
ParamSpec make(std::string name, ParamType t, Value def, std::string doc)
{
    ParamSpec s;
    s.name = std::move(name);
    s.type = t;
    s.defaultValue = std::move(def);
    s.doc = std::move(doc);
    return s;
}
Value num(double a, double b = 0, double c = 0) { return Value{{a, b, c}, {}, false}; }
Value str(std::string s) { return Value{{0, 0, 0}, std::move(s), false}; }

template <class T>
ParamDecl<T> decl(ParamSpec s)
{
    ParamDecl<T> d;
    static_cast<ParamSpec&>(d) = std::move(s);
    return d;
}
} // namespace

int choiceIndex(const ParamSpec& spec, const std::string& choice)
{
    const auto it = std::find(spec.choices.begin(), spec.choices.end(), choice);
    return it == spec.choices.end() ? -1 : int(it - spec.choices.begin());
}

ParamDecl<double> floatParam(std::string name, double def, std::optional<double> min, std::optional<double> max, std::string doc)
{
    ParamSpec s = make(std::move(name), ParamType::Float, num(def), std::move(doc));
    s.min = min;
    s.max = max;
    return decl<double>(std::move(s));
}

ParamDecl<int> intParam(std::string name, int def, std::optional<double> min, std::optional<double> max, std::string doc)
{
    ParamSpec s = make(std::move(name), ParamType::Int, num(def), std::move(doc));
    s.min = min;
    s.max = max;
    return decl<int>(std::move(s));
}

ParamDecl<bool> boolParam(std::string name, bool def, std::string doc)
{
    return decl<bool>(make(std::move(name), ParamType::Bool, num(def ? 1 : 0), std::move(doc)));
}

ParamDecl<std::string> enumParam(std::string name, std::vector<std::string> choices, std::string def, std::string doc)
{
    ParamSpec s = make(std::move(name), ParamType::Enum, str(std::move(def)), std::move(doc));
    s.choices = std::move(choices);
    return decl<std::string>(std::move(s));
}

ParamDecl<std::string> stringParam(std::string name, std::string def, std::string doc, ParamType t)
{
    return decl<std::string>(make(std::move(name), t, str(std::move(def)), std::move(doc)));
}

ParamDecl<Vec2> vec2Param(std::string name, Vec2 def, std::string doc)
{
    return decl<Vec2>(make(std::move(name), ParamType::Vec2, num(def[0], def[1]), std::move(doc)));
}

ParamDecl<Vec3> vec3Param(std::string name, Vec3 def, std::string doc)
{
    return decl<Vec3>(make(std::move(name), ParamType::Vec3, num(def[0], def[1], def[2]), std::move(doc)));
}

ParamDecl<Vec3> colorParam(std::string name, Vec3 def, std::string doc)
{
    return decl<Vec3>(make(std::move(name), ParamType::Color, num(def[0], def[1], def[2]), std::move(doc)));
}

} // namespace kage
