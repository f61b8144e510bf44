#include "graph/frames.h"

#include "core/error.h"
#include "graph/limits.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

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
constexpr size_t maxFrames = limits::frameCount;

std::string countText(size_t n) { return n == 1000000 ? "a million" : std::to_string(n); }

} // namespace

bool isFrameNumber(double frame) { return std::abs(frame) <= limits::frameNumber; }

std::string frameLimitText()
{
    return "frames run from " + std::to_string(-limits::frameNumber) + " to " + std::to_string(limits::frameNumber);
}

int checkedFrame(double frame, const std::string& what)
{
    const double whole = std::round(frame);
    if (!isFrameNumber(whole)) throw Error(what + " " + frameText(frame) + ", is beyond the frames kage renders (" + frameLimitText() + ")");
    return int(whole);
}

std::string frameText(double frame)
{
    if (!std::isfinite(frame)) return std::isnan(frame) ? "nan" : frame > 0 ? "inf" : "-inf";
    char buf[64];
    // Whole frames as integers (any size a double holds exactly), fractions with the digits a
    // double has, trailing zeros dropped.
    if (frame == std::floor(frame) && std::abs(frame) < 1e15) std::snprintf(buf, sizeof buf, "%.0f", frame);
    else std::snprintf(buf, sizeof buf, "%.17g", frame);
    if (frame != std::floor(frame) && std::abs(frame) < 1e15) {
        // The shortest that reads back as the same double: 12.25, not 12.250000000000000.
        for (int digits = 1; digits <= 17; ++digits) {
            char shorter[64];
            std::snprintf(shorter, sizeof shorter, "%.*f", digits, frame);
            if (std::strtod(shorter, nullptr) == frame) return shorter;
        }
    }
    return buf;
}

std::vector<int> frameSpan(int first, int last, const std::string& what)
{
    if ((long long)last - first + 1 > (long long)maxFrames)
        throw Error(what + " " + std::to_string(first) + "-" + std::to_string(last) + " has more than " + countText(maxFrames) + " frames");
    std::vector<int> out;
    for (long long f = first; f <= last; ++f) out.push_back(int(f));
    return out;
}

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
            if (!isFrameNumber(f)) bad("is beyond the frames kage renders (" + frameLimitText() + ")");
            // Single frames count toward the cap too: a range just under it, then a few more.
            if (out.size() + 1 > maxFrames) bad("has more than a million frames");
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
            int first = 0, last = 0;
            if (!parseInt(a, first) || !parseInt(b, last)) bad("is not a range like 1-10 or 1-100x2");
            if (!stepText.empty() || b.size() + a.size() + 1 < part.size())
                if (!parseInt(stepText, step) || step <= 0) bad("needs a positive whole step after 'x'");
            const long long count = (std::llabs((long long)last - first)) / step + 1;
            if (out.size() + size_t(count) > maxFrames) bad("has more than a million frames");
            if (!isFrameNumber(first) || !isFrameNumber(last)) bad("is beyond the frames kage renders (" + frameLimitText() + ")");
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

// The widest frame number a pattern may ask for: "%040d" is a mistake, not a file name.
constexpr size_t maxPadding = 32;

// The next frame token at or after `from`: a run of '#', a run of '@', or %d, %4d, %04d. (A
// scanner rather than std::regex, whose recursion overflows the stack on long runs.)
struct Token {
    size_t pos = 0, length = 0, width = 1;
};

bool nextToken(const std::string& s, size_t from, Token& t)
{
    for (size_t i = from; i < s.size(); ++i) {
        const char c = s[i];
        if (c == '#' || c == '@') {
            size_t j = i;
            while (j < s.size() && s[j] == c) ++j;
            t = {i, j - i, j - i};
            return true;
        }
        if (c != '%') continue;
        size_t j = i + 1;
        if (j < s.size() && s[j] == '0') ++j;
        const size_t digits = j;
        while (j < s.size() && std::isdigit((unsigned char)s[j])) ++j;
        if (j >= s.size() || s[j] != 'd') continue;
        size_t width = 1;
        if (j > digits) {
            width = 0;
            for (size_t k = digits; k < j && width <= maxPadding; ++k) width = width * 10 + size_t(s[k] - '0');
        }
        t = {i, j + 1 - i, width};
        return true;
    }
    return false;
}

} // namespace

bool hasFramePattern(const std::string& path)
{
    Token t;
    return nextToken(path, 0, t);
}

std::string expandFramePattern(const std::string& path, int frame)
{
    std::string out;
    size_t last = 0;
    Token t;
    while (nextToken(path, last, t)) {
        if (t.width > maxPadding)
            throw Error("'" + path + "': the frame number token '" + path.substr(t.pos, std::min<size_t>(t.length, 40)) +
                        (t.length > 40 ? "..." : "") + "' pads to more than " + std::to_string(maxPadding) + " digits");
        out += path.substr(last, t.pos - last);
        char buf[48];
        std::snprintf(buf, sizeof buf, "%0*d", int(t.width), frame);
        out += buf;
        last = t.pos + t.length;
    }
    return out + path.substr(last);
}

} // namespace kage
