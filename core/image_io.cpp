#include "core/image_io.h"

#include "core/colour.h"
#include "core/error.h"
#include "core/files.h"
#include "core/image_layers.h"
#include "core/parallel.h"

#include <OpenImageIO/imageio.h>

#include <OpenImageIO/filesystem.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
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

namespace {

// How many bytes of pixels one byte of an image file may hold, at most (see readImage).
constexpr double maxCompression = 50000;

// The decoders kage trusts with a file, by its first bytes: PNG, TIFF, OpenEXR and JPEG. Anything
// else is read only by the plugin its extension names, never by every plugin OpenImageIO has
// (which include camera raw, movie, DICOM and volume readers) tried in turn on unknown bytes.
std::string sniffFormat(const std::string& path)
{
    unsigned char b[8] = {};
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return "";
    const ssize_t n = ::read(fd, b, sizeof b);
    ::close(fd);
    if (n >= 8 && std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0) return "png";
    if (n >= 4 && (std::memcmp(b, "II*\0", 4) == 0 || std::memcmp(b, "MM\0*", 4) == 0)) return "tiff";
    if (n >= 4 && std::memcmp(b, "\x76\x2f\x31\x01", 4) == 0) return "openexr";
    if (n >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff) return "jpeg";
    return "";
}

// OpenEXR 3.1 allocates what a header says before checking it against the file: a string
// attribute claiming 2 GB, or a line-offset table for 2^31 rows, from a file of a few hundred
// bytes. So kage walks the header first: every attribute must fit in the file, and so must the
// offset table its data window and compression imply (8 bytes a chunk).
void checkExrHeader(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::error_code ec;
    const uintmax_t fileBytes = fs::file_size(path, ec);
    if (!in || ec) return;  // the reader reports it
    const auto bad = [&](const std::string& why) { throw Error(path + ": cannot read image: corrupt OpenEXR header: " + why); };
    const auto u32 = [&](const unsigned char* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; };
    unsigned char head[8];
    if (!in.read(reinterpret_cast<char*>(head), 8)) bad("the file ends inside its first 8 bytes");
    const uint32_t flags = u32(head + 4);
    const bool multipart = (flags & 0x1000) != 0;
    const size_t maxName = (flags & 0x400) ? 255 : 31;
    const auto readName = [&](std::string& out) {
        out.clear();
        for (char c; in.get(c);) {
            if (c == '\0') return true;
            out += c;
            if (out.size() > maxName) bad("an attribute name longer than " + std::to_string(maxName) + " bytes");
        }
        bad("the file ends inside an attribute name");
        return false;
    };
    uint64_t chunks = 0;
    for (int part = 0;; ++part) {
        std::string name, type;
        long long x0 = 0, y0 = 0, x1 = -1, y1 = -1;
        int compression = 0;
        uint64_t tileW = 0, tileH = 0;
        bool any = false;
        while (readName(name) && !name.empty()) {
            any = true;
            readName(type);
            unsigned char sz[4];
            if (!in.read(reinterpret_cast<char*>(sz), 4)) bad("the file ends inside attribute '" + name + "'");
            const int32_t size = int32_t(u32(sz));
            const uintmax_t at = uintmax_t(in.tellg());
            if (size < 0 || at + uintmax_t(size) > fileBytes)
                bad("attribute '" + name + "' claims " + std::to_string(size) + " bytes, but the file has " + std::to_string(fileBytes));
            std::vector<unsigned char> value;
            if ((name == "dataWindow" && size == 16) || (name == "compression" && size == 1) || (name == "tiles" && size == 9)) {
                value.resize(size_t(size));
                in.read(reinterpret_cast<char*>(value.data()), size);
            } else {
                in.seekg(size, std::ios::cur);
            }
            if (!in) bad("the file ends inside attribute '" + name + "'");
            if (name == "dataWindow" && size == 16) {
                x0 = int32_t(u32(&value[0]));
                y0 = int32_t(u32(&value[4]));
                x1 = int32_t(u32(&value[8]));
                y1 = int32_t(u32(&value[12]));
            } else if (name == "compression" && size == 1) {
                compression = value[0];
            } else if (name == "tiles" && size == 9) {
                tileW = u32(&value[0]);
                tileH = u32(&value[4]);
            }
        }
        if (!any) break;  // the empty header that ends a multi-part file's list
        if (x1 < x0 || y1 < y0) bad("part " + std::to_string(part) + " has no valid dataWindow");
        const uint64_t w = uint64_t(x1 - x0 + 1), h = uint64_t(y1 - y0 + 1);
        if (double(w) * double(h) > double(maxImagePixels))
            throw Error(path + ": image of " + std::to_string(w) + " x " + std::to_string(h) + " pixels is larger than kage reads (" +
                        std::to_string(maxImagePixels) + " pixels)");
        if (tileW > 0 && tileH > 0) {
            chunks += ((w + tileW - 1) / tileW) * ((h + tileH - 1) / tileH);
        } else {
            // Scanlines a chunk for NONE, RLE, ZIPS, ZIP, PIZ, PXR24, B44, B44A, DWAA, DWAB.
            static const uint64_t lines[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
            chunks += (h + lines[size_t(compression) < std::size(lines) ? compression : 0] - 1) / lines[size_t(compression) < std::size(lines) ? compression : 0];
        }
        if (!multipart) break;
    }
    if (chunks * 8 > fileBytes)
        bad("its data window needs " + std::to_string(chunks) + " chunks, more than a file of " + std::to_string(fileBytes) + " bytes can hold");
}

// libpng allocates a chunk's claimed length before reading it (2 GB for a 300-byte file), so
// every chunk must fit in what is left of the file.
void checkPngChunks(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::error_code ec;
    const uintmax_t fileBytes = fs::file_size(path, ec);
    if (!in || ec) return;  // the reader reports it
    uintmax_t at = 8;
    while (at + 8 <= fileBytes) {
        unsigned char h[8];
        in.seekg(std::streamoff(at));
        if (!in.read(reinterpret_cast<char*>(h), 8)) return;
        const uint32_t length = uint32_t(h[0]) << 24 | uint32_t(h[1]) << 16 | uint32_t(h[2]) << 8 | uint32_t(h[3]);
        std::string type(reinterpret_cast<const char*>(h + 4), 4);
        for (char& c : type)
            if (!std::isalpha(static_cast<unsigned char>(c))) c = '?';
        if (length > 0x7fffffffu || at + 12 + length > fileBytes)
            throw Error(path + ": cannot read image: corrupt or truncated PNG: chunk '" + type + "' at byte " + std::to_string(at) + " claims " +
                        std::to_string(length) + " bytes, but the file ends " + std::to_string(fileBytes - std::min(fileBytes, at + 8)) + " bytes later");
        if (type == "IEND") return;
        at += 12 + length;
    }
    // A PNG ends with its IEND chunk. Without one libpng reads past the end and longjmps out of
    // OpenImageIO's reader, which leaks (tests/lsan.supp) and says only "hit end of file".
    throw Error(path + ": cannot read image: corrupt or truncated PNG: the file ends at byte " + std::to_string(fileBytes) +
                (at < fileBytes ? ", inside the header of the chunk at byte " + std::to_string(at) : "") + ", before its IEND chunk");
}

// OpenImageIO 2.4's JPEG reader decodes a Photoshop APP13 segment's IPTC records trusting the
// sizes they claim: a resource block or a record longer than the segment makes it read past the
// segment's memory (the fuzzer found it, twice). So the segments before the image data are walked
// first, finding markers as libjpeg does (skipping stray bytes, fill bytes and FF 00 between
// them), and an APP13 whose IPTC block overruns it is refused: both as its resource blocks say,
// and as OpenImageIO reads them (it takes the first block to be IPTC with a name of two bytes and
// reads only the low 16 bits of its size).
void checkJpegSegments(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) return;  // the reader reports it
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const auto u8 = [&](size_t i) { return static_cast<unsigned char>(bytes[i]); };
    const auto bad = [&](size_t at, const std::string& what) {
        throw Error(path + ": cannot read image: corrupt JPEG: the APP13 segment at byte " + std::to_string(at) + " " + what);
    };
    // IPTC-NAA records in [r, end): 0x1c, record, dataset, a 16-bit size, the data.
    const auto checkRecords = [&](size_t at, size_t r, size_t end) {
        while (r < end && u8(r) == 0x1c) {
            if (r + 5 > end) bad(at, "ends inside an IPTC record");
            const size_t n = size_t(u8(r + 3)) << 8 | u8(r + 4);
            if (n > end - (r + 5)) bad(at, "holds an IPTC record of " + std::to_string(n) + " bytes with " + std::to_string(end - (r + 5)) + " left");
            r += 5 + n;
        }
    };
    size_t at = 2;  // after SOI
    while (at < bytes.size()) {
        // The next marker, as libjpeg's next_marker finds it.
        while (at < bytes.size() && u8(at) != 0xff) ++at;
        const size_t markerAt = at;
        while (at < bytes.size() && u8(at) == 0xff) ++at;
        if (at >= bytes.size()) return;
        const unsigned char marker = u8(at++);
        if (marker == 0x00) continue;  // a stuffed zero, not a marker
        if (marker == 0xda || marker == 0xd9) return;  // the image data, or the end
        if ((marker >= 0xd0 && marker <= 0xd8) || marker == 0x01) continue;
        if (at + 2 > bytes.size()) return;
        const size_t length = size_t(u8(at)) << 8 | u8(at + 1);
        if (length < 2) return;
        const size_t begin = at + 2, end = std::min(bytes.size(), at + length);
        if (marker == 0xed && end - begin >= 14 && bytes.compare(begin, 14, std::string("Photoshop 3.0\0", 14)) == 0) {
            const size_t p0 = begin + 14;
            // The resource blocks as they are: "8BIM", id, a padded Pascal name, a 32-bit size.
            size_t p = p0;
            while (p + 4 <= end && bytes.compare(p, 4, "8BIM") == 0) {
                if (p + 7 > end) bad(markerAt, "ends inside a resource block");
                const unsigned id = unsigned(u8(p + 4)) << 8 | u8(p + 5);
                const size_t name = 1 + size_t(u8(p + 6));
                size_t q = p + 6 + name + (name & 1);
                if (q + 4 > end) bad(markerAt, "ends inside a resource block");
                const size_t size = size_t(u8(q)) << 24 | size_t(u8(q + 1)) << 16 | size_t(u8(q + 2)) << 8 | u8(q + 3);
                q += 4;
                if (size > end - q) bad(markerAt, "holds a resource block of " + std::to_string(size) + " bytes with " + std::to_string(end - q) + " left");
                if (id == 0x0404) checkRecords(markerAt, q, q + size);
                p = q + size + (size & 1);
            }
            // OpenImageIO's reading: "8BIM", 0x0404, four bytes skipped, a 16-bit size, the records.
            if (p0 + 6 <= end && bytes.compare(p0, 4, "8BIM") == 0 && (size_t(u8(p0 + 4)) << 8 | u8(p0 + 5)) == 0x0404) {
                if (p0 + 12 > end) bad(markerAt, "ends inside its IPTC block's header");
                const size_t size = size_t(u8(p0 + 10)) << 8 | u8(p0 + 11);
                if (size > end - (p0 + 12)) bad(markerAt, "holds an IPTC block of " + std::to_string(size) + " bytes with " + std::to_string(end - (p0 + 12)) + " left");
                checkRecords(markerAt, p0 + 12, p0 + 12 + size);
            }
        }
        at += length;
    }
}

std::unique_ptr<OIIO::ImageInput> openInput(const std::string& path, const OIIO::ImageSpec& config)
{
    checkInputFile(path, "cannot read image");
    const std::string sniffed = sniffFormat(path);
    std::string format = sniffed;
    if (format.empty()) {
        format = fs::path(path).extension().string();
        if (!format.empty()) format.erase(0, 1);
    }
    // By their first bytes: a file that only has the extension is left to the plugin to refuse.
    if (sniffed == "openexr") checkExrHeader(path);
    if (sniffed == "png") checkPngChunks(path);
    if (sniffed == "jpeg") checkJpegSegments(path);
    // create() with a format name makes that plugin without looking at the file.
    std::unique_ptr<OIIO::ImageInput> in = format.empty() ? nullptr : OIIO::ImageInput::create(format, false);
    if (!in) {
        (void)OIIO::geterror();
        throw Error(path + ": cannot read image: not a PNG, TIFF, OpenEXR or JPEG file, and no image format reads its extension");
    }
    OIIO::ImageSpec spec;
    if (!in->open(path, spec, config)) {
        std::string err = in->geterror();
        (void)OIIO::geterror();
        if (err.empty()) err = "not a valid " + std::string(in->format_name()) + " file";
        throw Error(path + ": cannot read image: " + err);
    }
    return in;
}

// The checks of the header a file declares, before any pixel is read.
void checkSpec(const std::string& path, const OIIO::ImageSpec& spec)
{
    if (spec.width <= 0 || spec.height <= 0 || spec.full_width <= 0 || spec.full_height <= 0)
        throw Error(path + ": image has zero size (" + std::to_string(spec.width) + " x " + std::to_string(spec.height) + " pixels)");
    if ((long long)spec.width * spec.height > maxImagePixels || (long long)spec.full_width * spec.full_height > maxImagePixels)
        throw Error(path + ": image of " + std::to_string(std::max(spec.width, spec.full_width)) + " x " +
                    std::to_string(std::max(spec.height, spec.full_height)) + " pixels is larger than kage reads (" +
                    std::to_string(maxImagePixels) + " pixels)");
    if (spec.depth != 1 || spec.full_depth > 1) throw Error(path + ": a volume image (depth " + std::to_string(spec.depth) + ") is not a 2D frame");
    if (spec.deep) throw Error(path + ": deep images are not supported");
    // OpenImageIO 2.4 turns a CMYK TIFF into RGB as it decodes it; decoding a tiled one it has
    // libtiff write the tile's four channels into a buffer sized for three (fuzz_read_image; in a
    // sweep of hand-made TIFFs, every tiled CMYK one of 1 to 16 bits, contiguous or planar, but the
    // 12-bit contiguous), which no check around the call can catch. Strips read correctly.
    if (spec.tile_width > 0 && spec.get_string_attribute("tiff:ColorSpace") == "CMYK")
        throw Error(path + ": cannot read image: a tiled CMYK TIFF (OpenImageIO 2.4 overruns its buffer decoding one): save it in strips, or as RGB");
    // The data window may reach beyond the frame (overscan), but not so far that box arithmetic
    // downstream (a blur growing it) could overflow.
    const long long reach = 1ll << 20;
    const long long wx0 = (long long)spec.x - spec.full_x, wy0 = (long long)spec.y - spec.full_y;
    if (wx0 < -reach || wy0 < -reach || wx0 + spec.width > spec.full_width + reach || wy0 + spec.height > spec.full_height + reach)
        throw Error(path + ": data window lies more than " + std::to_string(reach) + " pixels outside the frame");
    const int nc = spec.nchannels;
    if (nc <= 0) throw Error(path + ": image has no channels");
    // No codec kage reads packs more than a few thousand bytes of pixels into one byte of file
    // (deflate at most 1032): a header claiming far more than the file can hold is corrupt, and
    // refusing it spares decoders that allocate the whole claimed image first.
    {
        std::error_code ec;
        const uintmax_t fileBytes = fs::file_size(path, ec);
        const double claimed = double(spec.image_bytes(true));
        if (!ec && claimed > maxCompression * double(std::max<uintmax_t>(fileBytes, 1)))
            throw Error(path + ": the header claims " + std::to_string(spec.width) + " x " + std::to_string(spec.height) + " pixels of " +
                        std::to_string(nc) + " channels, but the file holds only " + std::to_string(fileBytes) + " bytes: it is truncated or corrupt");
        // A tiled file's decoder allocates a whole tile, whatever the image's size: a 1-pixel
        // TIFF may claim 32768 x 32768 tiles. A tile is held to the same rule, and to no more
        // pixels than the image (or a 1024 x 1024 tile, for small images in big tiles).
        if (spec.tile_width > 0) {
            const double tilePixels = double(spec.tile_width) * std::max(spec.tile_height, 1) * std::max(spec.tile_depth, 1);
            const double tileBytes = tilePixels * double(spec.pixel_bytes(true));
            if (tilePixels > std::max(double(spec.width) * spec.height, double(1 << 20)) ||
                (!ec && tileBytes > maxCompression * double(std::max<uintmax_t>(fileBytes, 1))))
                throw Error(path + ": the header claims tiles of " + std::to_string(spec.tile_width) + " x " + std::to_string(spec.tile_height) +
                            " pixels for an image of " + std::to_string(spec.width) + " x " + std::to_string(spec.height) + " in a file of " +
                            std::to_string(fileBytes) + " bytes: it is corrupt");
        }
        // So does a TIFF's strip: OpenImageIO allocates RowsPerStrip rows, even past the image's
        // height (a 6-row image claiming strips of 12064 rows of 45320 pixels asks for 4 GB).
        if (spec.tile_width <= 0) {
            const double rows = spec.get_int_attribute("tiff:RowsPerStrip", spec.height);
            const double stripBytes = (rows > 0 ? rows : 4294967295.0) * double(spec.scanline_bytes(true));
            if (rows > spec.height &&
                (stripBytes > std::max(claimed, double(1 << 26)) || (!ec && stripBytes > maxCompression * double(std::max<uintmax_t>(fileBytes, 1)))))
                throw Error(path + ": the header claims strips of " + std::to_string((long long)rows) + " rows (RowsPerStrip) for an image of " +
                            std::to_string(spec.height) + " rows of " + std::to_string(spec.width) + " pixels in a file of " + std::to_string(fileBytes) +
                            " bytes: it is corrupt");
        }
    }
}

// The one way kage opens an image file: every check of the file (openInput) and of its header.
std::unique_ptr<OIIO::ImageInput> openChecked(const std::string& path)
{
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // read colour as stored, premultiply after converting
    auto in = openInput(path, config);
    checkSpec(path, in->spec());
    return in;
}

Box2i frameOf(const OIIO::ImageSpec& spec) { return {0, 0, spec.full_width, spec.full_height}; }

Box2i dataWindowOf(const OIIO::ImageSpec& spec)
{
    const int x0 = spec.x - spec.full_x, y0 = spec.y - spec.full_y;
    return {x0, y0, x0 + spec.width, y0 + spec.height};
}

} // namespace

namespace {

// Where R, G, B and A are among the channels read, [begin, end) of the file's: by name, else by
// count (grey, grey + alpha, RGB, RGBA); -1 for none. Only those channels are read, so a file
// declaring thousands of channels costs no more.
struct ChannelMap {
    int r = -1, g = -1, b = -1, a = -1;  // from begin
    int begin = 0, end = 0;
};

// By count, where no channel is named for R, G or B.
void mapByCount(ChannelMap& m, int nc)
{
    m.r = 0;
    m.g = nc >= 3 ? 1 : 0;
    m.b = nc >= 3 ? 2 : 0;
    if (m.a < 0 && (nc == 2 || nc >= 4)) m.a = nc == 2 ? 1 : 3;
}

// The plain RGBA of a file: its first subimage's channels.
ChannelMap mapChannels(const OIIO::ImageSpec& spec)
{
    const int nc = spec.nchannels;
    ChannelMap m;
    m.r = channelIndex(spec, {"R", "red"}), m.g = channelIndex(spec, {"G", "green"}), m.b = channelIndex(spec, {"B", "blue"});
    m.a = spec.alpha_channel >= 0 && spec.alpha_channel < nc ? spec.alpha_channel : channelIndex(spec, {"A", "alpha"});
    if (m.r < 0 && m.g < 0 && m.b < 0) mapByCount(m, nc);
    m.end = std::max({m.r, m.g, m.b, m.a}) + 1;
    return m;
}

// A layer's channels, by their own names (R, red, ...), else by count.
ChannelMap mapLayer(const FileLayer& layer)
{
    const auto find = [&](std::initializer_list<const char*> names) {
        for (size_t k = 0; k < layer.channelNames.size(); ++k)
            for (const char* n : names)
                if (OIIO::Strutil::iequals(layer.channelNames[k], n)) return int(k);
        return -1;
    };
    ChannelMap at;  // positions among the layer's channels
    at.r = find({"R", "red"}), at.g = find({"G", "green"}), at.b = find({"B", "blue"}), at.a = find({"A", "alpha"});
    if (at.r < 0 && at.g < 0 && at.b < 0) mapByCount(at, int(layer.channels.size()));
    const auto index = [&](int k) { return k >= 0 && k < int(layer.channels.size()) ? layer.channels[size_t(k)] : -1; };
    const int r = index(at.r), g = index(at.g), b = index(at.b), a = index(at.a);
    ChannelMap m;
    m.begin = INT_MAX;
    for (int c : {r, g, b, a})
        if (c >= 0) m.begin = std::min(m.begin, c);
    m.end = std::max({r, g, b, a}) + 1;
    const auto from = [&](int c) { return c >= 0 ? c - m.begin : -1; };
    m.r = from(r), m.g = from(g), m.b = from(b), m.a = from(a);
    return m;
}

// The subimage and channels a read takes: the plain RGBA of the first subimage, or a layer.
struct Selection {
    int subimage = 0;
    ChannelMap channels;
};

Selection selectLayer(OIIO::ImageInput& in, const std::string& path, const std::string& layer)
{
    if (layer.empty()) return {0, mapChannels(in.spec(0, 0))};
    const FileLayer l = findLayer(in, path, layer);
    return {l.subimage, mapLayer(l)};
}

// What the decoder decodes at once: rows of an OpenEXR scanline chunk (by its compression), of a
// TIFF strip, or of a tile (and a tile's width); 1 where the format does not say.
struct Blocks {
    int rows = 1;
    int width = 0;  // 0: whole scanlines
};

Blocks blocksOf(const OIIO::ImageInput& in, const OIIO::ImageSpec& spec)
{
    if (spec.tile_width > 0 && spec.tile_height > 0) return {spec.tile_height, spec.tile_width};
    const std::string format = in.format_name();
    if (format == "openexr") {
        std::string c = spec.get_string_attribute("compression");
        c = c.substr(0, c.find(':'));
        if (c == "zip" || c == "pxr24") return {16};
        if (c == "piz" || c == "b44" || c == "b44a" || c == "dwaa") return {32};
        if (c == "dwab") return {256};
        return {1};
    }
    if (format == "tiff") return {std::clamp(spec.get_int_attribute("tiff:RowsPerStrip", spec.height), 1, spec.height)};
    return {1};
}

// Formats that decode a block of rows or a tile without the rows before it.
bool readsRegions(const OIIO::ImageInput& in)
{
    const std::string format = in.format_name();
    return format == "openexr" || format == "tiff";
}

std::atomic<long long> decodedRows{0}, decodedPixels{0};

} // namespace

ReadStats readStats() { return {decodedRows.load(), decodedPixels.load()}; }

ImageHeader readImageHeader(const std::string& path, const std::string& layer)
{
    const auto in = openChecked(path);
    const Selection sel = selectLayer(*in, path, layer);
    const OIIO::ImageSpec spec = in->spec(sel.subimage, 0);
    if (sel.subimage != 0) checkSpec(path, spec);
    return {frameOf(spec), dataWindowOf(spec)};
}

namespace {

// How a file's pixels come out of its decoder: in its own pixel type when it has one
// (OpenImageIO otherwise converts through a scratch buffer of tens of megabytes a call), the
// channels [m.begin, m.end).
struct BandFormat {
    OIIO::TypeDesc type;
    int channels = 0;
    size_t pixelBytes = 0;
};

BandFormat bandFormat(const OIIO::ImageSpec& spec, const ChannelMap& m)
{
    BandFormat f;
    f.type = spec.channelformats.empty() ? spec.format : OIIO::TypeDesc::FLOAT;
    f.channels = m.end - m.begin;
    f.pixelBytes = f.type.size() * size_t(f.channels);
    return f;
}

int ceilDiv(int a, int b) { return (a + b - 1) / b; }

// The pixels of `window` (in the file's pixel coordinates, inside its data window), decoded a band
// of whole blocks at a time, cut to the window and handed to `take` (the band's first row, counted
// from the window's top, its row count and its pixels) before the next band is decoded. So a
// header claiming more pixels than the file holds fails at the first missing band instead of
// after allocating the whole claimed image, a region's read decodes only the blocks covering it,
// and memory holds one band of the file's pixels, never the whole file.
void readBands(OIIO::ImageInput& in, int subimage, const OIIO::ImageSpec& spec, const std::string& path, const ChannelMap& m, const Box2i& window,
               const BandFormat& format, const std::function<void(int row, int rows, const unsigned char* pixels)>& take)
{
    const Blocks blocks = blocksOf(in, spec);
    // The rows and columns decoded: whole blocks, whole scanlines or the tiles covering the window.
    const int x0 = blocks.width ? spec.x + (window.x0 - spec.x) / blocks.width * blocks.width : spec.x;
    const int x1 = blocks.width ? std::min(spec.x + spec.width, spec.x + ceilDiv(window.x1 - spec.x, blocks.width) * blocks.width) : spec.x + spec.width;
    const int y0 = spec.y + (window.y0 - spec.y) / blocks.rows * blocks.rows;
    const int y1 = std::min(spec.y + spec.height, spec.y + ceilDiv(window.y1 - spec.y, blocks.rows) * blocks.rows);
    const size_t rowBytes = size_t(x1 - x0) * format.pixelBytes, windowRowBytes = size_t(window.width()) * format.pixelBytes;
    // A band of about 4 MB: whole blocks where a block is smaller, never more (a TIFF of one
    // strip claims its whole image in that strip).
    int band = blocks.width ? blocks.rows : int(std::clamp<size_t>((size_t(1) << 22) / std::max<size_t>(rowBytes, 1), 1, size_t(spec.height)));
    if (!blocks.width && band >= blocks.rows) band -= band % blocks.rows;
    ByteVector buf, cut;
    for (int y = y0; y < y1; y += band) {
        const int rows = std::min(band, y1 - y);
        buf.resize(rowBytes * size_t(rows));
        const bool ok = blocks.width ? in.read_tiles(subimage, 0, x0, x1, y, y + rows, spec.z, spec.z + 1, m.begin, m.end, format.type, buf.data())
                                     : in.read_scanlines(subimage, 0, y, y + rows, spec.z, m.begin, m.end, format.type, buf.data());
        if (!ok) {
            std::string err = in.geterror();
            (void)OIIO::geterror();
            throw Error(path + ": cannot read image: " + (err.empty() ? "the file is truncated or corrupt" : err));
        }
        decodedRows += rows;
        decodedPixels += (long long)rows * (x1 - x0);
        const int r0 = std::max(y, window.y0), r1 = std::min(y + rows, window.y1);
        if (r0 >= r1) continue;
        if (x0 == window.x0 && x1 == window.x1) {
            take(r0 - window.y0, r1 - r0, buf.data() + rowBytes * size_t(r0 - y));
            continue;
        }
        cut.resize(windowRowBytes * size_t(r1 - r0));
        for (int r = r0; r < r1; ++r)
            std::memcpy(cut.data() + windowRowBytes * size_t(r - r0), buf.data() + rowBytes * size_t(r - y) + size_t(window.x0 - x0) * format.pixelBytes, windowRowBytes);
        take(r0 - window.y0, r1 - r0, cut.data());
    }
}

// The colour space the file's values are in: the one asked for, else its tag, else sRGB for
// integers and scene-linear for float.
std::string sourceSpace(const std::string& path, const OIIO::ImageSpec& spec, const std::string& asked)
{
    if (!asked.empty() && asked != "auto") {
        if (!colour::hasSpace(asked)) throw Error(path + ": colour space '" + asked + "' is not in the OpenColorIO config " + colour::configName());
        return asked;
    }
    const std::string tagged = spec.get_string_attribute("oiio:ColorSpace");
    if (!tagged.empty() && colour::hasSpace(tagged)) return tagged;
    const std::string guess = isFloat(spec.format) ? colour::sceneLinear() : "sRGB";
    return colour::hasSpace(guess) ? guess : colour::sceneLinear();
}

// A band's pixels into premultiplied scene-linear RGBA float at `dst`: from its integers straight
// to `to` when `fromIntegers` (OpenColorIO does that with a table over them), else through float.
struct Conversion {
    BandFormat format;
    ChannelMap channels;
    bool fromIntegers = false, unassociated = false;
    std::string from, to, path;
};

void bandToRgba(const Conversion& c, const unsigned char* band, size_t count, PixelVector& values, float* dst)
{
    const BandFormat& f = c.format;
    const ChannelMap& m = c.channels;
    const int bits = f.type == OIIO::TypeDesc::UINT8 ? 8 : f.type == OIIO::TypeDesc::UINT16 ? 16 : 0;
    values.resize(count * size_t(f.channels));
    if (c.fromIntegers)
        colour::convert(band, bits, f.channels, values.data(), count, c.from, c.to);
    else if (!OIIO::convert_pixel_values(f.type, band, OIIO::TypeDesc::FLOAT, values.data(), int(values.size())))
        throw Error(c.path + ": cannot read image: cannot convert its " + std::string(f.type.c_str()) + " pixels");
    for (size_t k = 0; k < count; ++k) {
        const float* px = values.data() + k * size_t(f.channels);
        dst[4 * k + 0] = m.r >= 0 ? px[m.r] : 0;
        dst[4 * k + 1] = m.g >= 0 ? px[m.g] : 0;
        dst[4 * k + 2] = m.b >= 0 ? px[m.b] : 0;
        dst[4 * k + 3] = m.a >= 0 ? px[m.a] : 1;
    }
    // Non-finite values (a corrupt float file) would poison every filter downstream.
    if (isFloat(f.type))
        for (size_t k = 0; k < 4 * count; ++k)
            if (!std::isfinite(dst[k])) dst[k] = 0;
    if (c.fromIntegers) {
        premultiply(dst, count);
    } else if (c.from != c.to) {
        if (!c.unassociated) unpremultiply(dst, count);
        colour::convert(dst, count, c.from, c.to);
        premultiply(dst, count);
    } else if (c.unassociated) {
        premultiply(dst, count);
    }
}

// Adds a band of RGBA rows (frame rows [y0, y0 + rows), the columns of `window`) into the proxy
// image's sums: each proxy pixel gathers its factor x factor pixels in the order downsample()
// adds them, so once every band is in and the sums are scaled, the image is downsample()'s to the
// bit, without the full-resolution image ever being held.
void accumulate(Image& out, int factor, const Box2i& window, int y0, int rows, const float* band)
{
    const auto down = [&](int v) { return v >= 0 ? v / factor : -((-v + factor - 1) / factor); };  // floor
    const int oy0 = down(y0), oy1 = down(y0 + rows - 1) + 1;
    const size_t stride = size_t(window.width()) * Image::channels;
    parallelFor(oy0, oy1, [&](int oy) {
        float* o = out.row(oy);
        for (int sy = std::max(oy * factor, y0); sy < std::min((oy + 1) * factor, y0 + rows); ++sy) {
            const float* p = band + size_t(sy - y0) * stride;
            for (int x = window.x0; x < window.x1; ++x, p += Image::channels) {
                float* q = o + size_t(down(x) - out.dataWindow().x0) * Image::channels;
                for (int c = 0; c < Image::channels; ++c) q[c] += p[c];
            }
        }
    });
}

} // namespace

Image readImage(const std::string& path, const std::string& colourSpace, ReadInfo* info)
{
    ReadRequest request;
    request.colourSpace = colourSpace;
    return readImage(path, request, info);
}

Image readImage(const std::string& path, const ReadRequest& request, ReadInfo* info)
{
    const int factor = request.proxy;
    if (factor < 1 || factor > 64) throw Error(path + ": a proxy factor of " + std::to_string(factor) + " (1 to 64)");
    auto in = openChecked(path);
    const Selection sel = selectLayer(*in, path, request.layer);
    const OIIO::ImageSpec spec = in->spec(sel.subimage, 0);
    if (sel.subimage != 0) checkSpec(path, spec);
    // A region beyond the data window holds zeros: nothing is decoded there.
    const Box2i data = dataWindowOf(spec);
    const Box2i window = request.region && readsRegions(*in) ? intersect(data, *request.region) : data;
    const Box2i frame = frameOf(spec);
    Conversion c;
    c.format = bandFormat(spec, sel.channels);
    c.channels = sel.channels;
    c.unassociated = spec.get_int_attribute("oiio:UnassociatedAlpha", 0) != 0;
    c.from = sourceSpace(path, spec, request.colourSpace);
    c.to = colour::sceneLinear();
    c.path = path;
    // 8- and 16-bit RGB or RGBA with straight colour (PNG's) is converted straight from its
    // integers; the rest is converted in float.
    const ChannelMap& m = sel.channels;
    const bool integers = c.format.type == OIIO::TypeDesc::UINT8 || c.format.type == OIIO::TypeDesc::UINT16;
    c.fromIntegers = integers && c.from != c.to && m.r == 0 && m.g == 1 && m.b == 2 &&
                     ((c.format.channels == 4 && m.a == 3 && c.unassociated) || (c.format.channels == 3 && m.a < 0));
    if (info) *info = {c.from, c.unassociated, window == data};
    const Box2i file{window.x0 + spec.full_x, window.y0 + spec.full_y, window.x1 + spec.full_x, window.y1 + spec.full_y};
    PixelVector values;

    if (factor == 1) {
        Image img = Image::uninitialized(frame, window);  // every pixel is written below
        if (window.empty()) return img;
        const size_t rowPixels = size_t(window.width());
        readBands(*in, sel.subimage, spec, path, m, file, c.format, [&](int row, int rows, const unsigned char* pixels) {
            bandToRgba(c, pixels, rowPixels * size_t(rows), values, img.data() + rowPixels * size_t(row) * Image::channels);
        });
        // Keep only the part that can be non-zero, so work downstream follows the drawing.
        const Box2i bounds = img.nonZeroBounds();
        return bounds == img.dataWindow() ? img : img.windowed(bounds);
    }

    // A proxy: each band is converted, then added into the smaller image, so that memory holds
    // the proxy image and one band, never the file's full resolution (README, "Memory").
    const auto down = [&](int v) { return v >= 0 ? v / factor : -((-v + factor - 1) / factor); };
    const auto up = [&](int v) { return -down(-v); };
    const Box2i small{down(frame.x0), down(frame.y0), up(frame.x1), up(frame.y1)};
    Image img(small, window.empty() ? Box2i{} : Box2i{down(window.x0), down(window.y0), up(window.x1), up(window.y1)});
    if (window.empty()) return img;
    PixelVector rgba;
    const size_t rowPixels = size_t(window.width());
    readBands(*in, sel.subimage, spec, path, m, file, c.format, [&](int row, int rows, const unsigned char* pixels) {
        rgba.resize(rowPixels * size_t(rows) * Image::channels);
        bandToRgba(c, pixels, rowPixels * size_t(rows), values, rgba.data());
        accumulate(img, factor, window, window.y0 + row, rows, rgba.data());
    });
    const float norm = 1.0f / float(factor * factor);
    const Box2i w = img.dataWindow();
    parallelFor(w.y0, w.y1, [&](int y) {
        float* o = img.row(y);
        for (size_t k = 0; k < size_t(w.width()) * Image::channels; ++k) o[k] *= norm;
    });
    const Box2i bounds = img.nonZeroBounds();
    return bounds == img.dataWindow() ? img : img.windowed(bounds);
}

namespace {

// The formats kage writes, with what each can hold: asked for anything else, Write says what the
// format can do rather than write something else (OpenImageIO would turn half into 8 bits in a
// PNG, uint8 into half in an OpenEXR and an unknown compression into zip without a word). Each
// is written and checked in tests/nodes/write_test.cpp and, on a full disk and under the
// file-size limit, in the catalogue (docs/errors.md). The one substitution is the convention of
// the format: a JPEG has no alpha, so its colour is written unpremultiplied and the alpha dropped.
struct FileFormat {
    const char* name;   // OpenImageIO's
    const char* title;  // as messages name it
    std::vector<std::string> types;         // the first is "auto"'s
    std::vector<std::string> compressions;  // the first is "auto"'s; empty: no choice
    // Written through kage's checked file (CheckedFile): OpenImageIO 2.4 writes multi-part
    // OpenEXR and SGI only by name, and its TIFF writer through a proxy makes broken 16-bit files.
    bool proxied;
};

const std::vector<FileFormat>& fileFormats()
{
    static const std::vector<FileFormat> formats{
        {"png", "PNG (.png)", {"uint8", "uint16"}, {}, true},
        {"jpeg", "JPEG (.jpg)", {"uint8"}, {}, true},
        {"tiff", "TIFF (.tif)", {"uint16", "uint8", "float"}, {"zip", "none", "lzw", "packbits"}, false},
        {"openexr", "OpenEXR (.exr)", {"half", "float"}, {"zip", "none", "rle", "zips", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"}, true},
        {"sgi", "SGI (.sgi, .rgb)", {"uint8", "uint16"}, {}, false},
    };
    return formats;
}

std::string joined(const std::vector<std::string>& words, const std::string& last)
{
    std::string s;
    for (size_t i = 0; i < words.size(); ++i) s += (i == 0 ? "" : i + 1 == words.size() ? " " + last + " " : ", ") + words[i];
    return s;
}

const FileFormat& findFormat(const std::string& path, const std::string& extension, const std::string& oiioName)
{
    std::vector<std::string> titles;
    for (const FileFormat& f : fileFormats()) {
        if (f.name == oiioName) return f;
        titles.push_back(f.title);
    }
    throw Error(path + ": no image format for the extension '" + extension + "': kage writes " + joined(titles, "and"));
}

OIIO::TypeDesc pickType(const std::string& path, const std::string& dataType, const FileFormat& format)
{
    const std::string t = dataType == "auto" ? format.types[0] : dataType;
    if (std::find(format.types.begin(), format.types.end(), t) == format.types.end())
        throw Error(path + ": " + format.title + " holds " + joined(format.types, "or") + " pixels, not " + t + " (parameter 'data_type')");
    return t == "uint8" ? OIIO::TypeDesc::UINT8 : t == "uint16" ? OIIO::TypeDesc::UINT16 : t == "half" ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT;
}

// The compression to ask for, or "" for none to ask.
std::string pickCompression(const std::string& path, const std::string& compression, const FileFormat& format)
{
    if (compression == "auto") return format.compressions.empty() ? "" : format.compressions[0];
    if (format.compressions.empty())
        throw Error(path + ": " + format.title + " has no compression to choose, not '" + compression + "' (parameter 'compression' must be auto" +
                    (std::string(format.name) == "png" ? "; png_level sets PNG's zlib level)" : ")"));
    if (std::find(format.compressions.begin(), format.compressions.end(), compression) == format.compressions.end())
        throw Error(path + ": " + format.title + " compression '" + compression + "' is not one of " + joined(format.compressions, "or") +
                    " (parameter 'compression')");
    return compression;
}

// The frame's pixels in the file's own type, RGBA. Converted here, in bands of rows on every core,
// into pooled memory: handed float pixels of another type, OpenImageIO converts on the calling
// thread through a scratch buffer it allocates afresh for every image, and the first writes to
// that fresh memory cost more than the conversion (the kernel maps and zeroes it a page at a
// time; see core/pixel_memory.h). With `display` set the colour is unpremultiplied and converted
// to that space first.
ByteVector toFilePixels(const Image& image, OIIO::TypeDesc type, const std::string& display)
{
    const Box2i frame = image.frame();
    const int width = frame.width(), height = frame.height();
    const size_t rowValues = size_t(width) * 4, rowBytes = rowValues * type.size();
    ByteVector pixels(rowBytes * size_t(height));
    constexpr int bandRows = 16;
    parallelFor(0, (height + bandRows - 1) / bandRows, [&](int band) {
        const int y0 = frame.y0 + band * bandRows, y1 = std::min(frame.y1, y0 + bandRows);
        PixelVector rows(rowValues * size_t(y1 - y0));
        for (int y = y0; y < y1; ++y) image.copyRow(y, frame.x0, frame.x1, rows.data() + rowValues * size_t(y - y0));
        const size_t n = size_t(width) * size_t(y1 - y0);
        if (!display.empty()) {
            unpremultiply(rows.data(), n);
            colour::convert(rows.data(), n, colour::sceneLinear(), display);
        }
        OIIO::convert_pixel_values(OIIO::TypeDesc::FLOAT, rows.data(), type, pixels.data() + rowBytes * size_t(y0 - frame.y0), int(4 * n));
    });
    return pixels;
}

// The file an encoder writes through, with every system call checked: some encoders (PNG's) do
// not report a short write and would leave a truncated frame, so the proxy remembers the first
// failure itself. A full disk (ENOSPC) or the file-size limit (EFBIG; SIGXFSZ must be ignored for
// the call to fail rather than kill) is then an error naming the cause. The descriptor is the
// temporary file's (TempFile), which closes it.
class CheckedFile final : public OIIO::Filesystem::IOProxy {
public:
    CheckedFile(int fd, const std::string& name) : IOProxy(name, Write), fd_(fd) {}
    ~CheckedFile() override { close(); }
    // Not "file": OpenImageIO takes a proxy of that type for its own IOFile and uses its FILE*.
    const char* proxytype() const override { return "kage-checked-file"; }
    void close() override
    {
        fd_ = -1;
        m_mode = Closed;
    }
    size_t write(const void* buf, size_t size) override
    {
        const size_t n = pwrite(buf, size, m_pos);
        m_pos += int64_t(n);
        return n;
    }
    size_t pwrite(const void* buf, size_t size, int64_t offset) override
    {
        size_t done = 0;
        while (fd_ >= 0 && done < size) {
            const ssize_t n = ::pwrite(fd_, static_cast<const char*>(buf) + done, size - done, offset + int64_t(done));
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) {
                if (!errno_) errno_ = n < 0 ? errno : ENOSPC;
                break;
            }
            done += size_t(n);
        }
        end_ = std::max(end_, offset + int64_t(done));
        return done;
    }
    size_t read(void* buf, size_t size) override
    {
        const size_t n = pread(buf, size, m_pos);
        m_pos += int64_t(n);
        return n;
    }
    size_t pread(void* buf, size_t size, int64_t offset) override
    {
        size_t done = 0;
        while (fd_ >= 0 && done < size) {
            const ssize_t n = ::pread(fd_, static_cast<char*>(buf) + done, size - done, offset + int64_t(done));
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            done += size_t(n);
        }
        return done;
    }
    size_t size() const override
    {
        struct stat st {};
        return fd_ >= 0 && ::fstat(fd_, &st) == 0 ? size_t(st.st_size) : 0;
    }
    // The first failure, as a message, or "".
    std::string failure() const
    {
        if (!errno_) return "";
        return std::string(std::strerror(errno_)) + (errno_ == EFBIG || errno_ == ENOSPC ? " (the disk is full or the file-size limit is reached)" : "");
    }
    int64_t end() const { return end_; }  // one past the last byte written

private:
    int fd_ = -1;
    int errno_ = 0;
    int64_t end_ = 0;
};

} // namespace

void removeTemporaryImages() noexcept { removeTemporaryFiles(); }

namespace {

// The colour space a file is written in: the one asked for, else sRGB for integers and
// scene-linear for float.
std::string targetSpace(const std::string& path, const std::string& asked, bool floatOut)
{
    if (!asked.empty() && asked != "auto") {
        if (!colour::hasSpace(asked)) throw Error(path + ": colour space '" + asked + "' is not in the OpenColorIO config " + colour::configName());
        return asked;
    }
    const std::string guess = floatOut ? colour::sceneLinear() : "sRGB";
    return colour::hasSpace(guess) ? guess : colour::sceneLinear();
}

// Each layer's header and its pixels in the file's type and colour space.
struct Encoded {
    std::vector<OIIO::ImageSpec> specs;
    std::vector<ByteVector> pixels;
};

Encoded encodeLayers(const std::string& path, const std::vector<Layer>& layers, const WriteOptions& options, const FileFormat& format,
                     OIIO::TypeDesc type, const std::string& compression, const std::string& space)
{
    const bool display = space != colour::sceneLinear();
    const Box2i frame = layers[0].image->frame();
    Encoded e;
    for (const Layer& layer : layers) {
        if (layer.image->frame() != frame)
            throw Error(path + ": layer '" + layer.name + "' is " + std::to_string(layer.image->frame().width()) + " x " + std::to_string(layer.image->frame().height()) +
                        " but the first layer is " + std::to_string(frame.width()) + " x " + std::to_string(frame.height()) +
                        ": the layers of one file must have one frame size");
        OIIO::ImageSpec spec(frame.width(), frame.height(), 4, type);
        const std::string prefix = layer.name.empty() ? "" : layer.name + ".";
        spec.channelnames = {prefix + "R", prefix + "G", prefix + "B", prefix + "A"};
        spec.alpha_channel = 3;
        if (!layer.name.empty()) spec.attribute("name", layer.name);
        spec.attribute("oiio:ColorSpace", space);
        if (!compression.empty()) spec.attribute("compression", compression);
        if (std::string(format.name) == "png") spec.attribute("png:compressionLevel", options.pngLevel);
        if (display) spec.attribute("oiio:UnassociatedAlpha", 1);
        if (options.threads > 0) spec.attribute("oiio:threads", options.threads);
        // Reproducible files: the bytes of a frame depend on its pixels and parameters alone, not
        // on when or where it was rendered (a farm's frame is then the local one). Without these
        // OpenImageIO stamps OpenEXR's capDate and TIFF's DateTime with the time of writing.
        spec.attribute("DateTime", "");
        e.specs.push_back(spec);
        e.pixels.push_back(toFilePixels(*layer.image, type, display ? space : std::string()));
    }
    return e;
}

// Reads the written file back whole, through its descriptor, and compares it with what was
// encoded, pixel for pixel: for the encoders that write by name, whose failed writes kage cannot
// see (SGI's ignores a full disk and leaves rows of zeros). Returns why it differs, or "".
std::string readBackDiffers(const std::string& name, const FileFormat& format, OIIO::TypeDesc type, const Encoded& e)
{
    OIIO::ImageSpec config, spec;
    config.attribute("oiio:UnassociatedAlpha", 1);  // the values as stored: a TIFF reader would premultiply them
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::create(format.name, false);
    if (!in || !in->open(name, spec, config)) {
        const std::string err = in ? in->geterror() : std::string();
        (void)OIIO::geterror();
        return "the written file does not read back" + (err.empty() ? std::string() : ": " + err);
    }
    for (size_t i = 0; i < e.specs.size(); ++i) {
        const OIIO::ImageSpec& want = e.specs[i];
        if (i > 0 && !in->seek_subimage(int(i), 0)) return "the written file lacks layer " + std::to_string(i + 1);
        const OIIO::ImageSpec& got = in->spec();
        if (got.width != want.width || got.height != want.height || got.nchannels != 4) return "the written file reads back as another image";
        ByteVector back(e.pixels[i].size());
        if (!in->read_image(int(i), 0, 0, 4, type, back.data())) {
            (void)in->geterror();
            return "the written file does not read back whole";
        }
        // Channels by name: a reader may list them in another order (OpenEXR sorts them).
        int order[4];
        for (int c = 0; c < 4; ++c) {
            order[c] = -1;
            for (int k = 0; k < 4; ++k)
                if (got.channel_name(k) == want.channelnames[size_t(c)]) order[c] = k;
            if (order[c] < 0) return "the written file lacks channel " + want.channelnames[size_t(c)];
        }
        const size_t valueBytes = type.size(), pixels = size_t(want.width) * size_t(want.height);
        const bool same = order[0] == 0 && order[1] == 1 && order[2] == 2 && order[3] == 3;
        if (same ? std::memcmp(back.data(), e.pixels[i].data(), back.size()) != 0 : [&] {
                for (size_t p = 0; p < pixels; ++p)
                    for (int c = 0; c < 4; ++c)
                        if (std::memcmp(&back[(4 * p + size_t(order[c])) * valueBytes], &e.pixels[i][(4 * p + size_t(c)) * valueBytes], valueBytes) != 0)
                            return true;
                return false;
            }())
            return "the written file reads back with other pixels than were written";
    }
    return "";
}

// Why a library's write by name failed, where the file says: OpenImageIO's TIFF and SGI writers
// do not pass on errno, so the file's size is held against the file-size limit and the disk's
// free space looked at. "" when neither explains it.
std::string noRoom(int fd)
{
    struct stat st {};
    struct rlimit limit {};
    if (::fstat(fd, &st) == 0 && ::getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY && uint64_t(st.st_size) + 4096 >= uint64_t(limit.rlim_cur))
        return " (the file-size limit of " + std::to_string(limit.rlim_cur) + " bytes is reached)";
    struct statvfs fsInfo {};
    if (::fstatvfs(fd, &fsInfo) == 0 && fsInfo.f_bavail == 0) return " (the disk is full)";
    return "";
}

// Writes the layers into the temporary file and checks the result, whatever the format, before
// it is renamed into place: an encoder writing through kage's checked file has every write
// checked and the file's size compared with what it wrote; any other is read back whole and
// compared with what it was given (readBackDiffers). The library opens the temporary file by
// its descriptor's name, never by its name in the folder.
void writeChecked(std::unique_ptr<OIIO::ImageOutput> out, const TempFile& tmp, const std::string& path, const FileFormat& format, OIIO::TypeDesc type,
                  const Encoded& e)
{
    const std::string name = tmp.descriptorPath();
    std::unique_ptr<CheckedFile> file;
    if (format.proxied && e.specs.size() == 1 && out->supports("ioproxy")) {
        file = std::make_unique<CheckedFile>(tmp.fd(), name);
        if (!out->set_ioproxy(file.get())) file.reset();
    }
    const auto fail = [&](std::string why) {
        out.reset();
        if (file && !file->failure().empty()) why = file->failure();
        else if (!file) why += noRoom(tmp.fd());
        (void)OIIO::geterror();
        // A library's message names the file as it was given it: the file is the output's.
        for (size_t k; (k = why.find(name)) != std::string::npos;) why.replace(k, name.size(), path);
        throw Error(path + ": cannot write image: " + why);
    };
    const bool ok = e.specs.size() > 1 ? out->open(name, int(e.specs.size()), e.specs.data()) : out->open(name, e.specs[0]);
    if (!ok) fail(out->geterror());
    for (size_t i = 0; i < e.specs.size(); ++i) {
        if (i > 0 && !out->open(name, e.specs[i], OIIO::ImageOutput::AppendSubimage)) fail(out->geterror());
        if (!out->write_image(type, e.pixels[i].data())) fail(out->geterror());
    }
    if (!out->close()) fail(out->geterror());
    out.reset();
    // OpenImageIO 2.4's SGI writer leaves the header's 80-byte image name (bytes 24 to 103)
    // uninitialised: memory of the process, different in every render of one frame. Zeroed, as
    // the format has it for an image without a name, so that a frame's file is its pixels alone.
    if (std::string(format.name) == "sgi") {
        const char zeros[80] = {};
        if (::pwrite(tmp.fd(), zeros, sizeof zeros, 24) != ssize_t(sizeof zeros)) fail(std::string("cannot clear the SGI header's name: ") + std::strerror(errno));
    }
    if (file) {
        if (!file->failure().empty()) fail(file->failure());
        struct stat st {};
        if (::fstat(tmp.fd(), &st) != 0 || int64_t(st.st_size) != file->end())
            fail("the written file holds " + std::to_string(st.st_size) + " bytes, not the " + std::to_string(file->end()) + " written");
    } else if (const std::string why = readBackDiffers(name, format, type, e); !why.empty()) {
        fail(why);
    }
}

} // namespace

namespace {
// The stage writeImage stages into on this thread (WriteStage::Scope), or null.
thread_local WriteStage* currentStage = nullptr;
} // namespace

void writeImage(const std::string& path, const std::vector<Layer>& layers, const WriteOptions& options)
{
    if (layers.empty()) throw Error(path + ": nothing to write");
    const fs::path target(path);
    const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error(path + ": output folder '" + dir.string() + "' does not exist");
    if (fs::is_directory(target, ec)) throw Error(path + ": cannot write image: a folder of that name is in the way");

    auto out = OIIO::ImageOutput::create(path);
    (void)OIIO::geterror();
    const FileFormat& format = findFormat(path, target.extension().string(), out ? out->format_name() : "");
    if (layers.size() > 1 && !out->supports("multiimage")) throw Error(path + ": several layers need a multi-part format (OpenEXR, .exr)");
    const OIIO::TypeDesc type = pickType(path, options.dataType, format);
    const std::string compression = pickCompression(path, options.compression, format);
    const std::string space = targetSpace(path, options.colourSpace, type == OIIO::TypeDesc::HALF || type == OIIO::TypeDesc::FLOAT);
    const Box2i frame = layers[0].image->frame();
    if (frame.width() <= 0 || frame.height() <= 0) throw Error(path + ": the image to write has zero size");
    const Encoded encoded = encodeLayers(path, layers, options, format, type, compression, space);

    auto tmp = std::make_unique<TempFile>(path, "cannot write image");
    writeChecked(std::move(out), *tmp, path, format, type, encoded);
    if (currentStage) currentStage->files_.push_back(std::move(tmp));
    else tmp->commit();
}

WriteStage::WriteStage() = default;
WriteStage::~WriteStage() = default;  // each TempFile not committed removes its file

void WriteStage::commit()
{
    // In order, and each one gone from the stage once renamed or failed: a failure leaves the
    // rest to the destructor, which removes them.
    for (auto& file : files_) {
        std::unique_ptr<TempFile> f = std::move(file);
        f->commit();
    }
    files_.clear();
}

WriteStage::Scope::Scope(WriteStage& stage) : outer_(currentStage) { currentStage = &stage; }
WriteStage::Scope::~Scope() { currentStage = outer_; }

} // namespace kage
