#include "graph/frames.h"

#include "core/error.h"

#include <charconv>
#include <cstdio>
#include <regex>

namespace kage {

namespace {

bool parseInt(const std::string& s, int& out)
{
    if (s.empty()) return false;
    const char* end = s.data() + s.size();
    auto [p, ec] = std::from_chars(s.data(), end, out);
    return ec == std::errc() && p == end;
}

// The longest frame list a render takes: guards against "1-2000000000" eating all memory.
constexpr size_t maxFrames = 1000000;

} // namespace

std::vector<int> parseFrames(const std::string& text)
{
    std::vector<int> out;
    if (text.empty()) throw Error("frame list is empty");
    size_t start = 0;
    while (start <= text.size()) {
        const size_t comma = text.find(',', start);
        const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const auto bad = [&](const std::string& why) {
            throw Error("frame list '" + text + "': '" + part + "' " + why);
        };
        if (part.empty()) bad("is empty");
        // A leading '-' is a negative first frame, so look for the range dash after it.
        const size_t dash = part.find('-', 1);
        if (dash == std::string::npos) {
            int f;
            if (!parseInt(part, f)) bad("is not a frame number or a range like 1-10 or 1-100x2");
            out.push_back(f);
        } else {
            const std::string a = part.substr(0, dash);
            std::string b = part.substr(dash + 1);
            int step = 1;
            std::string stepText;
            if (const size_t x = b.find('x'); x != std::string::npos) {
                stepText = b.substr(x + 1);
                b = b.substr(0, x);
            }
            int first, last;
            if (!parseInt(a, first) || !parseInt(b, last)) bad("is not a range like 1-10 or 1-100x2");
            if (!stepText.empty() || b.size() + a.size() + 1 < part.size())
                if (!parseInt(stepText, step) || step <= 0) bad("needs a positive whole step after 'x'");
            const long long count = (std::llabs((long long)last - first)) / step + 1;
            if (out.size() + size_t(count) > maxFrames) bad("has more than a million frames");
            if (first <= last)
                for (long long f = first; f <= last; f += step) out.push_back(int(f));
            else
                for (long long f = first; f >= last; f -= step) out.push_back(int(f));
        }
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

namespace {
const std::regex& patternRegex()
{
    static const std::regex re(R"(#+|@+|%0?(\d*)d)");
    return re;
}
} // namespace

bool hasFramePattern(const std::string& path) { return std::regex_search(path, patternRegex()); }

std::string expandFramePattern(const std::string& path, int frame)
{
    std::string out;
    auto begin = std::sregex_iterator(path.begin(), path.end(), patternRegex());
    size_t last = 0;
    for (auto it = begin; it != std::sregex_iterator(); ++it) {
        const std::smatch& m = *it;
        out += path.substr(last, size_t(m.position()) - last);
        int width = 1;
        const std::string tok = m.str();
        if (tok[0] == '#' || tok[0] == '@') width = int(tok.size());
        else if (m[1].length() > 0) width = std::stoi(m[1].str());
        char buf[32];
        std::snprintf(buf, sizeof buf, "%0*d", width, frame);
        out += buf;
        last = size_t(m.position() + m.length());
    }
    return out + path.substr(last);
}

} // namespace kage
