// Read: one image (a background plate) or an image sequence by pattern ("####", "%04d", "@"),
// converted to scene-linear premultiplied float with OpenColorIO. A frame missing from a sequence
// is an error, holds the nearest earlier frame, or is black, as the `missing` policy says.
// `layer` picks a part or layer of a layered file (core/image_layers.h). Only the region asked
// for is decoded where the format allows it (scanline and tiled OpenEXR, TIFF: the blocks, strips
// or tiles covering it); PNG and JPEG are decoded whole, and the whole image then serves every
// later region.
#include "core/error.h"
#include "core/image_io.h"
#include "graph/evaluator.h"
#include "graph/frames.h"
#include "graph/limits.h"
#include "graph/registry.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <set>

namespace kage {
namespace {

namespace fs = std::filesystem;

// The frame numbers present on disk for a pattern, rescanned when the folder changes. A file
// numbered beyond limits::frameNumber (a stray "walk.99999999999.png", more digits than an int
// holds) is no frame of the sequence: the first such is kept, for the error that names it.
struct Sequence {
    std::set<int> frames;
    std::string stray;
};

Sequence scanSequence(const std::string& pattern)
{
    struct Entry {
        fs::file_time_type stamp;
        Sequence sequence;
    };
    static std::mutex mutex;
    static std::map<std::string, Entry> scans;

    const fs::path p(pattern);
    const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::error_code ec;
    const auto stamp = fs::last_write_time(dir, ec);
    if (ec) return {};
    std::lock_guard lock(mutex);
    if (auto it = scans.find(pattern); it != scans.end() && it->second.stamp == stamp) return it->second.sequence;

    // The file name with its frame token turned into a digits group.
    const std::string name = p.filename().string();
    static const std::regex token(R"(#+|@+|%0?\d*d)");
    std::smatch m;
    Sequence found;
    if (std::regex_search(name, m, token)) {
        const auto quote = [](const std::string& s) { return std::regex_replace(s, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)"); };
        const std::regex re(quote(m.prefix().str()) + "(-?\\d+)" + quote(m.suffix().str()));
        for (const auto& e : fs::directory_iterator(dir, ec)) {
            std::smatch fm;
            const std::string f = e.path().filename().string();
            if (!std::regex_match(f, fm, re)) continue;
            const std::string digits = fm[1].str();
            long long n = 0;
            const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
            if (error == std::errc() && end == digits.data() + digits.size() && isFrameNumber(double(n))) found.frames.insert(int(n));
            else if (found.stray.empty() || f < found.stray) found.stray = f;
        }
    }
    scans[pattern] = {stamp, found};
    return found;
}

// A fingerprint of a file's bytes, remembered by path, size and modification time so that each
// version of a file is read for hashing once.
Hash fileFingerprint(const std::string& path)
{
    struct Entry {
        uintmax_t size;
        fs::file_time_type stamp;
        Hash hash;
    };
    static std::mutex mutex;
    static std::map<std::string, Entry> known;
    std::error_code ec;
    const uintmax_t size = fs::file_size(path, ec);
    if (ec) return Hasher().append("missing").append(path).finish();
    const auto stamp = fs::last_write_time(path, ec);
    {
        std::lock_guard lock(mutex);
        if (auto it = known.find(path); it != known.end() && it->second.size == size && it->second.stamp == stamp) return it->second.hash;
    }
    std::ifstream in(path, std::ios::binary);
    std::string bytes(size, '\0');
    in.read(bytes.data(), std::streamsize(size));
    const Hash h = in ? Hasher().append(std::string_view(bytes)).finish() : Hasher().append("unreadable").append(path).finish();
    std::lock_guard lock(mutex);
    known[path] = {size, stamp, h};
    return h;
}

struct Resolved {
    std::string path;     // the file to read
    bool black = false;   // a missing frame under the "black" policy: `path` gives the size
    std::string expected; // for a missing frame, the file that is missing
};

class Read final : public NodeType {
public:
    Read()
        : NodeType("Read", 1,
                   "Reads an image or an image sequence, into scene-linear premultiplied float: a part or layer of a layered file by name, "
                   "and only the region asked for from OpenEXR and TIFF (PNG and JPEG are decoded whole).")
    {
        addOutput({"out", imagePort, false, "the image at the frame"});
    }

    // The file's content, not its name: a drawing held over several frames (animation on twos)
    // is read, simplified and shadowed once, and a re-rendered plate is read again.
    void hash(const Context& ctx, int output, Hasher& h) const override
    {
        // Not the file name, frame offset or missing policy: they only choose which file it is.
        h.append(name()).append(version()).append(output).append(ctx.get(colorspace_)).append(ctx.get(layer_));
        const Resolved r = resolve(ctx);
        h.append(r.black);
        h.append(fileFingerprint(r.path));
    }

    Result compute(const Context& ctx, int) const override
    {
        const Resolved r = resolve(ctx);
        if (r.black) {
            // The held frame only gives the size, but it is a file like any other: opened through
            // every check a plain read makes, so a FIFO or a malformed file fails as clearly.
            Box2i frame;
            try {
                frame = readImageHeader(r.path, ctx.get(layer_)).frame;
            } catch (const Error& e) {
                ctx.fail(e.what());
            }
            return Result::image(Image(proxyFrame(ctx, frame), Box2i{})).validEverywhere();
        }
        try {
            // The region is in proxy pixels: the full-resolution pixels under it are read, and
            // box-filtered as a whole read would be.
            const int f = ctx.proxy();
            const Box2i& region = ctx.region();
            ReadRequest request;
            request.colourSpace = ctx.get(colorspace_);
            request.layer = ctx.get(layer_);
            const auto full = [f](int v) { return int(std::clamp<long long>((long long)v * f, -(1ll << 30), 1ll << 30)); };
            request.region = Box2i{full(region.x0), full(region.y0), full(region.x1), full(region.y1)};
            request.proxy = f;  // box-filtered as the file decodes: never held at full size
            ReadInfo info;
            Image img = readImage(r.path, request, &info);
            Result result = Result::image(std::move(img));
            // Right only over the region, unless the whole data window was decoded.
            return info.whole ? result.validEverywhere() : result;
        } catch (const Error& e) {
            ctx.fail(e.what());
        }
    }

    // The file's size from its header (a held frame's too), at the proxy's resolution.
    Box2i format(const Context& ctx) const override
    {
        const std::string path = resolve(ctx).path;  // its errors name the node already
        try {
            return proxyFrame(ctx, readImageHeader(path, ctx.get(layer_)).frame);
        } catch (const Error& e) {
            ctx.fail(e.what());
        }
    }

    // The file read, and for a missing frame held (or black) the file that would be read once
    // it is there: a render in which another frame writes it must wait for that frame.
    std::vector<std::string> inputFiles(const Context& ctx) const override
    {
        Resolved r = resolve(ctx);
        std::vector<std::string> files{std::move(r.path)};
        if (!r.expected.empty()) files.push_back(std::move(r.expected));
        return files;
    }

    std::optional<FrameRange> frameRange(const Context& ctx) const override
    {
        const std::string pattern = filePattern(ctx);
        if (!hasFramePattern(pattern)) return std::nullopt;
        const Sequence sequence = scanSequence(pattern);
        const std::string folder = fs::path(pattern).parent_path().string();
        if (!sequence.stray.empty())
            ctx.fail("the sequence's folder " + folder + " holds " + sequence.stray + ", numbered beyond the frames kage renders (" + frameLimitText() +
                     "): move it out, or give --frames");
        const std::set<int>& frames = sequence.frames;
        if (frames.empty()) return std::nullopt;
        // The shot a sequence makes is its first to its last frame: one file far from the rest
        // would make it millions of frames long.
        const int first = *frames.begin(), last = *frames.rbegin();
        if ((long long)last - first + 1 > (long long)limits::frameCount) {
            const auto near = [&](int f) { return fs::path(expandFramePattern(pattern, f)).filename().string(); };
            ctx.fail("the sequence runs from " + near(first) + " to " + near(last) + ", more than " + std::to_string(limits::frameCount) +
                     " frames: is one of them a stray file? Move it out, or give --frames");
        }
        const int offset = ctx.get(frameOffset_);
        return FrameRange{ctx.frameNumber(double(first) - offset, "the sequence's first frame less frame_offset,"),
                          ctx.frameNumber(double(last) - offset, "the sequence's last frame less frame_offset,")};
    }

private:
    // A frame as downsample() makes it.
    static Box2i proxyFrame(const Context& ctx, const Box2i& frame)
    {
        const int f = ctx.proxy();
        return {0, 0, (frame.width() + f - 1) / f, (frame.height() + f - 1) / f};
    }

    // In the order of the missing parameter's choices.
    enum class Missing { Error, Hold, Black };

    const Param<std::string> file_ = add(
        stringParam("file", "", "image file, or a sequence: frames/walk.####.png, walk.%04d.png, walk.@@@@.png; relative to the graph file", ParamType::Path));
    const Param<std::string> colorspace_ =
        add(stringParam("colorspace", "auto", "OpenColorIO colour space of the file; auto: its tag, else sRGB for 8/16-bit and scene-linear for float"));
    const Param<std::string> layer_ = add(stringParam(
        "layer", "",
        "a part or layer of a layered file by name: an OpenEXR part (character), the channels diffuse.R, diffuse.G, ... of a layer (diffuse; "
        "diffuse.right for its view right where that is not the default view), a PSD layer, a TIFF page; empty: the plain RGBA"));
    const Param<int> frameOffset_ = add(intParam("frame_offset", 0, -1000000, 1000000, "added to the shot frame to give the file's frame number"));
    const Param<Missing> missing_ = add(enumParam("missing", {"error", "hold", "black"}, Missing::Error,
                                                  "a frame missing from the sequence: an error, the nearest earlier frame held, or black"));

    std::string filePattern(const Context& ctx) const
    {
        const std::string file = ctx.get(file_);
        if (file.empty()) ctx.fail("parameter 'file' is empty");
        const fs::path p(file);
        return p.is_absolute() ? file : (fs::path(ctx.node().directory) / p).string();
    }

    Resolved resolve(const Context& ctx) const
    {
        const std::string pattern = filePattern(ctx);
        if (!hasFramePattern(pattern)) return {pattern, false, {}};
        const int fileFrame = ctx.frameNumber(std::round(ctx.frame()) + ctx.get(frameOffset_), "the file's frame (the frame plus frame_offset),");
        const std::string path = expandFramePattern(pattern, fileFrame);
        std::error_code ec;
        if (fs::exists(path, ec)) return {path, false, {}};
        const Missing policy = ctx.get(missing_);
        const std::set<int> frames = scanSequence(pattern).frames;
        if (policy == Missing::Error || frames.empty())
            ctx.fail("missing frame " + std::to_string(fileFrame) + ": " + path + " does not exist" +
                     (frames.empty() ? "" : " (the sequence has " + std::to_string(*frames.begin()) + "-" + std::to_string(*frames.rbegin()) + "; set missing to hold or black to render past gaps)"));
        // Hold: the nearest earlier frame, or the first one when the gap is before the sequence.
        auto it = frames.upper_bound(fileFrame);
        const int held = it == frames.begin() ? *frames.begin() : *std::prev(it);
        return {expandFramePattern(pattern, held), policy == Missing::Black, path};
    }
};

} // namespace

void registerRead(Registry& r) { r.add(std::make_unique<Read>()); }

} // namespace kage
