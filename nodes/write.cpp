// Write: the frame to a file through OpenImageIO, PNG, JPEG, TIFF, OpenEXR or SGI, converted
// back to the file's colour space, written atomically. Up to 16 inputs with layer names make one
// multi-part OpenEXR (the paper's character, shadow and preview in one file), a part per layer.
#include "core/error.h"
#include "core/image_io.h"
#include "graph/evaluator.h"
#include "graph/frames.h"
#include "graph/registry.h"

#include <cmath>
#include <sstream>

namespace kage {
namespace {

// Layer k's input: "in", then "in2", "in3", ..., the names graph files have used since Write had
// four.
constexpr int maxLayers = 16;
std::string layerInput(int k) { return k == 0 ? "in" : "in" + std::to_string(k + 1); }

std::vector<std::string> splitNames(const std::string& s)
{
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

class Write final : public NodeType {
    const Param<std::string> file_ =
        add(stringParam("file", "", "output file, with the frame as ####, @@@@ or %04d (needed over more than one frame); relative to --output-dir; its extension picks the format: .png, .jpg, .tif, .exr or .sgi", ParamType::Path));
    const Param<std::string> layers_ =
        add(stringParam("layers", "", "layer names for in, in2, ... in16 joined by commas (\"character,shadow,preview\"), at most 16; empty: plain RGBA of in"));
    const Param<std::string> colorspace_ =
        add(stringParam("colorspace", "auto", "OpenColorIO colour space of the file; auto: sRGB for integer data, scene-linear for float"));
    // Passed to image_io by name (WriteOptions::dataType), so read as the choice's name.
    const Param<std::string> dataType_ =
        add(enumParam("data_type", {"auto", "uint8", "uint16", "half", "float"}, "auto", "pixel type; auto: half for EXR, uint16 for TIFF, uint8 otherwise. PNG and SGI hold uint8 or uint16, JPEG uint8, TIFF uint8, uint16 or float, EXR half or float: anything else is an error"));
    const Param<std::string> compression_ = add(stringParam("compression", "auto", "EXR: zip (auto), none, rle, zips, piz, pxr24, b44, b44a, dwaa or dwab; TIFF: zip (auto), none, lzw or packbits; PNG, JPEG and SGI: auto only"));
    const Param<int> pngLevel_ = add(intParam("png_level", 3, 0, 9, "zlib level for PNG: 1 is fastest, 9 smallest"));

public:
    Write() : NodeType("Write", 1, "Writes each rendered frame to a file, atomically; up to 16 named layers make one multi-part EXR.")
    {
        addInput({layerInput(0), imagePort, false, "the image (the first layer)"});
        for (int k = 1; k < maxLayers; ++k) addInput({layerInput(k), imagePort, true, "layer " + std::to_string(k + 1)});
    }

    bool isOutput() const override { return true; }

    std::string path(const Context& ctx) const
    {
        const std::string file = ctx.get(file_);
        if (file.empty()) ctx.fail("parameter 'file' is empty");
        return ctx.outputPath(expandFramePattern(file, ctx.frameNumber(ctx.frame(), "the output file's frame,")));
    }
    Result compute(const Context& ctx, int) const override { ctx.fail("a Write node has no output to compute"); }

    std::vector<std::string> outputFiles(const Context& ctx) const override { return {path(ctx)}; }

    // Pulls the layers here; encoding and writing, most of a batch render's time, are returned to
    // run on another thread while the render evaluates the next frame.
    std::function<void()> prepare(const Context& ctx) const override
    {
        const std::string path = this->path(ctx);
        const std::vector<std::string> names = splitNames(ctx.get(layers_));
        int connected = 0;
        for (int i = 0; i < maxLayers; ++i) connected += ctx.connected(i) ? 1 : 0;
        if (names.empty() && connected > 1)
            ctx.fail("parameter 'layers' must name the " + std::to_string(connected) + " connected inputs (\"character,shadow,preview\")");
        if (int(names.size()) > maxLayers)
            ctx.fail("parameter 'layers' names " + std::to_string(names.size()) + " layers; a Write writes at most " + std::to_string(maxLayers));
        if (!names.empty() && int(names.size()) != connected)
            ctx.fail("parameter 'layers' names " + std::to_string(names.size()) + " layers but " + std::to_string(connected) + " inputs are connected");
        std::vector<ImagePtr> images;
        std::vector<Layer> layers;
        for (int i = 0; i < maxLayers; ++i) {
            if (!ctx.connected(i)) continue;
            images.push_back(ctx.wholeInputImage(i, ctx.frame()));
            layers.push_back({names.empty() ? "" : names[layers.size()], images.back().get()});
        }
        WriteOptions options;
        options.colourSpace = ctx.get(colorspace_);
        options.dataType = ctx.get(dataType_);
        options.compression = ctx.get(compression_);
        options.pngLevel = ctx.get(pngLevel_);
        return [path, images = std::move(images), layers = std::move(layers), options, where = ctx.where()] {
            try {
                writeImage(path, layers, options);
            } catch (const Error& e) {
                throw Error(where + ": " + e.what());
            }
        };
    }
};

} // namespace

void registerWrite(Registry& r) { r.add(std::make_unique<Write>()); }

} // namespace kage
