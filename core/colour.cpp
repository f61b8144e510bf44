#include "core/colour.h"

#include "core/error.h"

#include <OpenColorIO/OpenColorIO.h>

#include <cstdlib>
#include <map>
#include <mutex>
#include <sstream>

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
    std::map<std::pair<std::string, std::string>, OCIO::ConstCPUProcessorRcPtr> processors;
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

void convert(float* rgba, size_t pixels, const std::string& from, const std::string& to)
{
    if (pixels == 0 || from == to) return;
    OCIO::ConstCPUProcessorRcPtr cpu;
    {
        State& s = state();
        std::lock_guard lock(s.mutex);
        ensureConfig(s);
        auto& slot = s.processors[{from, to}];
        if (!slot) {
            for (const std::string& n : {from, to})
                if (!s.config->getColorSpace(n.c_str()))
                    throw Error("unknown colour space '" + n + "' in OpenColorIO config " + s.name);
            try {
                slot = s.config->getProcessor(from.c_str(), to.c_str())->getDefaultCPUProcessor();
            } catch (const OCIO::Exception& e) {
                throw Error("no OpenColorIO conversion from '" + from + "' to '" + to + "': " + e.what());
            }
        }
        cpu = slot;
    }
    if (cpu->isNoOp()) return;
    OCIO::PackedImageDesc desc(rgba, long(pixels), 1, 4);
    cpu->apply(desc);
}

} // namespace kage::colour
