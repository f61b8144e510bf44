#include "apps/kage-view/model/script.h"

#include "core/error.h"
#include "core/files.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace kage::view {

std::string ScriptAction::where() const { return file + ":" + std::to_string(line); }

namespace {

struct Verb {
    int minArgs, maxArgs;
    bool numeric;  // every argument is a number
    const char* usage;
};

const std::map<std::string, Verb>& verbs()
{
    static const std::map<std::string, Verb> v{
        {"select", {1, 1, false, "select NODE"}},
        {"view", {1, 1, false, "view NODE"}},
        {"frame", {1, 1, true, "frame N"}},
        {"set", {2, -1, false, "set NODE.PARAM VALUE"}},
        {"key", {1, 1, false, "key NODE.PARAM"}},
        {"unkey", {1, 1, false, "unkey NODE.PARAM"}},
        {"undo", {0, 0, false, "undo"}},
        {"redo", {0, 0, false, "redo"}},
        {"enter", {1, 1, false, "enter GROUPNODE"}},
        {"leave", {0, 0, false, "leave"}},
        {"drag", {2, 6, false, "drag light-handle X Y | ground-line ROW | shadow-tip U V | shift-handle U V | blur-regionN U V | "
                          "blur-regionN-radius U V | blur-regionN-point-K U V | blur-region-new U0 V0 U1 V1 | lattice-R-C U V | "
                          "boundary-width WIDTH [STEPS]"}},
        {"drag-link", {2, 3, false, "drag-link NODE[.OUTPUT] NODE.INPUT [STEPS]"}},
        {"mouse-drag", {4, 5, true, "mouse-drag X0 Y0 X1 Y1 [STEPS]"}},
        {"click", {2, 2, true, "click X Y"}},
        {"wait-render", {0, 0, false, "wait-render"}},
        {"wait", {1, 1, true, "wait FRAMES"}},
        {"save", {0, 1, false, "save [PATH]"}},
        {"screenshot", {1, 1, false, "screenshot PATH"}},
        {"proxy", {1, 1, true, "proxy 0|1|2|4"}},
        {"click-node", {1, 1, false, "click-node NODE"}},
        {"double-click-node", {1, 1, false, "double-click-node NODE"}},
        {"drag-node", {3, 4, false, "drag-node NODE DX DY [STEPS]"}},
        {"expect-centered", {1, 1, false, "expect-centered NODE"}},
        {"press", {1, 1, false, "press [ctrl+][shift+][alt+]KEY (a-z, 0-9, tab, enter, escape, delete, backspace, space, f1-f12)"}},
        {"type", {1, 1, false, "type TEXT"}},
        {"close", {0, 0, false, "close"}},
        {"expect-dialog", {1, 1, false, "expect-dialog TITLE"}},
        {"press-button", {1, 1, false, "press-button LABEL"}},
    };
    return v;
}

// The shadow's controls a drag can take, with the coordinates each takes: the paper's four, and the
// shaping ones (a local blur ellipse's centre and radius corner, a lattice point, the boundary
// line's width).
const std::map<std::string, int>& dragTargets()
{
    static const std::map<std::string, int> t = [] {
        std::map<std::string, int> m{{"light-handle", 2}, {"ground-line", 1}, {"shadow-tip", 2}, {"shift-handle", 2}, {"boundary-width", 1},
                                     {"blur-region-new", 4}};
        for (int n = 1; n <= 4; ++n) {
            m["blur-region" + std::to_string(n)] = 2;
            m["blur-region" + std::to_string(n) + "-radius"] = 2;
            for (int k = 0; k < 16; ++k) m["blur-region" + std::to_string(n) + "-point-" + std::to_string(k)] = 2;
        }
        for (int r = 0; r < 6; ++r)
            for (int c = 0; c < 6; ++c) m["lattice-" + std::to_string(r) + "-" + std::to_string(c)] = 2;
        return m;
    }();
    return t;
}

bool toNumber(const std::string& s, double& out)
{
    std::istringstream is(s);
    is >> out;
    return is && is.peek() == EOF && std::isfinite(out);
}

} // namespace

std::vector<ScriptAction> parseScript(const std::string& text, const std::string& file)
{
    std::vector<ScriptAction> out;
    std::istringstream in(text);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        // `set` values may hold '#' inside quotes ("frames/walk.####.png"); a comment starts
        // only at a '#' that begins the line or follows a space outside quotes.
        std::string body;
        bool quoted = false;
        for (size_t i = 0; i < line.size(); ++i) {
            const char c = line[i];
            if (c == '"') quoted = !quoted;
            if (c == '#' && !quoted && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) break;
            body += c;
        }
        std::istringstream words(body);
        ScriptAction a;
        a.file = file;
        a.line = n;
        if (!(words >> a.verb)) continue;
        std::string w;
        if (a.verb == "type" || a.verb == "expect-dialog" || a.verb == "press-button") {
            // The rest of the line, spaces and all.
            std::string rest;
            std::getline(words, rest);
            const size_t b = rest.find_first_not_of(" \t"), e = rest.find_last_not_of(" \t\r");
            if (b != std::string::npos) a.args.push_back(rest.substr(b, e - b + 1));
        } else if (a.verb == "set") {
            // NODE.PARAM, then the rest of the line is the value as text.
            if (words >> w) a.args.push_back(w);
            std::string rest;
            std::getline(words, rest);
            const size_t b = rest.find_first_not_of(" \t"), e = rest.find_last_not_of(" \t\r");
            if (b != std::string::npos) a.args.push_back(rest.substr(b, e - b + 1));
        } else {
            while (words >> w) a.args.push_back(w);
        }
        const auto it = verbs().find(a.verb);
        if (it == verbs().end()) {
            std::string known;
            for (const auto& [k, v] : verbs()) known += (known.empty() ? "" : ", ") + k;
            throw Error(a.where() + ": unknown action '" + a.verb + "' (known: " + known + ")");
        }
        const Verb& v = it->second;
        const int count = int(a.args.size());
        if (count < v.minArgs || (v.maxArgs >= 0 && count > v.maxArgs))
            throw Error(a.where() + ": '" + a.verb + "' takes: " + v.usage);
        size_t firstNumber = v.numeric ? 0 : a.args.size();
        if (a.verb == "drag") {
            const auto t = dragTargets().find(a.args[0]);
            if (t == dragTargets().end())
                throw Error(a.where() + ": drag: unknown control '" + a.args[0] +
                            "' (light-handle, ground-line, shadow-tip, shift-handle, blur-region1..4[-radius|-point-K], lattice-R-C, boundary-width)");
            if (count - 1 != t->second && count - 1 != t->second + 1)
                throw Error(a.where() + ": drag " + a.args[0] + " takes " + std::to_string(t->second) + " coordinates and optionally STEPS");
            firstNumber = 1;
        }
        if (a.verb == "drag-node") firstNumber = 1;
        if (a.verb == "drag-link") {
            if (a.args[1].find('.') == std::string::npos) throw Error(a.where() + ": drag-link: '" + a.args[1] + "' is NODE.INPUT");
            firstNumber = 2;
        }
        for (size_t i = firstNumber; i < a.args.size(); ++i) {
            double d;
            if (!toNumber(a.args[i], d)) throw Error(a.where() + ": '" + a.verb + "': '" + a.args[i] + "' is not a number");
            a.numbers.push_back(d);
        }
        if (a.verb == "proxy" && a.numbers[0] != 0 && a.numbers[0] != 1 && a.numbers[0] != 2 && a.numbers[0] != 4)
            throw Error(a.where() + ": proxy: 0 (auto), 1, 2 or 4, not " + a.args[0]);
        if (a.verb == "press") {
            const KeyChord k = parseKeyChord(a.args[0]);
            if (k.key.empty()) throw Error(a.where() + ": press: '" + a.args[0] + "' is not a key (" + verbs().at("press").usage + ")");
        }
        if (a.verb == "wait" && a.numbers[0] < 0) throw Error(a.where() + ": wait: a number of frames, not " + a.args[0]);
        if ((a.verb == "select" || a.verb == "view" || a.verb == "enter") && a.args[0].find('.') != std::string::npos)
            throw Error(a.where() + ": " + a.verb + ": '" + a.args[0] + "' is a node name, not NODE.PARAM");
        if ((a.verb == "set" || a.verb == "key" || a.verb == "unkey") && a.args[0].find('.') == std::string::npos)
            throw Error(a.where() + ": " + a.verb + ": '" + a.args[0] + "' is NODE.PARAM");
        out.push_back(std::move(a));
    }
    return out;
}

KeyChord parseKeyChord(const std::string& text)
{
    static const std::set<std::string> named{"tab", "enter", "escape", "delete", "backspace", "space", "f1", "f2", "f3", "f4",
                                             "f5", "f6", "f7", "f8", "f9", "f10", "f11", "f12"};
    KeyChord k;
    std::string rest = text;
    for (;;) {
        const size_t plus = rest.find('+');
        if (plus == std::string::npos || plus + 1 == rest.size()) break;
        const std::string mod = rest.substr(0, plus);
        if (mod == "ctrl") k.ctrl = true;
        else if (mod == "shift") k.shift = true;
        else if (mod == "alt") k.alt = true;
        else return {};
        rest = rest.substr(plus + 1);
    }
    const bool single = rest.size() == 1 && ((rest[0] >= 'a' && rest[0] <= 'z') || (rest[0] >= '0' && rest[0] <= '9'));
    if (single || named.count(rest)) k.key = rest;
    return k;
}

std::vector<ScriptAction> loadScript(const std::string& path)
{
    checkInputFile(path, "cannot open script");  // a FIFO would block the viewer
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open script");
    std::ostringstream os;
    os << in.rdbuf();
    return parseScript(os.str(), path);
}

} // namespace kage::view
