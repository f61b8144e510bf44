#include "core/image_io.h"

#include "core/colour.h"
#include "core/error.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <unistd.h>

namespace kage {

namespace fs = std::filesystem;

namespace {

int channelIndex(const OIIO::ImageSpec& spec, std::initializer_list<const char*> names)
{
    for (int c = 0; c < spec.nchannels; ++c)
        for (const char* n : names)
            if (OIIO::Strutil::iequals(spec.channel_name(c), n)) return c;
    return -1;
}

void unpremultiply(float* rgba, size_t n)
{
    for (size_t i = 0; i < n; ++i, rgba += 4) {
        const float a = rgba[3];
        if (a > 0 && a != 1) {
            rgba[0] /= a;
            rgba[1] /= a;
            rgba[2] /= a;
        }
    }
}

void premultiply(float* rgba, size_t n)
{
    for (size_t i = 0; i < n; ++i, rgba += 4) {
        const float a = rgba[3];
        rgba[0] *= a;
        rgba[1] *= a;
        rgba[2] *= a;
    }
}

bool isFloat(const OIIO::TypeDesc& t) { return t.basetype == OIIO::TypeDesc::HALF || t.basetype == OIIO::TypeDesc::FLOAT || t.basetype == OIIO::TypeDesc::DOUBLE; }

} // namespace

Image readImage(const std::string& path, const std::string& colourSpace, ReadInfo* info)
{
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // read colour as stored, premultiply after converting
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        std::string err = OIIO::geterror();
        if (!fs::exists(path)) err = "no such file";
        throw Error(path + ": cannot read image: " + err);
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.full_width <= 0 || spec.full_height <= 0)
        throw Error(path + ": image has zero size");
    if ((long long)spec.width * spec.height > maxImagePixels || (long long)spec.full_width * spec.full_height > maxImagePixels)
        throw Error(path + ": image of " + std::to_string(spec.full_width) + " x " + std::to_string(spec.full_height) +
                    " pixels is larger than kage reads (" + std::to_string(maxImagePixels) + " pixels)");
    const int nc = spec.nchannels;
    if (nc <= 0) throw Error(path + ": image has no channels");
    std::vector<float> raw(size_t(spec.width) * spec.height * size_t(nc));
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, raw.data())) {
        throw Error(path + ": cannot read image: " + in->geterror());
    }
    const bool unassoc = spec.get_int_attribute("oiio:UnassociatedAlpha", 0) != 0;

    // Channels by name, else by count (grey, grey + alpha, RGB, RGBA).
    int r = channelIndex(spec, {"R", "red"}), g = channelIndex(spec, {"G", "green"}), b = channelIndex(spec, {"B", "blue"});
    int a = spec.alpha_channel >= 0 ? spec.alpha_channel : channelIndex(spec, {"A", "alpha"});
    if (r < 0 && g < 0 && b < 0) {
        r = 0;
        g = nc >= 3 ? 1 : 0;
        b = nc >= 3 ? 2 : 0;
        if (a < 0 && (nc == 2 || nc >= 4)) a = nc == 2 ? 1 : 3;
    }
    const Box2i frame{0, 0, spec.full_width, spec.full_height};
    const Box2i window{spec.x - spec.full_x, spec.y - spec.full_y, spec.x - spec.full_x + spec.width, spec.y - spec.full_y + spec.height};
    Image img(frame, window);
    const size_t n = size_t(spec.width) * spec.height;
    float* dst = img.data();
    for (size_t i = 0; i < n; ++i) {
        const float* s = raw.data() + i * size_t(nc);
        dst[4 * i + 0] = r >= 0 ? s[r] : 0;
        dst[4 * i + 1] = g >= 0 ? s[g] : 0;
        dst[4 * i + 2] = b >= 0 ? s[b] : 0;
        dst[4 * i + 3] = a >= 0 ? s[a] : 1;
    }

    std::string from = colourSpace;
    if (from.empty() || from == "auto") {
        const std::string tagged = spec.get_string_attribute("oiio:ColorSpace");
        if (!tagged.empty() && colour::hasSpace(tagged)) from = tagged;
        else from = isFloat(spec.format) ? colour::sceneLinear() : "sRGB";
        if (!colour::hasSpace(from)) from = colour::sceneLinear();
    } else if (!colour::hasSpace(from)) {
        throw Error(path + ": colour space '" + from + "' is not in the OpenColorIO config " + colour::configName());
    }
    const std::string to = colour::sceneLinear();
    if (from != to) {
        if (!unassoc) unpremultiply(dst, n);
        colour::convert(dst, n, from, to);
        premultiply(dst, n);
    } else if (unassoc) {
        premultiply(dst, n);
    }
    if (info) *info = {from, unassoc};
    // Keep only the part that can be non-zero, so work downstream follows the drawing.
    const Box2i bounds = img.nonZeroBounds();
    return bounds == img.dataWindow() ? img : img.windowed(bounds);
}

namespace {

OIIO::TypeDesc pickType(const std::string& dataType, const std::string& format)
{
    if (dataType == "uint8") return OIIO::TypeDesc::UINT8;
    if (dataType == "uint16") return OIIO::TypeDesc::UINT16;
    if (dataType == "half") return OIIO::TypeDesc::HALF;
    if (dataType == "float") return OIIO::TypeDesc::FLOAT;
    if (format == "openexr") return OIIO::TypeDesc::HALF;
    if (format == "tiff") return OIIO::TypeDesc::UINT16;
    return OIIO::TypeDesc::UINT8;
}

} // namespace

void writeImage(const std::string& path, const std::vector<Layer>& layers, const WriteOptions& options)
{
    if (layers.empty()) throw Error(path + ": nothing to write");
    const fs::path target(path);
    const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error(path + ": output folder '" + dir.string() + "' does not exist");
    // The temporary keeps the extension, so OpenImageIO picks the same format for it.
    const fs::path tmp = dir / ("." + target.stem().string() + ".kage-tmp-" + std::to_string(getpid()) + target.extension().string());

    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw Error(path + ": no image format for this file name: " + OIIO::geterror());
    const std::string format = out->format_name();
    if (layers.size() > 1 && !out->supports("multiimage"))
        throw Error(path + ": several layers need a multi-part format (OpenEXR, .exr)");

    const OIIO::TypeDesc type = pickType(options.dataType, format);
    const bool floatOut = type == OIIO::TypeDesc::HALF || type == OIIO::TypeDesc::FLOAT;
    std::string space = options.colourSpace;
    if (space.empty() || space == "auto") space = floatOut ? colour::sceneLinear() : "sRGB";
    if (!colour::hasSpace(space)) space = colour::sceneLinear();
    const bool display = space != colour::sceneLinear();

    const Box2i frame = layers[0].image->frame();
    std::vector<OIIO::ImageSpec> specs;
    std::vector<std::vector<float>> pixels;
    for (const Layer& layer : layers) {
        if (layer.image->frame() != frame) throw Error(path + ": layer '" + layer.name + "' has a different frame size");
        OIIO::ImageSpec spec(frame.width(), frame.height(), 4, type);
        const std::string prefix = layer.name.empty() ? "" : layer.name + ".";
        spec.channelnames = {prefix + "R", prefix + "G", prefix + "B", prefix + "A"};
        spec.alpha_channel = 3;
        if (!layer.name.empty()) spec.attribute("name", layer.name);
        spec.attribute("oiio:ColorSpace", space);
        if (format == "openexr") spec.attribute("compression", options.compression == "auto" ? "zip" : options.compression);
        else if (options.compression != "auto") spec.attribute("compression", options.compression);
        if (format == "png") spec.attribute("png:compressionLevel", options.pngLevel);
        if (display) spec.attribute("oiio:UnassociatedAlpha", 1);
        if (options.threads > 0) spec.attribute("oiio:threads", options.threads);
        specs.push_back(spec);

        Image full = layer.image->windowed(frame);
        std::vector<float> buf(full.data(), full.data() + full.rowFloats() * size_t(frame.height()));
        if (display) {
            const size_t n = buf.size() / 4;
            unpremultiply(buf.data(), n);
            colour::convert(buf.data(), n, colour::sceneLinear(), space);
        }
        pixels.push_back(std::move(buf));
    }

    const auto fail = [&](const std::string& why) {
        out.reset();
        fs::remove(tmp, ec);
        throw Error(path + ": cannot write image: " + why);
    };
    bool ok = specs.size() > 1 ? out->open(tmp.string(), int(specs.size()), specs.data()) : out->open(tmp.string(), specs[0]);
    if (!ok) fail(out->geterror());
    for (size_t i = 0; i < specs.size(); ++i) {
        if (i > 0 && !out->open(tmp.string(), specs[i], OIIO::ImageOutput::AppendSubimage)) fail(out->geterror());
        if (!out->write_image(OIIO::TypeDesc::FLOAT, pixels[i].data())) fail(out->geterror());
    }
    if (!out->close()) fail(out->geterror());
    out.reset();
    fs::rename(tmp, target, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error(path + ": cannot move the finished image into place: " + ec.message());
    }
}

} // namespace kage
