// libFuzzer target: frame lists ("1-10", "1-100x2", "10-1", lists joined by commas) and
// frame-numbered paths ("####", "@@", "%04d"). A list that parses has at most a million frames;
// expanding a pattern gives the path back when it has no token, and fails only with a
// kage::Error.
#include "core/error.h"
#include "graph/frames.h"

#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const std::vector<int> frames = kage::parseFrames(text);
        if (frames.empty() || frames.size() > 1000000) {
            std::fprintf(stderr, "parseFrames gave %zu frames\n", frames.size());
            std::abort();
        }
    } catch (const kage::Error&) {
    }
    if (kage::hasFramePattern(text)) {
        try {
            for (int f : {0, 1, -7, 2147483647, -2147483647 - 1}) (void)kage::expandFramePattern(text, f);
        } catch (const kage::Error&) {
            // A token padding to more than 32 digits.
        }
    } else if (kage::expandFramePattern(text, 7) != text) {
        std::fprintf(stderr, "a path without a frame token changed on expansion\n");
        std::abort();
    }
    return 0;
}
