#pragma once
// Image files in and out, through OpenImageIO, with colour converted by OpenColorIO at the edge.
// Reading gives the engine's working form (scene-linear, premultiplied float RGBA, cropped to its
// non-zero data window); writing converts back to the file's colour space and alpha convention
// and replaces the file atomically, so an interrupted render never leaves a truncated frame.
#include "core/image.h"

#include <string>
#include <vector>

namespace kage {

// Files over this many pixels are refused before any pixel is read: a corrupt or hostile header
// must not make the reader allocate gigabytes. 2^28 is 16384 x 16384.
inline constexpr long long maxImagePixels = 1ll << 28;

struct ReadInfo {
    std::string colourSpace;  // the space the file was read from
    bool unassociated = false;
};

// `colourSpace` "auto": the file's own tag when the config knows it, else scene-linear for float
// files and sRGB for integer ones (8-bit PNG, say). Throws kage::Error naming the file.
Image readImage(const std::string& path, const std::string& colourSpace = "auto", ReadInfo* info = nullptr);

struct Layer {
    std::string name;  // "" for a plain RGBA file
    const Image* image = nullptr;
};

struct WriteOptions {
    std::string colourSpace = "auto";  // "auto": sRGB for integer formats, scene-linear for float
    std::string dataType = "auto";     // "auto", "uint8", "uint16", "half", "float"
    std::string compression = "auto"; // "auto": zip for EXR, the format's default elsewhere
    int pngLevel = 3;                  // zlib level for PNG (see README: speed versus size)
    int threads = 0;                   // OpenEXR's own threads; 0 lets OpenImageIO choose
};

// Writes the layers: several layers go to one multi-part OpenEXR, a part per layer, channels named
// "layer.R", "layer.G", ... as Nuke writes them. Throws kage::Error naming the file; on failure no
// file (neither partial nor temporary) is left at `path`.
void writeImage(const std::string& path, const std::vector<Layer>& layers, const WriteOptions& options = {});

} // namespace kage
