#pragma once
// Image files in and out, through OpenImageIO, with colour converted by OpenColorIO at the edge.
// Reading gives the engine's working form (scene-linear, premultiplied float RGBA, cropped to its
// non-zero data window); writing converts back to the file's colour space and alpha convention
// and replaces the file atomically, so an interrupted render never leaves a truncated frame.
#include "core/image.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace kage {

// Files over this many pixels are refused before any pixel is read: a corrupt or hostile header
// must not make the reader allocate gigabytes. 2^28 is 16384 x 16384.
inline constexpr long long maxImagePixels = 1ll << 28;

struct ReadInfo {
    std::string colourSpace;  // the space the file was read from
    bool unassociated = false;
    // The whole data window was decoded: the image is right everywhere, not only over the region
    // asked for (a region covering the data window, or a format that is always decoded whole).
    bool whole = true;
};

// What to read of a file.
struct ReadRequest {
    std::string colourSpace = "auto";
    // A part or layer by name ("" the plain RGBA of the first part, as a single-layer file has):
    // an OpenEXR part ("character" of kage's layers.exr), the channels <layer>.R, .G, .B, .A of a
    // multi-layer OpenEXR (Blender's and Nuke's; <layer>.<view> for a view other than the default
    // one), or a subimage by its name (a PSD layer, a TIFF page's PageName). A missing layer is an
    // error that lists the layers the file has, with their channels.
    std::string layer;
    // The part of the frame wanted, in its pixels; nothing: all of it. Scanline and tiled OpenEXR
    // and TIFF decode only the scanline blocks, strips or tiles covering it (the image then holds
    // that part only, and is zero elsewhere: ReadInfo::whole false); other formats decode whole.
    std::optional<Box2i> region;
    // A proxy: the image `proxy` times smaller (1 to 64), exactly as downsample() makes it, but
    // made band by band as the file decodes, so that memory holds the smaller image and one band
    // of about 4 MB of the file's rows, never the full resolution. `region` stays in the file's
    // full-resolution pixels.
    int proxy = 1;
};

// `colourSpace` "auto": the file's own tag when the config knows it, else scene-linear for float
// files and sRGB for integer ones (8-bit PNG, say). Throws kage::Error naming the file.
// Hardened against malformed files: PNG, TIFF, OpenEXR and JPEG are recognised by their first
// bytes and any other file is decoded only by the plugin its extension names; volume and deep
// images, more than maxImagePixels, a header claiming 50000 times more pixel bytes than the file
// has (in its image, in a tile, or in a TIFF strip running past the image), or a data window far
// outside the frame are refused before any pixel is read; pixels are read, converted (and at a
// proxy box-filtered) a band of rows at a time, so a truncated file fails before the whole
// claimed image is allocated and memory holds the result and one band; non-finite pixel values
// are read as 0.
Image readImage(const std::string& path, const std::string& colourSpace = "auto", ReadInfo* info = nullptr);
Image readImage(const std::string& path, const ReadRequest& request, ReadInfo* info = nullptr);

// What readImage has decoded in this process so far, for the tests that check a region's read
// decodes only the rows it needs: the rows of the scanline blocks, strips or tiles it asked its
// decoder for (a row of tiles counts each of its rows once), and their pixels.
struct ReadStats {
    long long rows = 0, pixels = 0;
};
ReadStats readStats();

// What a file's header declares, through every check readImage makes before it reads a pixel (so
// a FIFO, a folder or a malformed file gives readImage's error), with no pixel read: for a Read
// that needs only the frame. The data window is the file's, before readImage crops it; with a
// layer, the frame and data window of the part holding it.
struct ImageHeader {
    Box2i frame, dataWindow;
};
ImageHeader readImageHeader(const std::string& path, const std::string& layer = "");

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
// "layer.R", "layer.G", ... as Nuke writes them. The formats are PNG, JPEG, TIFF, OpenEXR and SGI;
// a data type or compression the format cannot hold is an error naming what it can. The file is
// written to a temporary file (core/files.h) and checked before it is renamed into place: every
// write of an encoder writing through kage's descriptor, else the whole file read back and
// compared with what was encoded. Throws kage::Error naming the file; on failure no file (neither
// partial nor temporary) is left at `path`.
void writeImage(const std::string& path, const std::vector<Layer>& layers, const WriteOptions& options = {});

// Staged writes, for a batch render that encodes later frames before an earlier frame's files are
// in place: while a thread holds a WriteStage::Scope, writeImage on that thread encodes and checks
// the file as always, but leaves it under its temporary name, kept by the stage, and commit()
// renames the stage's files into place in the order they were written. A stage destroyed before
// its commit removes them, so a frame never committed leaves nothing behind.
class TempFile;
class WriteStage {
public:
    WriteStage();
    ~WriteStage();
    WriteStage(const WriteStage&) = delete;
    WriteStage& operator=(const WriteStage&) = delete;

    // Throws kage::Error naming the file when a rename fails; the files not yet renamed are removed.
    void commit();
    size_t files() const { return files_.size(); }

    // While it lives, writeImage on this thread stages into `stage`. Scopes nest: the innermost
    // stage is the one written into.
    class Scope {
    public:
        explicit Scope(WriteStage& stage);
        ~Scope();
        Scope(const Scope&) = delete;
        Scope& operator=(const Scope&) = delete;

    private:
        WriteStage* outer_;
    };

private:
    friend void writeImage(const std::string&, const std::vector<Layer>&, const WriteOptions&);
    std::vector<std::unique_ptr<TempFile>> files_;
};

// Deletes the temporary files of the writes in progress. Async-signal-safe (it only calls
// unlink(2)): for a handler about to end the process on a second SIGINT, so that not even a
// temporary file is left behind.
void removeTemporaryImages() noexcept;

} // namespace kage
