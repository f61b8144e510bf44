#include "core/colour.h"

#include "core/error.h"
#include "core/files.h"
#include "core/parallel.h"

#include <OpenColorIO/OpenColorIO.h>

#include <cstdlib>
#include <map>
#include <mutex>
#include <sstream>
#include <tuple>

namespace OCIO = OCIO_NAMESPACE;

namespace kage::colour {

namespace {

// The built-in config: scene-linear Rec.709 as the reference, the sRGB piecewise curve for
// 8- and 16-bit display-referred files, and raw data.
constexpr const char* builtinConfig = R"(ocio_profile_version: 2
description: kage built-in config (scene-linear Rec.709, sRGB)
roles:
  default: linear
  scene_linear: linear
  data: raw
  color_picking: sRGB
  matte_paint: sRGB
  texture_paint: sRGB
file_rules:
  - !<Rule> {name: Default, colorspace: default}
displays:
  sRGB:
    - !<View> {name: Standard, colorspace: sRGB}
    - !<View> {name: Raw, colorspace: raw}
active_displays: [sRGB]
active_views: [Standard, Raw]
colorspaces:
  - !<ColorSpace>
    name: linear
    aliases: [scene-linear, lin_rec709, Linear]
    family: scene-linear
    encoding: scene-linear
    description: Scene-linear Rec.709 primaries, the working space.
  - !<ColorSpace>
    name: sRGB
    aliases: [srgb, sRGB - Texture, srgb_tx]
    family: display
    encoding: sdr-video
    description: The sRGB transfer curve on Rec.709 primaries.
    to_scene_reference: !<ExponentWithLinearTransform> {gamma: 2.4, offset: 0.055}
  - !<ColorSpace>
    name: raw
    aliases: [Raw]
    family: data
    isdata: true
    description: Data, never converted.
)";

struct State {
    std::mutex mutex;
    OCIO::ConstConfigRcPtr config;
    std::string name;
    // by source space, destination space and the source's bit depth (0 for float)
    std::map<std::tuple<std::string, std::string, int>, OCIO::ConstCPUProcessorRcPtr> processors;
};

State& state()
{
    static State s;
    return s;
}

OCIO::ConstConfigRcPtr loadBuiltin()
{
    std::istringstream in(builtinConfig);
    return OCIO::Config::CreateFromStream(in);
}

// With the mutex held.
void ensureConfig(State& s)
{
    if (s.config) return;
    const char* env = std::getenv("OCIO");
    if (env && *env) {
        checkInputFile(env, std::string("$OCIO: cannot load OpenColorIO config"));
        try {
            s.config = OCIO::Config::CreateFromFile(env);
            s.name = env;
            return;
        } catch (const OCIO::Exception& e) {
            throw Error(std::string("$OCIO: cannot load OpenColorIO config '") + env + "': " + e.what());
        }
    }
    s.config = loadBuiltin();
    s.name = "built-in";
}

} // namespace

void useConfig(const std::string& path)
{
    State& s = state();
    std::lock_guard lock(s.mutex);
    s.processors.clear();
    s.config.reset();
    if (path.empty()) {
        ensureConfig(s);
        return;
    }
    checkInputFile(path, "ocio_config: cannot load OpenColorIO config");
    try {
        s.config = OCIO::Config::CreateFromFile(path.c_str());
        s.name = path;
    } catch (const OCIO::Exception& e) {
        throw Error("ocio_config: cannot load OpenColorIO config '" + path + "': " + e.what());
    }
}

std::string configName()
{
    State& s = state();
    std::lock_guard lock(s.mutex);
    ensureConfig(s);
    return s.name;
}

std::string sceneLinear()
{
    State& s = state();
    std::lock_guard lock(s.mutex);
    ensureConfig(s);
    const OCIO::ConstColorSpaceRcPtr cs = s.config->getColorSpace(OCIO::ROLE_SCENE_LINEAR);
    return cs ? cs->getName() : "linear";
}

bool hasSpace(const std::string& name)
{
    State& s = state();
    std::lock_guard lock(s.mutex);
    ensureConfig(s);
    return s.config->getColorSpace(name.c_str()) != nullptr;
}

std::vector<std::string> spaceNames()
{
    State& s = state();
    std::lock_guard lock(s.mutex);
    ensureConfig(s);
    std::vector<std::string> names;
    for (int i = 0; i < s.config->getNumColorSpaces(); ++i) names.emplace_back(s.config->getColorSpaceNameByIndex(i));
    return names;
}

std::string configText()
{
    State& s = state();
    std::lock_guard lock(s.mutex);
    ensureConfig(s);
    std::ostringstream out;
    s.config->serialize(out);
    return out.str();
}

namespace {

// The CPU processor from one space to another for a source of `bits` unsigned integer bits (8 or
// 16) or float (0), with float out (isNoOp() when a float conversion does nothing). For an integer source
// OpenColorIO's default optimisation folds the per-channel part of the conversion into a table
// over the source's values (OPTIMIZATION_COMP_SEPARABLE_PREFIX), instead of a pow per value.
OCIO::ConstCPUProcessorRcPtr processor(const std::string& from, const std::string& to, int bits)
{
    State& s = state();
    std::lock_guard lock(s.mutex);
    ensureConfig(s);
    auto& slot = s.processors[{from, to, bits}];
    if (!slot) {
        for (const std::string& n : {from, to})
            if (!s.config->getColorSpace(n.c_str())) throw Error("unknown colour space '" + n + "' in OpenColorIO config " + s.name);
        const OCIO::BitDepth depth = bits == 8 ? OCIO::BIT_DEPTH_UINT8 : bits == 16 ? OCIO::BIT_DEPTH_UINT16 : OCIO::BIT_DEPTH_F32;
        try {
            slot = s.config->getProcessor(from.c_str(), to.c_str())->getOptimizedCPUProcessor(depth, OCIO::BIT_DEPTH_F32, OCIO::OPTIMIZATION_DEFAULT);
        } catch (const OCIO::Exception& e) {
            throw Error("no OpenColorIO conversion from '" + from + "' to '" + to + "': " + e.what());
        }
    }
    return slot;
}

// OpenColorIO applies a processor on the calling thread; a frame is cut into runs of pixels
// converted on every core. `apply(first, count)` converts one run.
template <class Apply>
void inRuns(size_t pixels, const Apply& apply)
{
    constexpr size_t run = 16384;
    parallelFor(0, int((pixels + run - 1) / run), [&](int i) {
        const size_t first = size_t(i) * run;
        apply(first, std::min(run, pixels - first));
    });
}

} // namespace

void convert(float* rgba, size_t pixels, const std::string& from, const std::string& to)
{
    if (pixels == 0 || from == to) return;
    const OCIO::ConstCPUProcessorRcPtr cpu = processor(from, to, 0);
    if (cpu->isNoOp()) return;
    inRuns(pixels, [&](size_t first, size_t count) {
        OCIO::PackedImageDesc desc(rgba + 4 * first, long(count), 1, 4);
        cpu->apply(desc);
    });
}

void convert(const void* src, int bits, int channels, float* dst, size_t pixels, const std::string& from, const std::string& to)
{
    if (pixels == 0) return;
    if (bits != 8 && bits != 16) throw Error("colour conversion from " + std::to_string(bits) + "-bit values is not supported");
    if (channels != 3 && channels != 4) throw Error("colour conversion of " + std::to_string(channels) + " channels is not supported");
    const OCIO::ConstCPUProcessorRcPtr cpu = processor(from, to, bits);
    const OCIO::BitDepth depth = bits == 8 ? OCIO::BIT_DEPTH_UINT8 : OCIO::BIT_DEPTH_UINT16;
    const ptrdiff_t valueBytes = bits / 8, pixelBytes = valueBytes * channels;
    inRuns(pixels, [&](size_t first, size_t count) {
        auto* in = const_cast<unsigned char*>(static_cast<const unsigned char*>(src)) + ptrdiff_t(first) * pixelBytes;
        OCIO::PackedImageDesc srcDesc(in, long(count), 1, channels, depth, valueBytes, pixelBytes, pixelBytes * ptrdiff_t(count));
        OCIO::PackedImageDesc dstDesc(dst + size_t(channels) * first, long(count), 1, channels);
        cpu->apply(srcDesc, dstDesc);
    });
}

} // namespace kage::colour
