#include "graph/format.h"

#include "core/error.h"
#include "core/files.h"
#include "graph/frames.h"
#include "graph/limits.h"
#include "graph/plugins.h"
#include "graph/registry.h"

#include <nlohmann/json.hpp>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <dlfcn.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <unistd.h>

#ifndef KAGE_LIBRARY_DIR
#define KAGE_LIBRARY_DIR ""
#endif
#ifndef KAGE_INSTALLED_LIBRARY_DIR
#define KAGE_INSTALLED_LIBRARY_DIR ""
#endif

namespace kage {

using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

// ---- Where things are in the text -------------------------------------------------------------
// nlohmann::json keeps no source positions, so validation errors find theirs again with this small
// scanner: it walks the text along a path of object keys and returns the offset of the last key.
class Locator {
public:
    explicit Locator(const std::string& text) : t_(text) {}

    size_t find(const std::vector<std::string>& keys) const
    {
        size_t pos = 0, best = 0;
        skipWs(pos);
        for (const std::string& key : keys) {
            if (pos >= t_.size() || t_[pos] != '{') return best;
            ++pos;
            bool found = false;
            while (true) {
                skipWs(pos);
                if (pos >= t_.size() || t_[pos] != '"') return best;
                const size_t keyPos = pos;
                const std::string k = readString(pos);
                skipWs(pos);
                if (pos < t_.size() && t_[pos] == ':') ++pos;
                skipWs(pos);
                if (k == key) {
                    best = keyPos;
                    found = true;
                    break;
                }
                skipValue(pos);
                skipWs(pos);
                if (pos < t_.size() && t_[pos] == ',') ++pos;
                else return best;
            }
            if (!found) return best;
        }
        return best;
    }

    std::string lineCol(size_t offset) const
    {
        size_t line = 1, col = 1;
        for (size_t i = 0; i < offset && i < t_.size(); ++i) {
            if (t_[i] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
        return std::to_string(line) + ":" + std::to_string(col);
    }

private:
    void skipWs(size_t& p) const
    {
        while (p < t_.size() && (t_[p] == ' ' || t_[p] == '\n' || t_[p] == '\r' || t_[p] == '\t')) ++p;
    }
    std::string readString(size_t& p) const
    {
        std::string s;
        ++p;
        while (p < t_.size() && t_[p] != '"') {
            if (t_[p] == '\\' && p + 1 < t_.size()) ++p;
            s += t_[p++];
        }
        ++p;
        return s;
    }
    void skipValue(size_t& p) const
    {
        int depth = 0;
        while (p < t_.size()) {
            const char c = t_[p];
            if (c == '"') {
                readString(p);
                if (depth == 0) return;
                continue;
            }
            if (c == '{' || c == '[') ++depth;
            else if (c == '}' || c == ']') {
                if (depth == 0) return;
                if (--depth == 0) {
                    ++p;
                    return;
                }
            } else if (depth == 0 && (c == ',')) {
                return;
            }
            ++p;
        }
    }
    const std::string& t_;
};

// Calls f(start, length) on each JSON token of `t` in turn (a string, a punctuation character, or
// a run of anything else: a number, a literal, junk) until f returns true.
template <class F>
void scanTokens(const std::string& t, F f)
{
    size_t i = 0;
    while (i < t.size()) {
        const char c = t[i];
        if (c == ' ' || c == '\n' || c == '\r' || c == '\t') {
            ++i;
            continue;
        }
        const size_t start = i;
        if (c == '"') {
            for (++i; i < t.size() && t[i] != '"'; ++i)
                if (t[i] == '\\') ++i;
            i = std::min(i + 1, t.size());
        } else if (c == '{' || c == '}' || c == '[' || c == ']' || c == ':' || c == ',') {
            ++i;
        } else {
            while (i < t.size() && !std::strchr(" \n\r\t{}[]:,\"", t[i])) ++i;
            if (i == start) ++i;  // a NUL byte
        }
        if (f(start, i - start)) return;
    }
}

// ---- Parsing, bounded --------------------------------------------------------------------------
// nlohmann's parser takes any depth (it keeps its own stack) and keeps the last of a key given
// twice; kage refuses both. A value nested past limits::jsonDepth would overflow the stack later,
// in dump() and in every walk of a value (they recurse); a key given twice loses the first silently
// (a node defined twice, then "an unconnected input" where its links went). A SAX pass sees each
// key and container as it opens, and counts them so that the caller can find the refused one in
// the text again: the n-th '{' or '[', or the n-th key. (A pass of its own rather than the
// parser's callback: with a callback, nlohmann scans an object's members each time one of them
// closes, quadratic in a graph of 150,000 nodes.)
struct Refusal {
    bool duplicateKey = false;  // else too deep
    size_t index = 0;           // of the key, or of the container, in the order they appear
    std::string message;
};

class BoundsCheck : public nlohmann::json_sax<json> {
public:
    bool null() override { return true; }
    bool boolean(bool) override { return true; }
    bool number_integer(number_integer_t) override { return true; }
    bool number_unsigned(number_unsigned_t) override { return true; }
    bool number_float(number_float_t, const string_t&) override { return true; }
    bool string(string_t&) override { return true; }
    bool binary(binary_t&) override { return true; }
    bool start_object(std::size_t) override { return open(true); }
    bool start_array(std::size_t) override { return open(false); }
    bool end_object() override { return close(); }
    bool end_array() override { return close(); }
    bool key(string_t& k) override
    {
        Container& c = open_.back();
        c.key = k;
        if (!c.keys.insert(k).second) {
            const std::string message = open_.size() == 2 && c.name == "nodes"
                ? "node '" + k + "' is defined twice: each node has a name of its own (the second would replace the first)"
                : "key '" + k + "' is given twice" + (c.name.empty() ? std::string() : " in \"" + c.name + "\"") +
                      ": each key is given once (the second would replace the first)";
            throw Refusal{true, keys_, message};
        }
        ++keys_;
        return true;
    }
    // The parser proper reports the error, with its message.
    bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

private:
    struct Container {
        bool object;
        std::string name;  // the key it is the value of ("" at the top, "nodes", "params", ...)
        std::string key;   // an object's latest key
        std::set<std::string> keys;
    };
    bool open(bool object)
    {
        if (open_.size() + 1 > size_t(limits::jsonDepth))
            throw Refusal{false, containers_,
                          "nested more than " + std::to_string(limits::jsonDepth) + " levels deep (a graph file's objects and arrays nest at most " +
                              std::to_string(limits::jsonDepth) + " levels, \"ui\" metadata included)"};
        ++containers_;
        std::string name = open_.empty() ? "" : open_.back().object ? open_.back().key : open_.back().name;
        open_.push_back({object, std::move(name), "", {}});
        return true;
    }
    bool close()
    {
        open_.pop_back();
        return true;
    }
    std::vector<Container> open_;
    size_t containers_ = 0, keys_ = 0;
};

// Throws Refusal, or json::exception when the text is not JSON.
json parseBounded(const std::string& text)
{
    BoundsCheck check;
    if (!json::sax_parse(text, &check)) return json::parse(text);  // throws the parser's own error
    return json::parse(text);
}

// The offset in `t` of a parser's refusal: its container's opening bracket, or its key.
size_t refusalOffset(const std::string& t, const Refusal& r)
{
    size_t seen = 0, at = 0, previous = std::string::npos;
    bool found = false;
    scanTokens(t, [&](size_t start, size_t length) {
        if (r.duplicateKey) {
            // A key is a string token followed by ':'.
            if (length == 1 && t[start] == ':' && previous != std::string::npos && t[previous] == '"') {
                if (seen++ == r.index) {
                    at = previous;
                    found = true;
                    return true;
                }
            }
            previous = start;
            return false;
        }
        if (length == 1 && (t[start] == '{' || t[start] == '[') && seen++ == r.index) {
            at = start;
            found = true;
            return true;
        }
        return false;
    });
    return found ? at : 0;
}

std::string describe(const json& j)
{
    std::string s = j.dump();
    return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

// Closest name by edit distance, for "did you mean" hints.
std::string suggest(const std::string& word, const std::vector<std::string>& names)
{
    size_t bestD = 3;
    std::string best;
    for (const std::string& n : names) {
        std::vector<size_t> prev(n.size() + 1), cur(n.size() + 1);
        for (size_t j = 0; j <= n.size(); ++j) prev[j] = j;
        for (size_t i = 1; i <= word.size(); ++i) {
            cur[0] = i;
            for (size_t j = 1; j <= n.size(); ++j)
                cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (word[i - 1] == n[j - 1] ? 0 : 1)});
            std::swap(prev, cur);
        }
        if (prev[n.size()] < bestD) {
            bestD = prev[n.size()];
            best = n;
        }
    }
    return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

// ---- Parameter values <-> JSON ----------------------------------------------------------------

// "a float", "an int", "an enum".
std::string withArticle(ParamType t)
{
    const std::string name = paramTypeName(t);
    return (std::strchr("aeiou", name[0]) ? "an " : "a ") + name;
}

// A string becomes a path or a name for C APIs that stop at a NUL ("a\u0000b.png" would read
// "a"), so no string in a graph may hold one.
bool hasNul(const std::string& s) { return s.find('\0') != std::string::npos; }
const std::string nulMessage = "holds a NUL character (\\u0000), which no path or name may hold";

// Reads a constant. Returns false with `why` set when the JSON is not of the parameter's type.
bool constantFromJson(const json& j, const ParamSpec& spec, Value& out, std::string& why)
{
    out = Value{};
    if (j.is_string() && j.get<std::string>() == "auto" && spec.allowAuto) {
        out.automatic = true;
        return true;
    }
    const int n = componentCount(spec.type);
    const auto number = [&](const json& e, double& d) {
        if (e.is_number()) {
            d = e.get<double>();
            return true;
        }
        if (e.is_string() && spec.allowInfinity && (e.get<std::string>() == "inf")) {
            d = INFINITY;
            return true;
        }
        return false;
    };
    switch (spec.type) {
    case ParamType::Bool:
        if (!j.is_boolean()) break;
        out.v[0] = j.get<bool>() ? 1 : 0;
        return true;
    case ParamType::Float:
    case ParamType::Int:
        if (!number(j, out.v[0])) break;
        return true;
    case ParamType::Vec2:
    case ParamType::Vec3:
    case ParamType::Color:
        if (!j.is_array() || int(j.size()) != n) break;
        for (int c = 0; c < n; ++c)
            if (!number(j[size_t(c)], out.v[size_t(c)])) {
                why = "expects " + std::to_string(n) + " numbers, got " + describe(j);
                return false;
            }
        return true;
    case ParamType::Enum:
    case ParamType::String:
    case ParamType::Path:
        if (!j.is_string()) break;
        out.s = j.get<std::string>();
        if (hasNul(out.s)) {
            why = nulMessage;
            return false;
        }
        return true;
    }
    if (spec.type == ParamType::Vec2 || spec.type == ParamType::Vec3 || spec.type == ParamType::Color)
        why = "expects " + withArticle(spec.type) + " of " + std::to_string(n) + " numbers, got " + describe(j);
    else
        why = "expects " + withArticle(spec.type) + (spec.allowAuto ? " or \"auto\"" : "") + ", got " + describe(j);
    return false;
}

json constantToJson(const Value& v, const ParamSpec& spec)
{
    if (v.automatic) return "auto";
    const auto number = [&](double d) -> json {
        if (std::isinf(d)) return "inf";
        if (spec.type == ParamType::Int) return (long long)d;
        return d;
    };
    switch (spec.type) {
    case ParamType::Bool: return v.v[0] != 0;
    case ParamType::Float:
    case ParamType::Int: return number(v.v[0]);
    case ParamType::Vec2: return json::array({number(v.v[0]), number(v.v[1])});
    case ParamType::Vec3:
    case ParamType::Color: return json::array({number(v.v[0]), number(v.v[1]), number(v.v[2])});
    default: return v.s;
    }
}

// Reads a parameter value (constant or keys). Throws Error(why) without position; the caller adds it.
ParamValue paramFromJson(const json& j, const ParamSpec& spec)
{
    std::string why;
    if (j.is_object()) {
        if (!isNumeric(spec.type)) throw Error(withArticle(spec.type) + " parameter cannot be keyed");
        if (j.size() != 1 || !j.contains("keys") || !j["keys"].is_array() || j["keys"].empty())
            throw Error("an animated value is {\"keys\": [[frame, value, \"interpolation\"], ...]}");
        ParamValue pv(spec.defaultValue);
        pv.setConstant(Value{});
        double previous = -INFINITY;
        for (const json& k : j["keys"]) {
            if (!k.is_array() || k.size() < 2 || k.size() > 3 || !k[0].is_number())
                throw Error("a key is [frame, value] or [frame, value, \"interpolation\"], got " + describe(k));
            AnimKey key;
            key.frame = k[0].get<double>();
            if (!(std::abs(key.frame) <= limits::frameNumber))
                throw Error("key at frame " + frameText(key.frame) + " is beyond the frames kage renders (" + frameLimitText() + ")");
            if (key.frame <= previous) throw Error("keys must be in increasing frame order, with one key a frame");
            previous = key.frame;
            Value v;
            if (!constantFromJson(k[1], spec, v, why) || v.automatic) throw Error("key at frame " + describe(k[0]) + ": " + (why.empty() ? "cannot be \"auto\"" : why));
            if (!spec.accepts(v, why)) throw Error("key at frame " + describe(k[0]) + ": " + why);
            key.v = v.v;
            if (k.size() == 3) {
                if (!k[2].is_string() || !parseInterp(k[2].get<std::string>(), key.interp))
                    throw Error("interpolation " + describe(k[2]) + " is not one of constant linear smooth spline");
            }
            pv.setKey(key);
        }
        return pv;
    }
    Value v;
    if (!constantFromJson(j, spec, v, why)) throw Error(why);
    if (!spec.accepts(v, why)) throw Error(why);
    return ParamValue(v);
}

json paramToJson(const ParamValue& pv, const ParamSpec& spec)
{
    if (!pv.animated()) return constantToJson(pv.constant(), spec);
    json keys = json::array();
    for (const AnimKey& k : pv.keys()) {
        Value v;
        v.v = k.v;
        keys.push_back(json::array({k.frame, constantToJson(v, spec), interpName(k.interp)}));
    }
    return json{{"keys", keys}};
}

bool isDefault(const ParamValue& pv, const ParamSpec& spec)
{
    if (pv.animated()) return false;
    const Value& a = pv.constant();
    const Value& b = spec.defaultValue;
    if (a.automatic || b.automatic) return a.automatic == b.automatic;
    const int n = componentCount(spec.type);
    if (n == 0) return a.s == b.s;
    for (int c = 0; c < n; ++c)
        if (a.v[size_t(c)] != b.v[size_t(c)]) return false;
    return true;
}

bool parseLink(const std::string& s, Link& out)
{
    if (s.empty()) return false;
    const size_t dot = s.find('.', s[0] == '@' ? 1 : 0);
    out.node = s.substr(0, dot);
    out.output = dot == std::string::npos ? "" : s.substr(dot + 1);
    return !out.node.empty() && out.node != "@";
}

// ---- Loading ----------------------------------------------------------------------------------

// Groups nested past limits::groupDepth: named once, with the chain of files, not once a level.
class GroupsTooDeep : public Error {
public:
    using Error::Error;
};

// Throws an Error at the position of a key path; never returns.
using FailFn = std::function<void(const std::vector<std::string>&, const std::string&)>;

class Loader {
public:
    Loader(const Registry& r, const LoadOptions& o) : registry_(r), options_(o) {}

    Graph loadFile(const std::string& path)
    {
        checkInputFile(path, "cannot open graph file");
        std::ifstream in(path, std::ios::binary);
        if (!in) throw Error(path + ": cannot open graph file");
        std::stringstream ss;
        ss << in.rdbuf();
        return parse(ss.str(), path);
    }

    Graph parse(const std::string& text, const std::string& path)
    {
        const Locator loc(text);
        const std::string file = path.empty() ? "<graph>" : path;
        const FailFn fail = [&](const std::vector<std::string>& keys, const std::string& msg) {
            throw Error(file + ":" + loc.lineCol(loc.find(keys)) + ": " + msg);
        };
        json doc = parseJson(text, file, loc);
        if (!doc.is_object()) fail({}, "a graph file is a JSON object");
        readVersion(doc, fail);
        for (const auto& [key, value] : doc.items())
            if (key != "kage" && key != "settings" && key != "nodes" && key != "group")
                fail({key}, "unknown section '" + key + "'" + suggest(key, {"kage", "settings", "nodes", "group"}));

        Graph g;
        g.path = path;
        if (doc.contains("settings")) parseSettings(doc["settings"], g, fail);
        if (options_.plugins) loadGraphPlugins(g, *options_.plugins, fail);
        if (!doc.contains("nodes")) fail({}, "missing \"nodes\": an object of nodes by name");
        if (!doc["nodes"].is_object()) fail({"nodes"}, "\"nodes\" is an object of nodes by name, not " + describe(doc["nodes"]));
        for (const auto& [name, nj] : doc["nodes"].items()) g.nodes[name] = parseNode(name, nj, g, fail);
        if (doc.contains("group")) parseInterface(doc["group"], g, fail);
        checkLinks(g, fail);
        return g;
    }

    // The text as JSON, or an error at the line and column where it stops being JSON.
    static json parseJson(const std::string& text, const std::string& file, const Locator& loc)
    {
        try {
            return parseBounded(text);
        } catch (const Refusal& r) {
            throw Error(file + ":" + loc.lineCol(refusalOffset(text, r)) + ": " + r.message);
        } catch (const json::exception& e) {
            // A parse_error's byte is one past the last character read: the bad character itself
            // when the lexer fails ("last read: ..."), else the end of a well-formed token that may
            // not stand there, which is pointed at by its start. A number too large for a double
            // is an out_of_range error with no position at all: find the first such number.
            const std::string what = e.what();
            size_t at = 0;
            if (const auto* pe = dynamic_cast<const json::parse_error*>(&e)) {
                at = pe->byte > 0 ? pe->byte - 1 : 0;
                if (what.find("last read:") == std::string::npos)
                    scanTokens(text, [&](size_t start, size_t length) {
                        if (start + length <= at) return false;
                        at = start;
                        return true;
                    });
            } else {
                scanTokens(text, [&](size_t start, size_t length) {
                    const std::string token = text.substr(start, length);
                    if (token[0] != '-' && !std::isdigit((unsigned char)token[0])) return false;
                    if (std::isfinite(std::strtod(token.c_str(), nullptr))) return false;
                    at = start;
                    return true;
                });
            }
            // Drop nlohmann's own prefix and position ("[json.exception.parse_error.101] parse
            // error at line 2, column 9: "), which counts differently.
            size_t cut = what.find("] ");
            cut = cut == std::string::npos ? 0 : cut + 2;
            if (const size_t column = what.find("column ", cut); column != std::string::npos)
                if (const size_t colon = what.find(": ", column); colon != std::string::npos) cut = colon + 2;
            throw Error(file + ":" + loc.lineCol(at) + ": malformed JSON: " + what.substr(cut));
        }
    }

    // "kage": the format version, checked and migrated from to this kage's.
    static void readVersion(json& doc, const FailFn& fail)
    {
        if (!doc.contains("kage")) fail({}, "missing \"kage\": the format version (this kage writes " + std::to_string(formatVersion) + ")");
        if (!doc["kage"].is_number_integer()) fail({"kage"}, "\"kage\" is the format version, a whole number");
        // Compared as the 64-bit number it is: as an int, 4294967297 would be version 1.
        const json& v = doc["kage"];
        const bool newer = v.is_number_unsigned() ? v.get<uint64_t>() > uint64_t(formatVersion) : v.get<int64_t>() > formatVersion;
        if (newer) fail({"kage"}, "format version " + v.dump() + " is newer than this kage reads (" + std::to_string(formatVersion) + "): upgrade kage");
        if (v.get<int64_t>() < 1) fail({"kage"}, "format version " + v.dump() + " does not exist");
        migrate(doc, int(v.get<int64_t>()));
    }

    static void parseSettings(const json& s, Graph& g, const FailFn& fail)
    {
        if (!s.is_object()) fail({"settings"}, "\"settings\" is an object");
        for (const auto& [key, value] : s.items()) {
            if (key == "plugins") {
                parsePluginList(value, g, fail);
                continue;
            }
            if (!value.is_string()) fail({"settings", key}, "setting '" + key + "' is a string");
            if (hasNul(value.get<std::string>())) fail({"settings", key}, "setting '" + key + "' " + nulMessage);
            if (key == "frames") {
                g.settings.frames = value.get<std::string>();
                try {
                    parseFrames(g.settings.frames);
                } catch (const Error& e) {
                    fail({"settings", key}, std::string("setting 'frames': ") + e.what());
                }
            } else if (key == "ocio_config") {
                g.settings.ocioConfig = value.get<std::string>();
            } else {
                fail({"settings", key}, "unknown setting '" + key + "'" + suggest(key, {"frames", "ocio_config", "plugins"}));
            }
        }
    }

    static void parsePluginList(const json& list, Graph& g, const FailFn& fail)
    {
        const std::vector<std::string> at{"settings", "plugins"};
        if (!list.is_array()) fail(at, "setting 'plugins' is a list of plugin files (relative to the graph's folder)");
        for (const json& p : list) {
            if (!p.is_string() || p.get<std::string>().empty()) fail(at, "setting 'plugins': each entry is a plugin file's path, not " + describe(p));
            if (hasNul(p.get<std::string>())) fail(at, "setting 'plugins': an entry " + nulMessage);
            g.settings.plugins.push_back(p.get<std::string>());
        }
    }

    // Before the nodes are read, so that their types are known; a plugin already loaded (from
    // KAGE_PLUGIN_PATH, or by another graph) is not loaded again.
    static void loadGraphPlugins(const Graph& g, Registry& registry, const FailFn& fail)
    {
        for (const std::string& p : g.settings.plugins) {
            const fs::path file = fs::path(p).is_absolute() ? fs::path(p) : fs::path(g.directory()) / p;
            try {
                loadPlugin(file.string(), registry);
            } catch (const Error& e) {
                fail({"settings", "plugins"}, "setting 'plugins': " + std::string(e.what()));
            }
        }
    }

    // One node: its type (or group file), parameters, inputs and UI metadata.
    NodeDesc parseNode(const std::string& name, const json& nj, const Graph& g, const FailFn& fail)
    {
        const std::vector<std::string> at{"nodes", name};
        if (!validName(name)) fail(at, invalidNameMessage("node name", name));
        if (!nj.is_object()) fail(at, "node '" + name + "' is an object");
        NodeDesc n;
        n.name = name;
        for (const auto& [key, value] : nj.items())
            if (key != "type" && key != "file" && key != "params" && key != "inputs" && key != "ui")
                fail({"nodes", name, key}, "node '" + name + "': unknown field '" + key + "'" + suggest(key, {"type", "file", "params", "inputs", "ui"}));
        if (!nj.contains("type") || !nj["type"].is_string()) fail(at, "node '" + name + "' needs a \"type\"");
        n.type = nj["type"].get<std::string>();
        const NodeType* type = nullptr;
        if (n.type == groupTypeName) {
            if (!nj.contains("file") || !nj["file"].is_string()) fail(at, "group node '" + name + "' needs a \"file\": the group definition it instantiates");
            n.groupFile = nj["file"].get<std::string>();
            if (hasNul(n.groupFile)) fail({"nodes", name, "file"}, "group node '" + name + "': its \"file\" " + nulMessage);
            try {
                n.group = loadGroup(n.groupFile, g.directory());
            } catch (const GroupsTooDeep& e) {
                if (!stack_.empty()) throw;  // its chain names every file: the top-level file alone adds where
                fail({"nodes", name, "file"}, "group node '" + name + "': " + std::string(e.what()));
            } catch (const Error& e) {
                fail({"nodes", name, "file"}, "group node '" + name + "': " + e.what());
            }
        } else {
            type = registry_.find(n.type);
            if (!type)
                fail({"nodes", name, "type"}, "node '" + name + "': unknown node type '" + n.type + "'" + suggest(n.type, registry_.names()) +
                                                  "; types beyond the built-ins come from plugins, on KAGE_PLUGIN_PATH "
                                                  "or in the graph's settings.plugins");
            if (nj.contains("file")) fail({"nodes", name, "file"}, "node '" + name + "': only a Group has a \"file\"");
        }
        if (nj.contains("params")) parseParams(nj["params"], n, type, fail);
        if (nj.contains("inputs")) parseInputs(nj["inputs"], n, type, fail);
        if (nj.contains("ui")) n.metadata = nj["ui"].dump();
        return n;
    }

    static void parseParams(const json& pj, NodeDesc& n, const NodeType* type, const FailFn& fail)
    {
        const std::string& name = n.name;
        if (!pj.is_object()) fail({"nodes", name, "params"}, "node '" + name + "': \"params\" is an object");
        for (const auto& [pname, vj] : pj.items()) {
            const ParamSpec* spec = findParamSpec(n, type, pname);
            if (!spec) {
                std::vector<std::string> names;
                if (n.group)
                    for (const auto& p : n.group->params) names.push_back(p.name);
                else
                    for (const auto& p : type->params()) names.push_back(p.name);
                fail({"nodes", name, "params", pname}, "node '" + name + "': unknown parameter '" + pname + "'" + suggest(pname, names));
            }
            try {
                n.params[pname] = paramFromJson(vj, *spec);
            } catch (const Error& e) {
                fail({"nodes", name, "params", pname}, "node '" + name + "': parameter '" + pname + "' " + e.what());
            }
        }
    }

    static void parseInputs(const json& ij, NodeDesc& n, const NodeType* type, const FailFn& fail)
    {
        const std::string& name = n.name;
        if (!ij.is_object()) fail({"nodes", name, "inputs"}, "node '" + name + "': \"inputs\" is an object");
        for (const auto& [port, lj] : ij.items()) {
            const std::vector<std::string> pat{"nodes", name, "inputs", port};
            const std::vector<PortSpec>& ports = n.group ? n.group->inputs : type->inputs();
            const PortSpec* ps = nullptr;
            std::vector<std::string> names;
            for (const auto& p : ports) {
                names.push_back(p.name);
                if (p.name == port) ps = &p;
            }
            if (!ps) fail(pat, "node '" + name + "': unknown input '" + port + "'" + suggest(port, names));
            Link link;
            if (!lj.is_string() || !parseLink(lj.get<std::string>(), link))
                fail(pat, "node '" + name + "': input '" + port + "' is \"node\" or \"node.output\", got " + describe(lj));
            n.inputs[port] = link;
        }
    }

private:
    // Upgrades a document written by an older kage to the current form. Version 1 is the first,
    // so there is nothing to do yet; each future version adds a step here, and old files keep loading.
    static void migrate(json& doc, int version)
    {
        (void)version;
        doc["kage"] = formatVersion;
    }

    void checkLinks(const Graph& g, const FailFn& fail) const
    {
        for (const auto& [name, n] : g.nodes) {
            const NodeType* type = n.group ? nullptr : registry_.find(n.type);
            const std::vector<PortSpec>& ports = n.group ? n.group->inputs : type->inputs();
            for (const auto& [port, link] : n.inputs) {
                const std::vector<std::string> at{"nodes", name, "inputs", port};
                std::string expected;
                for (const auto& p : ports)
                    if (p.name == port) expected = p.type;
                std::string got;
                if (link.isGroupInput()) {
                    if (!g.interface) fail(at, "node '" + name + "': input '" + port + "' links to group input '" + link.node + "', but this file is not a group");
                    for (const auto& p : g.interface->inputs)
                        if (p.name == link.groupPort()) got = p.type;
                    if (got.empty()) fail(at, "node '" + name + "': input '" + port + "' links to '" + link.node + "', which is not an input of this group");
                } else {
                    if (link.node == name) fail(at, "node '" + name + "': input '" + port + "' links to the node itself");
                    const NodeDesc* src = g.find(link.node);
                    if (!src) {
                        std::vector<std::string> names;
                        for (const auto& [k, v] : g.nodes) names.push_back(k);
                        fail(at, "node '" + name + "': input '" + port + "' links to missing node '" + link.node + "'" + suggest(link.node, names));
                    }
                    got = outputType(*src, link.output);
                    if (got.empty()) fail(at, "node '" + name + "': input '" + port + "' links to missing output '" + link.text() + "'");
                }
                if (got != expected)
                    fail(at, "node '" + name + "': input '" + port + "' takes " + expected + ", but '" + link.text() + "' gives " + got);
            }
        }
    }

    std::string outputType(const NodeDesc& n, const std::string& output) const
    {
        const std::vector<PortSpec>* outs = nullptr;
        if (n.group) outs = &n.group->outputs;
        else if (const NodeType* t = registry_.find(n.type)) outs = &t->outputs();
        if (!outs || outs->empty()) return "";
        if (output.empty()) return (*outs)[0].type;
        for (const auto& p : *outs)
            if (p.name == output) return p.type;
        return "";
    }

    void parseInterface(const json& gj, Graph& g, const FailFn& fail)
    {
        if (!gj.is_object()) fail({"group"}, "\"group\" is an object");
        // A member of the group or of a port (`owner` says which), or `def` when absent; of another
        // JSON kind it is one error naming it (nlohmann's value() would throw a type_error of its own).
        const auto text = [&](const json& j, const char* key, std::string def, const std::vector<std::string>& at, const std::string& owner) {
            if (!j.contains(key)) return def;
            if (!j[key].is_string()) fail(at, owner + " \"" + key + "\" is a string, not " + describe(j[key]));
            return j[key].get<std::string>();
        };
        GroupDef def;
        def.path = g.path;
        def.name = text(gj, "name", fs::path(g.path).stem().string(), {"group", "name"}, "group");
        def.doc = text(gj, "doc", "", {"group", "doc"}, "group");
        const auto ports = [&](const char* key, std::vector<PortSpec>& out) {
            if (!gj.contains(key)) return;
            if (!gj[key].is_array()) fail({"group", key}, std::string("group \"") + key + "\" is a list of ports");
            for (const json& pj : gj[key]) {
                if (!pj.is_object() || !pj.contains("name") || !pj["name"].is_string())
                    fail({"group", key}, std::string("each of the group's ") + key + " is {\"name\": ..., \"doc\": ...}");
                PortSpec p;
                p.name = pj["name"].get<std::string>();
                if (!validName(p.name)) fail({"group", key}, invalidNameMessage(std::string("group ") + (key == std::string("inputs") ? "input" : "output"), p.name));
                const std::string port = "group port '" + p.name + "':";
                p.type = text(pj, "type", imagePort, {"group", key}, port);
                if (pj.contains("optional") && !pj["optional"].is_boolean())
                    fail({"group", key}, port + " \"optional\" is true or false, not " + describe(pj["optional"]));
                p.optional = pj.value("optional", false);
                p.doc = text(pj, "doc", "", {"group", key}, port);
                if (key == std::string("outputs")) {
                    Link link;
                    if (!pj.contains("from") || !pj["from"].is_string() || !parseLink(pj["from"].get<std::string>(), link))
                        fail({"group", key}, "group output '" + p.name + "' needs \"from\": the inner \"node\" or \"node.output\"");
                    // Like an input link: from an inner node's output or straight from a group
                    // input, and of the type the output declares.
                    std::string got;
                    if (link.isGroupInput()) {
                        for (const PortSpec& in : def.inputs)
                            if (in.name == link.groupPort() && link.output.empty()) got = in.type;
                        if (got.empty()) fail({"group", key}, "group output '" + p.name + "' comes from '" + link.text() + "', which is not an input of this group");
                    } else {
                        const NodeDesc* src = g.find(link.node);
                        if (!src) fail({"group", key}, "group output '" + p.name + "' comes from missing node '" + link.node + "'");
                        got = outputType(*src, link.output);
                        if (got.empty()) fail({"group", key}, "group output '" + p.name + "' comes from missing output '" + link.text() + "'");
                    }
                    if (got != p.type)
                        fail({"group", key}, "group output '" + p.name + "' is " + p.type + ", but '" + link.text() + "' gives " + got);
                    def.outputLinks[p.name] = link;
                }
                out.push_back(p);
            }
        };
        ports("inputs", def.inputs);
        ports("outputs", def.outputs);
        if (def.outputs.empty()) fail({"group"}, "a group needs at least one output");
        if (gj.contains("parameters")) {
            if (!gj["parameters"].is_object()) fail({"group", "parameters"}, "group \"parameters\" maps a name to \"node.param\" or a list of them");
            for (const auto& [pname, tj] : gj["parameters"].items()) {
                const std::vector<std::string> at{"group", "parameters", pname};
                if (!validName(pname)) fail(at, invalidNameMessage("promoted parameter", pname));
                PromotedParam pp;
                pp.name = pname;
                std::vector<std::string> targets;
                if (tj.is_string()) targets.push_back(tj.get<std::string>());
                else if (tj.is_array())
                    for (const json& t : tj)
                        if (t.is_string()) targets.push_back(t.get<std::string>());
                if (targets.empty()) fail(at, "promoted parameter '" + pname + "' needs \"node.param\" targets");
                for (size_t i = 0; i < targets.size(); ++i) {
                    const size_t dot = targets[i].find('.');
                    const std::string node = targets[i].substr(0, dot);
                    const std::string param = dot == std::string::npos ? "" : targets[i].substr(dot + 1);
                    const NodeDesc* n = g.find(node);
                    const ParamSpec* spec = n ? findParamSpec(*n, n->group ? nullptr : registry_.find(n->type), param) : nullptr;
                    if (!spec) fail(at, "promoted parameter '" + pname + "' targets missing '" + targets[i] + "'");
                    if (i == 0) {
                        pp.spec = *spec;
                        pp.spec.name = pname;
                        // The value inside the group is the promoted parameter's default.
                        if (auto it = n->params.find(param); it != n->params.end() && !it->second.animated())
                            pp.spec.defaultValue = it->second.constant();
                        else if (n->group)
                            pp.spec.defaultValue = spec->defaultValue;
                    } else if (spec->type != pp.spec.type) {
                        fail(at, "promoted parameter '" + pname + "' targets parameters of different types");
                    }
                    pp.targets.emplace_back(node, param);
                }
                def.params.push_back(std::move(pp));
            }
        }
        g.interface = std::move(def);
    }

    std::shared_ptr<const GroupDef> loadGroup(const std::string& file, const std::string& fromDir)
    {
        // A graph of many instances of one group looks its file up once.
        const std::string asked = fromDir + '\n' + file;
        if (auto it = located_.find(asked); it != located_.end()) return groups_.at(it->second);
        std::vector<std::string> dirs{fromDir};
        dirs.insert(dirs.end(), options_.searchPath.begin(), options_.searchPath.end());
        std::string found;
        for (const std::string& d : dirs) {
            if (d.empty()) continue;
            const fs::path p = fs::path(file).is_absolute() ? fs::path(file) : fs::path(d) / file;
            std::error_code ec;
            const fs::file_status st = fs::status(p, ec);
            if (fs::is_regular_file(st)) {
                found = fs::weakly_canonical(p, ec).string();
                break;
            }
            // Something of that name that cannot be read as a file (reading a FIFO would block).
            if (fs::exists(st))
                throw Error("group file '" + p.string() + "' is " + (fs::is_directory(st) ? "a folder" : "not a regular file (a pipe or a device)"));
        }
        if (found.empty()) {
            std::string where;
            for (const std::string& d : dirs)
                if (!d.empty()) where += " " + d;
            throw Error("group file '" + file + "' not found (looked in" + where + ")");
        }
        if (auto it = groups_.find(found); it != groups_.end()) {
            located_[asked] = found;
            return it->second;
        }
        for (const std::string& s : stack_)
            if (s == found) throw Error("group file '" + found + "' includes itself");
        if (stack_.size() >= size_t(limits::groupDepth)) {
            std::string chain;
            for (const std::string& s : stack_) chain += fs::path(s).filename().string() + " > ";
            throw GroupsTooDeep("group files nested more than " + std::to_string(limits::groupDepth) + " deep (" + chain +
                                fs::path(found).filename().string() + "): at most " + std::to_string(limits::groupDepth) +
                                " levels of groups inside groups");
        }
        stack_.push_back(found);
        Graph inner;
        try {
            inner = loadFile(found);
        } catch (...) {
            stack_.pop_back();  // so that the file that refers to it knows it is the top one
            throw;
        }
        stack_.pop_back();
        if (!inner.interface) throw Error("'" + found + "' is a graph, not a group: it has no \"group\" section");
        auto def = std::make_shared<GroupDef>(*inner.interface);
        inner.interface.reset();
        def->graph = std::make_shared<const Graph>(std::move(inner));
        groups_[found] = def;
        located_[asked] = found;
        return def;
    }

    const Registry& registry_;
    const LoadOptions& options_;
    std::vector<std::string> stack_;
    std::map<std::string, std::shared_ptr<const GroupDef>> groups_;
    std::map<std::string, std::string> located_;  // (folder, file as written) -> the file found
};

// ---- Saving -----------------------------------------------------------------------------------

// Whether leaving promoted parameter `p` unset gives every one of its targets the value `pv`: only
// then is writing it redundant. (Its spec's default is only the first target's value inside the
// group, and a keyed value inside has no constant default to compare with.)
bool promotedIsDefault(const ParamValue& pv, const PromotedParam& p, const GroupDef& def, const Registry& registry)
{
    if (!isDefault(pv, p.spec) || !def.graph) return false;
    for (const auto& [node, param] : p.targets) {
        const NodeDesc* n = def.graph->find(node);
        if (!n) return false;
        if (auto it = n->params.find(param); it != n->params.end()) {
            if (it->second.animated()) return false;
            ParamSpec inside = p.spec;
            inside.defaultValue = it->second.constant();
            if (!isDefault(pv, inside)) return false;
        } else if (n->group) {
            const PromotedParam* q = n->group->param(param);
            if (!q || !promotedIsDefault(pv, *q, *n->group, registry)) return false;
        } else {
            const NodeType* t = registry.find(n->type);
            const ParamSpec* spec = t ? t->param(param) : nullptr;
            if (!spec || !isDefault(pv, *spec)) return false;
        }
    }
    return true;
}

json toJson(const Graph& g, const Registry& registry)
{
    json doc;
    doc["kage"] = formatVersion;
    json settings = json::object();
    if (!g.settings.frames.empty()) settings["frames"] = g.settings.frames;
    if (!g.settings.ocioConfig.empty()) settings["ocio_config"] = g.settings.ocioConfig;
    if (!g.settings.plugins.empty()) settings["plugins"] = g.settings.plugins;
    if (!settings.empty()) doc["settings"] = settings;
    json nodes = json::object();
    for (const auto& [name, n] : g.nodes) {
        json nj;
        nj["type"] = n.type;
        if (n.group) nj["file"] = n.groupFile;
        const NodeType* type = n.group ? nullptr : registry.find(n.type);
        json params = json::object();
        for (const auto& [pname, pv] : n.params) {
            const ParamSpec* spec = findParamSpec(n, type, pname);
            if (!spec) continue;
            const bool redundant = n.group ? promotedIsDefault(pv, *n.group->param(pname), *n.group, registry)
                                           : isDefault(pv, *spec);
            if (!redundant) params[pname] = paramToJson(pv, *spec);
        }
        if (!params.empty()) nj["params"] = params;
        json inputs = json::object();
        for (const auto& [port, link] : n.inputs) inputs[port] = link.text();
        if (!inputs.empty()) nj["inputs"] = inputs;
        if (!n.metadata.empty()) nj["ui"] = json::parse(n.metadata);
        nodes[name] = nj;
    }
    doc["nodes"] = nodes;
    if (g.interface) {
        const GroupDef& d = *g.interface;
        json gj;
        gj["name"] = d.name;
        if (!d.doc.empty()) gj["doc"] = d.doc;
        const auto ports = [&](const std::vector<PortSpec>& ps, bool outputs) {
            json arr = json::array();
            for (const PortSpec& p : ps) {
                json pj{{"name", p.name}};
                if (p.type != imagePort) pj["type"] = p.type;
                if (p.optional) pj["optional"] = true;
                if (!p.doc.empty()) pj["doc"] = p.doc;
                if (outputs) pj["from"] = d.outputLinks.at(p.name).text();
                arr.push_back(pj);
            }
            return arr;
        };
        if (!d.inputs.empty()) gj["inputs"] = ports(d.inputs, false);
        gj["outputs"] = ports(d.outputs, true);
        json params = json::object();
        for (const PromotedParam& p : d.params) {
            if (p.targets.size() == 1) params[p.name] = p.targets[0].first + "." + p.targets[0].second;
            else {
                json arr = json::array();
                for (const auto& [node, param] : p.targets) arr.push_back(node + "." + param);
                params[p.name] = arr;
            }
        }
        if (!params.empty()) gj["parameters"] = params;
        doc["group"] = gj;
    }
    return doc;
}

} // namespace

namespace {
// kage's own group library. Installed, it lies at a fixed place relative to libkage itself
// (P/share/kage/nodes beside P/lib), found from where this library was loaded so that a prefix
// can be moved; in the build tree, where no installed copy lies beside the library, the sources'.
std::string groupLibraryDir()
{
    Dl_info info{};
    if (*KAGE_INSTALLED_LIBRARY_DIR && dladdr(reinterpret_cast<void*>(&groupLibraryDir), &info) && info.dli_fname) {
        std::error_code ec;
        const fs::path installed = fs::path(info.dli_fname).parent_path() / KAGE_INSTALLED_LIBRARY_DIR;
        if (fs::is_directory(installed, ec)) return fs::weakly_canonical(installed, ec).string();
    }
    return KAGE_LIBRARY_DIR;
}
} // namespace

std::vector<std::string> LoadOptions::defaultSearchPath()
{
    std::vector<std::string> out;
    if (const char* env = std::getenv("KAGE_PATH")) {
        std::string s = env;
        size_t start = 0;
        while (start <= s.size()) {
            const size_t colon = s.find(':', start);
            const std::string part = s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
            if (!part.empty()) out.push_back(part);
            if (colon == std::string::npos) break;
            start = colon + 1;
        }
    }
    if (const std::string library = groupLibraryDir(); !library.empty()) out.push_back(library);
    return out;
}

Graph loadGraph(const std::string& path, const Registry& registry, const LoadOptions& options)
{
    Loader loader(registry, options);
    return loader.loadFile(path);
}

Graph parseGraph(const std::string& text, const std::string& path, const Registry& registry, const LoadOptions& options)
{
    Loader loader(registry, options);
    return loader.parse(text, path);
}

std::string saveGraph(const Graph& graph, const Registry& registry)
{
    return toJson(graph, registry).dump(2) + "\n";
}

void writeGraph(const Graph& graph, const Registry& registry, const std::string& path)
{
    const std::string text = saveGraph(graph, registry);
    TempFile tmp(path, "cannot write graph file");
    for (size_t done = 0; done < text.size();) {
        const ssize_t n = ::write(tmp.fd(), text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw Error(path + ": writing the graph failed: " + std::strerror(n < 0 ? errno : ENOSPC));
        done += size_t(n);
    }
    tmp.commit();
}

ParamValue parseParamValue(const std::string& text, const ParamSpec& spec, const std::string& where)
{
    json j;
    try {
        j = parseBounded(text);
    } catch (const Refusal& r) {
        throw Error(where + ": " + r.message);
    } catch (const json::exception&) {
        j = text;  // a bare word: a string, an enum choice or "auto" (or a number too large)
    }
    // A bare number for a string parameter is still the string the user typed.
    if ((spec.type == ParamType::String || spec.type == ParamType::Path || spec.type == ParamType::Enum) && !j.is_string())
        j = text;
    try {
        return paramFromJson(j, spec);
    } catch (const Error& e) {
        throw Error(where + ": " + e.what());
    }
}

std::string paramValueText(const ParamValue& value, const ParamSpec& spec)
{
    return paramToJson(value, spec).dump();
}

void applySet(Graph& graph, const Registry& registry, const std::string& assignment)
{
    const size_t eq = assignment.find('=');
    const std::string lhs = assignment.substr(0, eq);
    const size_t dot = lhs.rfind('.');
    if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 == lhs.size())
        throw Error("--set '" + assignment + "': expected NODE.PARAM=VALUE");
    const std::string node = lhs.substr(0, dot), param = lhs.substr(dot + 1);
    NodeDesc* n = graph.find(node);
    if (!n) {
        std::vector<std::string> names;
        for (const auto& [k, v] : graph.nodes) names.push_back(k);
        throw Error("--set " + lhs + ": no node '" + node + "'" + suggest(node, names));
    }
    const NodeType* type = n->group ? nullptr : registry.find(n->type);
    const ParamSpec* spec = findParamSpec(*n, type, param);
    if (!spec) {
        std::vector<std::string> names;
        if (n->group)
            for (const auto& p : n->group->params) names.push_back(p.name);
        else if (type)
            for (const auto& p : type->params()) names.push_back(p.name);
        throw Error("--set " + lhs + ": node '" + node + "' has no parameter '" + param + "'" + suggest(param, names));
    }
    n->params[param] = parseParamValue(assignment.substr(eq + 1), *spec, "--set " + lhs);
}

} // namespace kage
