#include "core/colour.h"
#include "core/image_io.h"
#include "graph/testing.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sys/stat.h>

using namespace kage;
using namespace kage::testing;
namespace fs = std::filesystem;

namespace {

class ReadTest : public ::testing::Test {
protected:

    // An 8-bit RGBA PNG, written with OpenImageIO directly (not through kage), colour unassociated.
    void png(const std::string& name, int w, int h, std::array<unsigned char, 4> px, Box2i where)
    {
        std::vector<unsigned char> buf(size_t(w) * h * 4, 0);
        for (int y = where.y0; y < where.y1; ++y)
            for (int x = where.x0; x < where.x1; ++x)
                for (int c = 0; c < 4; ++c) buf[(size_t(y) * w + x) * 4 + c] = px[size_t(c)];
        const std::string path = (dir / name).string();
        auto out = OIIO::ImageOutput::create(path);
        OIIO::ImageSpec spec(w, h, 4, OIIO::TypeDesc::UINT8);
        spec.attribute("oiio:UnassociatedAlpha", 1);
        ASSERT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::UINT8, buf.data()) && out->close());
    }
    std::string file(const std::string& name) const { return (dir / name).string(); }

    kage::testing::TempDir tmp{"kage_read"};
    fs::path dir{tmp.path()};
};

double srgbToLinear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

} // namespace

TEST_F(ReadTest, DecodesSRGBToSceneLinearAndPremultiplies)
{
    png("a.png", 16, 8, {128, 255, 0, 128}, Box2i{0, 0, 16, 8});
    NodeHarness n("Read");
    n.set("file", file("a.png"));
    const ImagePtr img = n.evaluate();
    const double a = 128 / 255.0;
    EXPECT_NEAR(img->at(3, 3, 3), a, 1e-6);
    EXPECT_NEAR(img->at(3, 3, 0), srgbToLinear(128 / 255.0) * a, 1e-4);
    EXPECT_NEAR(img->at(3, 3, 1), 1.0 * a, 1e-4);
    EXPECT_NEAR(img->at(3, 3, 2), 0.0, 1e-6);
}

// 16-bit and alpha-less files take the same conversion from integers (colour::convert's table
// over the values) as 8-bit RGBA does above.
TEST_F(ReadTest, Decodes16BitAndRGBFilesToo)
{
    const int w = 300, h = 200;  // more pixels than one run of the parallel conversion
    for (const bool sixteen : {false, true}) {
        const std::string path = file(sixteen ? "rgb16.png" : "rgb8.png");
        const OIIO::TypeDesc type = sixteen ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
        const double top = sixteen ? 65535.0 : 255.0;
        std::vector<uint16_t> words(size_t(w) * h * 3);
        std::vector<uint8_t> bytes(words.size());
        for (size_t i = 0; i < words.size(); ++i) {
            words[i] = uint16_t((i * 977) % 65536);
            bytes[i] = uint8_t((i * 31) % 256);
        }
        auto out = OIIO::ImageOutput::create(path);
        OIIO::ImageSpec spec(w, h, 3, type);
        ASSERT_TRUE(out && out->open(path, spec) && out->write_image(type, sixteen ? (const void*)words.data() : (const void*)bytes.data()) && out->close());
        NodeHarness n("Read");
        n.set("file", path);
        const ImagePtr img = n.evaluate();
        double worst = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                for (int c = 0; c < 3; ++c) {
                    const size_t i = (size_t(y) * w + x) * 3 + size_t(c);
                    const double v = (sixteen ? words[i] : bytes[i]) / top;
                    worst = std::max(worst, std::abs(img->at(x, y, c) - srgbToLinear(v)));
                }
                ASSERT_EQ(img->at(x, y, 3), 1.0f);
            }
        EXPECT_LT(worst, 1e-5) << path;
    }
}

TEST_F(ReadTest, AColourSpaceParameterOverridesTheDefault)
{
    png("a.png", 4, 4, {128, 128, 128, 255}, Box2i{0, 0, 4, 4});
    NodeHarness n("Read");
    n.set("file", file("a.png")).set("colorspace", "linear");
    EXPECT_NEAR(n.evaluate()->at(0, 0, 0), 128 / 255.0, 1e-6);
    n.set("colorspace", "no_such_space");
    EXPECT_THROW(n.evaluate(), Error);
}

TEST_F(ReadTest, TheDataWindowIsCroppedToTheDrawing)
{
    png("a.png", 100, 50, {255, 255, 255, 255}, Box2i{10, 20, 30, 25});
    NodeHarness n("Read");
    n.set("file", file("a.png"));
    const ImagePtr img = n.evaluate();
    EXPECT_EQ(img->frame(), (Box2i{0, 0, 100, 50}));
    EXPECT_EQ(img->dataWindow(), (Box2i{10, 20, 30, 25}));
}

TEST_F(ReadTest, SequencesByEveryPatternSyntaxAndFrameOffset)
{
    for (int f = 1; f <= 3; ++f) png("walk." + std::string(f == 1 ? "0001" : f == 2 ? "0002" : "0003") + ".png", 8, 8, {255, 255, 255, 255}, Box2i{f, 0, f + 1, 1});
    for (const std::string pattern : {"walk.####.png", "walk.%04d.png", "walk.@@@@.png"}) {
        NodeHarness n("Read");
        n.set("file", file(pattern));
        EXPECT_EQ(n.evaluate(2)->dataWindow(), (Box2i{2, 0, 3, 1})) << pattern;
        n.set("frame_offset", 1.0);  // shot frame 2 shows file frame 3
        EXPECT_EQ(n.evaluate(2)->dataWindow(), (Box2i{3, 0, 4, 1})) << pattern;
    }
}

TEST_F(ReadTest, MissingFramePolicies)
{
    png("s.0001.png", 8, 8, {255, 0, 0, 255}, Box2i{1, 1, 2, 2});
    png("s.0003.png", 8, 8, {255, 0, 0, 255}, Box2i{3, 3, 4, 4});
    NodeHarness n("Read");
    n.set("file", file("s.####.png"));
    try {
        n.evaluate(2);
        FAIL() << "frame 2 is missing";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("missing frame 2"), std::string::npos) << m;
        EXPECT_NE(m.find("s.0002.png"), std::string::npos) << m;
    }
    n.set("missing", "hold");
    EXPECT_EQ(n.evaluate(2)->dataWindow(), (Box2i{1, 1, 2, 2}));
    EXPECT_EQ(n.evaluate(9)->dataWindow(), (Box2i{3, 3, 4, 4}));
    EXPECT_EQ(n.evaluate(0)->dataWindow(), (Box2i{1, 1, 2, 2}));  // before the sequence: its first frame
    n.set("missing", "black");
    const ImagePtr black = n.evaluate(2);
    EXPECT_TRUE(black->dataWindow().empty());
    EXPECT_EQ(black->frame(), (Box2i{0, 0, 8, 8}));
}

TEST_F(ReadTest, EqualFilesHashEquallyAndAnEditedFileHashesAnew)
{
    png("a.png", 8, 8, {10, 20, 30, 255}, Box2i{0, 0, 8, 8});
    png("b.png", 8, 8, {10, 20, 30, 255}, Box2i{0, 0, 8, 8});
    NodeHarness a("Read"), b("Read");
    a.set("file", file("a.png"));
    b.set("file", file("b.png"));
    EXPECT_EQ(a.hash(), b.hash());
    const Hash before = a.hash();
    png("a.png", 8, 8, {10, 20, 31, 255}, Box2i{0, 0, 8, 8});
    fs::last_write_time(file("a.png"), fs::last_write_time(file("a.png")) + std::chrono::seconds(2));
    EXPECT_NE(a.hash(), before);
}

TEST_F(ReadTest, AnUnreadableFileIsAnErrorNamingIt)
{
    std::ofstream(file("junk.png")) << "this is not a png";
    NodeHarness n("Read");
    n.set("file", file("junk.png"));
    try {
        n.evaluate();
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("junk.png"), std::string::npos) << e.what();
    }
    n.set("file", file("none.png"));
    EXPECT_THROW(n.evaluate(), Error);
}

// A JPEG whose Photoshop APP13 segment claims an IPTC block longer than itself (found by the
// fuzzer: OpenImageIO 2.4 reads past the segment) is refused before OpenImageIO sees it; a
// well-formed JPEG with IPTC data still reads.
TEST_F(ReadTest, AJpegWhoseIptcDataOverrunsItsSegmentIsRefused)
{
    std::ifstream in(fs::path(KAGE_SOURCE_DIR) / "tests/fuzz/corpus/read_image/48b4e5e082b08e82bbfc3b57e4f9300db86abd57", std::ios::binary);
    const std::string entry((std::istreambuf_iterator<char>(in)), {});
    ASSERT_GT(entry.size(), 100u);
    std::ofstream(file("iptc.jpg"), std::ios::binary) << entry.substr(1);  // the corpus's first byte picks the extension
    kage::testing::NodeHarness read("Read");
    read.set("file", "\"" + file("iptc.jpg") + "\"");
    const std::string msg = errorMessage([&] { read.evaluate(); });
    EXPECT_NE(msg.find("iptc.jpg: cannot read image: corrupt JPEG: the APP13 segment at byte 246 holds a resource block of 77 bytes"), std::string::npos) << msg;
    // The same overrun after stray bytes between two segments, which libjpeg skips to find the
    // APP13 (the fuzzer's second find): the walk finds markers as libjpeg does.
    std::ifstream in2(fs::path(KAGE_SOURCE_DIR) / "tests/fuzz/corpus/read_image/a206828ca32cb6e92751390e62cfea40f4457c47", std::ios::binary);
    const std::string entry2((std::istreambuf_iterator<char>(in2)), {});
    ASSERT_GT(entry2.size(), 100u);
    std::ofstream(file("iptc2.jpg"), std::ios::binary) << entry2.substr(1);
    read.set("file", "\"" + file("iptc2.jpg") + "\"");
    const std::string msg2 = errorMessage([&] { read.evaluate(); });
    EXPECT_NE(msg2.find("iptc2.jpg: cannot read image: corrupt JPEG: the APP13 segment at byte 370 holds a resource block of 77 bytes"), std::string::npos) << msg2;

    const std::string good = file("good.jpg");
    auto out = OIIO::ImageOutput::create(good);
    OIIO::ImageSpec spec(8, 6, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("IPTC:Caption", "a caption long enough to fill a record");
    std::vector<unsigned char> px(8 * 6 * 3, 128);
    ASSERT_TRUE(out && out->open(good, spec) && out->write_image(OIIO::TypeDesc::UINT8, px.data()) && out->close());
    kage::testing::NodeHarness ok("Read");
    ok.set("file", "\"" + good + "\"");
    EXPECT_EQ(ok.evaluate()->frameWidth(), 8);

    // A resource block that is sound as Photoshop lays it out (a four-character name, an empty
    // block), but OpenImageIO reads a two-byte name and takes the IPTC size from the name's last
    // bytes: 65280 bytes, past the segment. Refused as OpenImageIO would read it.
    std::ifstream goodIn(good, std::ios::binary);
    const std::string jpeg((std::istreambuf_iterator<char>(goodIn)), {});
    const std::string app13 = std::string("\xff\xed\x00\x20Photoshop 3.0\0", 18) + "8BIM" + std::string("\x04\x04\x04" "ab\xff\xff" "\x00" "\x00\x00\x00\x00", 12);
    std::ofstream(file("iptc3.jpg"), std::ios::binary) << jpeg.substr(0, 2) + app13 + jpeg.substr(2);
    read.set("file", "\"" + file("iptc3.jpg") + "\"");
    const std::string msg3 = errorMessage([&] { read.evaluate(); });
    EXPECT_NE(msg3.find("iptc3.jpg: cannot read image: corrupt JPEG: the APP13 segment at byte 2 holds an IPTC block of 65280 bytes with 4 left"), std::string::npos) << msg3;
}

// A 3 x 2 CMYK TIFF of 8 bits, uncompressed, with no InkSet tag (so CMYK), in one strip or in a
// 16 x 16 tile; every pixel C = 0, M = 255, Y = 0, K = 0: magenta. Made by hand: OpenImageIO's
// writer marks its CMYK files with an InkSet its reader does not convert.
std::string cmykTiff(bool tiled)
{
    const auto le16 = [](uint16_t v) { return std::string{char(v & 0xff), char(v >> 8)}; };
    const auto le32 = [&](uint32_t v) { return le16(uint16_t(v & 0xffff)) + le16(uint16_t(v >> 16)); };
    const uint32_t pixelBytes = tiled ? 16 * 16 * 4 : 3 * 2 * 4;
    std::string pixels;
    for (uint32_t k = 0; k < pixelBytes / 4; ++k) pixels += std::string("\x00\xff\x00\x00", 4);
    struct Entry {
        uint16_t tag, type;
        uint32_t count, value;
    };
    const uint32_t bits = 8 + pixelBytes;  // where the four BitsPerSample values go
    std::vector<Entry> e{{256, 3, 1, 3}, {257, 3, 1, 2}, {258, 3, 4, bits}, {259, 3, 1, 1}, {262, 3, 1, 5}};
    if (tiled)
        e.insert(e.end(), {{277, 3, 1, 4}, {284, 3, 1, 1}, {322, 3, 1, 16}, {323, 3, 1, 16}, {324, 4, 1, 8}, {325, 4, 1, pixelBytes}});
    else
        e.insert(e.end(), {{273, 4, 1, 8}, {277, 3, 1, 4}, {278, 3, 1, 2}, {279, 4, 1, pixelBytes}, {284, 3, 1, 1}});
    std::string t = "II" + le16(42) + le32(bits + 8) + pixels + le16(8) + le16(8) + le16(8) + le16(8) + le16(uint16_t(e.size()));
    for (const Entry& x : e) t += le16(x.tag) + le16(x.type) + le32(x.count) + (x.type == 3 && x.count == 1 ? le16(uint16_t(x.value)) + le16(0) : le32(x.value));
    return t + le32(0);
}

// Decoding a tiled CMYK TIFF, OpenImageIO 2.4 writes past the end of a heap buffer (found by
// fuzz_read_image; ASan sees the heap corrupted): such a file is refused before a pixel is
// decoded. The same picture in strips reads, converted to RGB.
TEST_F(ReadTest, ATiledCmykTiffIsRefusedAndOneInStripsReads)
{
    // The fuzzer's seed of this case is this file.
    std::ifstream seed(fs::path(KAGE_SOURCE_DIR) / "tests/fuzz/corpus/read_image/tiff-cmyk-tiled", std::ios::binary);
    EXPECT_EQ(std::string((std::istreambuf_iterator<char>(seed)), {}), "\x01" + cmykTiff(true));  // the first byte picks .tif
    std::ofstream(file("tiled.tif"), std::ios::binary) << cmykTiff(true);
    kage::testing::NodeHarness read("Read");
    read.set("file", "\"" + file("tiled.tif") + "\"");
    const std::string msg = errorMessage([&] { read.evaluate(); });
    EXPECT_NE(msg.find("tiled.tif: cannot read image: a tiled CMYK TIFF (OpenImageIO 2.4 overruns its buffer decoding one): save it in strips, or as RGB"),
              std::string::npos)
        << msg;

    std::ofstream(file("strips.tif"), std::ios::binary) << cmykTiff(false);
    kage::testing::NodeHarness ok("Read");
    ok.set("file", "\"" + file("strips.tif") + "\"");
    const auto img = ok.evaluate();
    ASSERT_EQ(img->frameWidth(), 3);
    ASSERT_EQ(img->frameHeight(), 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) {
            const float* p = img->pixel(x, y);
            EXPECT_NEAR(p[0], 1.0f, 1e-3f);
            EXPECT_NEAR(p[1], 0.0f, 1e-3f);
            EXPECT_NEAR(p[2], 1.0f, 1e-3f);
            EXPECT_NEAR(p[3], 1.0f, 1e-3f);
        }
}

// With missing: black a held frame only gives the frame's size, but it is a file like any other:
// a FIFO (which would block OpenImageIO), a folder, junk bytes and a JPEG whose IPTC block overruns
// its segment (the header walk stops it) fail at the held frame exactly as a plain read of that
// frame does.
TEST_F(ReadTest, AHeldFrameUnderMissingBlackFailsAsAPlainReadOfItDoes)
{
    std::ifstream corpus(fs::path(KAGE_SOURCE_DIR) / "tests/fuzz/corpus/read_image/48b4e5e082b08e82bbfc3b57e4f9300db86abd57", std::ios::binary);
    const std::string iptc((std::istreambuf_iterator<char>(corpus)), {});
    ASSERT_GT(iptc.size(), 100u);
    struct Bad {
        std::string name, expected;
        std::function<void(const std::string&)> make;
    };
    const std::vector<Bad> cases = {
        {"fifo.0001.png", "cannot read image: not a regular file", [](const std::string& p) { ASSERT_EQ(::mkfifo(p.c_str(), 0644), 0); }},
        {"folder.0001.png", "cannot read image: it is a folder", [](const std::string& p) { fs::create_directory(p); }},
        {"junk.0001.png", "cannot read image:", [](const std::string& p) { std::ofstream(p) << "this is not a png"; }},
        {"iptc.0001.jpg", "cannot read image: corrupt JPEG: the APP13 segment",
         [&](const std::string& p) { std::ofstream(p, std::ios::binary) << iptc.substr(1); }},
    };
    const auto afterWhere = [](const std::string& m) { return m.substr(std::min(m.size(), m.find(": ") + 2)); };
    for (const Bad& c : cases) {
        c.make(file(c.name));
        NodeHarness n("Read");
        n.set("file", file(c.name.substr(0, c.name.find('.')) + ".####" + c.name.substr(c.name.rfind('.'))));
        const std::string plain = errorMessage([&] { n.evaluate(1); });
        EXPECT_NE(plain.find(c.name + ": " + c.expected), std::string::npos) << plain;
        n.set("missing", "black");
        const std::string held = errorMessage([&] { n.evaluate(2); });
        EXPECT_EQ(held.substr(0, held.find(": ")), "node 'subject' at frame 2") << held;
        EXPECT_EQ(afterWhere(held), afterWhere(plain)) << c.name;
    }
}

// ---- Layers ---------------------------------------------------------------------------------------

namespace {

// A premultiplied picture that differs at every pixel and in every channel, seeded per layer.
Image pattern(int w, int h, int seed)
{
    Image img(Box2i{0, 0, w, h}, Box2i{0, 0, w, h});
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = img.pixel(x, y);
            p[3] = float((x * 7 + y * 3 + seed * 11) % 17) / 16.0f;
            for (int c = 0; c < 3; ++c) p[c] = p[3] * float((x + 2 * y + 5 * c + seed) % 13) / 12.0f;
        }
    return img;
}

// The value a test file written by the helpers below holds at (x, y) in channel c: exact in half.
float value(int x, int y, int c) { return float((x * 3 + y * 5 + c * 7) % 64) / 64.0f; }

// An OpenEXR written with OpenImageIO (not kage), float, `channels` named as given, each holding
// value(x, y, its index), tagged scene-linear so that Read converts nothing.
void writeExr(const std::string& path, int w, int h, const std::vector<std::string>& channels, int tile = 0, Box2i data = {},
              const std::vector<std::string>& views = {})
{
    if (data.empty()) data = {0, 0, w, h};
    OIIO::ImageSpec spec(data.width(), data.height(), int(channels.size()), OIIO::TypeDesc::FLOAT);
    spec.x = data.x0, spec.y = data.y0, spec.full_width = w, spec.full_height = h;
    spec.channelnames = channels;
    spec.alpha_channel = -1;
    spec.tile_width = spec.tile_height = tile;
    spec.attribute("compression", "zip");
    spec.attribute("oiio:ColorSpace", colour::sceneLinear());
    std::vector<OIIO::ustring> names(views.begin(), views.end());
    if (!views.empty()) spec.attribute("multiView", OIIO::TypeDesc(OIIO::TypeDesc::STRING, int(views.size())), names.data());
    std::vector<float> px(size_t(data.width()) * size_t(data.height()) * channels.size());
    for (int y = 0; y < data.height(); ++y)
        for (int x = 0; x < data.width(); ++x)
            for (size_t c = 0; c < channels.size(); ++c) px[(size_t(y) * size_t(data.width()) + size_t(x)) * channels.size() + c] = value(x + data.x0, y + data.y0, int(c));
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, px.data()) && out->close()) << OIIO::geterror();
}

// What Read gives for channels (r, g, b, a) of a file written by writeExr (-1: none; alpha 1).
Image expected(int w, int h, std::array<int, 4> rgba)
{
    Image img(Box2i{0, 0, w, h}, Box2i{0, 0, w, h});
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 4; ++c) img.pixel(x, y)[c] = rgba[size_t(c)] >= 0 ? value(x, y, rgba[size_t(c)]) : 1.0f;
    return img;
}

// 16-bit TIFF pages with names. OpenImageIO 2.4 reads a page's PageName (as "tiff:PageName") but
// does not write it: the pages are written with a DocumentName, whose tag (269) is then renamed
// PageName's (285) in every directory.
void writeTiffPages(const std::string& path, const std::vector<std::pair<std::string, Image>>& pages)
{
    std::vector<OIIO::ImageSpec> specs;
    for (const auto& [name, img] : pages) {
        specs.emplace_back(img.frameWidth(), img.frameHeight(), 4, OIIO::TypeDesc::UINT16);
        if (!name.empty()) specs.back().attribute("DocumentName", name);
    }
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->open(path, int(specs.size()), specs.data()));
    for (size_t i = 0; i < pages.size(); ++i) {
        if (i > 0) {
            ASSERT_TRUE(out->open(path, specs[i], OIIO::ImageOutput::AppendSubimage));
        }
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pages[i].second.data()));
    }
    ASSERT_TRUE(out->close());
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    const auto u16 = [&](uint32_t at) { unsigned char b[2]; f.seekg(at); f.read(reinterpret_cast<char*>(b), 2); return uint32_t(b[0] | b[1] << 8); };
    const auto u32 = [&](uint32_t at) { return u16(at) | u16(at + 2) << 16; };
    ASSERT_EQ(u16(0), 0x4949u);  // little-endian, as OpenImageIO writes here
    for (uint32_t ifd = u32(4); ifd != 0; ifd = u32(ifd + 2 + 12 * u16(ifd)))
        for (uint32_t e = 0, n = u16(ifd); e < n; ++e)
            if (u16(ifd + 2 + 12 * e) == 269) {
                f.seekp(ifd + 2 + 12 * e);
                f.write("\x1d\x01", 2);
            }
}

} // namespace

// kage's own layers.exr: each part read back by name, to the bit (float, read as scene-linear:
// nothing is converted either way; OpenImageIO reports every OpenEXR as "Linear", which is not the
// config's scene-linear name, and would cost an identity conversion's rounding).
TEST_F(ReadTest, EachPartOfAMultiPartFileWrittenByWriteReadsBackExactly)
{
    const std::vector<std::string> names = {"character", "shadow", "preview"};
    NodeHarness w("Write");
    for (int k = 0; k < 3; ++k) w.input(k == 0 ? "in" : "in" + std::to_string(k + 1), pattern(32, 24, k));
    w.set("file", "layers.0001.exr").set("layers", "character,shadow,preview").set("data_type", "float");
    w.execute(1, dir.string());
    NodeHarness r("Read");
    r.set("file", file("layers.####.exr")).set("colorspace", colour::sceneLinear());
    std::set<Hash> hashes;
    for (int k = 0; k < 3; ++k) {
        r.set("layer", names[size_t(k)]);
        const ImagePtr img = r.evaluate();
        EXPECT_EQ(img->frame(), (Box2i{0, 0, 32, 24}));
        EXPECT_EQ(compare(*img, pattern(32, 24, k)).maxAbs, 0.0) << names[size_t(k)];
        hashes.insert(r.hash());
    }
    EXPECT_EQ(hashes.size(), 3u);  // the layer is in the hash
    r.set("layer", "");  // the plain read, as before layers: the first part
    EXPECT_EQ(compare(*r.evaluate(), pattern(32, 24, 0)).maxAbs, 0.0);
}

// One part holding several layers, as Blender and Nuke write them: <layer>.R, ..., and with a
// multiView header <layer>.<view>.R for a view other than the default (the first) one.
TEST_F(ReadTest, TheLayersOfASinglePartExrByTheirChannelNames)
{
    const std::vector<std::string> passes = {"R", "G", "B", "A", "diffuse.R", "diffuse.G", "diffuse.B", "diffuse.A", "specular.R", "specular.G", "specular.B", "depth.Z"};
    writeExr(file("passes.exr"), 32, 24, passes);
    NodeHarness r("Read");
    r.set("file", file("passes.exr")).set("colorspace", colour::sceneLinear());
    // The channels as written (OpenEXR stores them sorted, OpenImageIO reorders them again).
    std::vector<std::string> written = passes;
    const auto at = [&](const std::string& n) { return int(std::find(written.begin(), written.end(), n) - written.begin()); };
    const struct {
        std::string layer;
        std::array<int, 4> rgba;
    } cases[] = {{"", {at("R"), at("G"), at("B"), at("A")}},
                 {"diffuse", {at("diffuse.R"), at("diffuse.G"), at("diffuse.B"), at("diffuse.A")}},
                 {"specular", {at("specular.R"), at("specular.G"), at("specular.B"), -1}},
                 {"depth", {at("depth.Z"), at("depth.Z"), at("depth.Z"), -1}}};  // one channel: grey, opaque
    for (const auto& c : cases) {
        r.set("layer", c.layer);
        EXPECT_EQ(compare(*r.evaluate(), expected(32, 24, c.rgba)).maxAbs, 0.0) << c.layer;
    }

    written = {"R", "G", "B", "A", "right.R", "right.G", "right.B", "right.A", "diffuse.R", "diffuse.G", "diffuse.B", "diffuse.right.R", "diffuse.right.G", "diffuse.right.B"};
    writeExr(file("stereo.exr"), 32, 24, written, 0, {}, {"left", "right"});
    r.set("file", file("stereo.exr"));
    r.set("layer", "right");
    EXPECT_EQ(compare(*r.evaluate(), expected(32, 24, {at("right.R"), at("right.G"), at("right.B"), at("right.A")})).maxAbs, 0.0);
    r.set("layer", "diffuse");
    EXPECT_EQ(compare(*r.evaluate(), expected(32, 24, {at("diffuse.R"), at("diffuse.G"), at("diffuse.B"), -1})).maxAbs, 0.0);
    r.set("layer", "diffuse.right");
    EXPECT_EQ(compare(*r.evaluate(), expected(32, 24, {at("diffuse.right.R"), at("diffuse.right.G"), at("diffuse.right.B"), -1})).maxAbs, 0.0);
}

// OpenImageIO cannot write a PSD, whose layers it reads as named subimages: a TIFF of named pages
// (subimages as well) stands in. Each page reads as the same pixels written alone.
TEST_F(ReadTest, ASubimageOfALayeredFileByItsName)
{
    const Image bg = pattern(32, 24, 1), fg = pattern(32, 24, 2);
    writeTiffPages(file("pages.tif"), {{"bg", bg}, {"fg", fg}});
    writeTiffPages(file("bg.tif"), {{"", bg}});
    writeTiffPages(file("fg.tif"), {{"", fg}});
    NodeHarness pages("Read"), alone("Read");
    pages.set("file", file("pages.tif"));
    for (const std::string page : {"bg", "fg"}) {
        pages.set("layer", page);
        alone.set("file", file(page + ".tif"));
        EXPECT_EQ(compare(*pages.evaluate(), *alone.evaluate()).maxAbs, 0.0) << page;
    }
    EXPECT_GT(compare(*pages.evaluate(), *NodeHarness("Read").set("file", file("bg.tif")).evaluate()).maxAbs, 0.1);
}

TEST_F(ReadTest, AMissingLayerIsAnErrorListingTheLayersFound)
{
    NodeHarness w("Write");
    w.input("in", pattern(8, 4, 0)).input("in2", pattern(8, 4, 1)).set("file", "layers.exr").set("layers", "character,shadow");
    w.execute(1, dir.string());
    NodeHarness r("Read");
    r.set("file", file("layers.exr")).set("layer", "fog");
    EXPECT_EQ(errorMessage([&] { r.evaluate(); }),
              "node 'subject' at frame 1: " + file("layers.exr") + ": no layer 'fog': its layers are character (R, G, B, A), shadow (R, G, B, A)");
    writeExr(file("passes.exr"), 8, 4, {"R", "G", "B", "A", "diffuse.R", "diffuse.G", "diffuse.B", "depth.Z"});
    r.set("file", file("passes.exr"));
    const std::string m = errorMessage([&] { r.evaluate(); });
    EXPECT_NE(m.find("passes.exr: no layer 'fog': its layers are \"\" (R, G, B, A), depth (Z), diffuse (R, G, B)"), std::string::npos) << m;
}

// ---- Regions ----------------------------------------------------------------------------------------

namespace {

// A 16-bit TIFF of value() in RGBA, `rowsPerStrip` rows a strip.
void writeTiff(const std::string& path, int w, int h, int rowsPerStrip)
{
    OIIO::ImageSpec spec(w, h, 4, OIIO::TypeDesc::UINT16);
    spec.attribute("tiff:RowsPerStrip", rowsPerStrip);
    std::vector<float> px(size_t(w) * size_t(h) * 4);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 4; ++c) px[(size_t(y) * size_t(w) + size_t(x)) * 4 + size_t(c)] = value(x, y, c);
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, px.data()) && out->close());
}

long long rowsDecodedBy(const std::function<void()>& f)
{
    const long long before = readStats().rows;
    f();
    return readStats().rows - before;
}

} // namespace

// A 100-row band of a 1000-row file decodes the blocks covering it (OpenEXR's zip: 16 rows a
// chunk; the TIFF: 16 rows a strip), so at most 100 + 2 blocks, and is the whole read's there.
TEST_F(ReadTest, ABandOfAScanlineFileDecodesOnlyTheBlocksCoveringIt)
{
    writeExr(file("tall.exr"), 16, 1000, {"R", "G", "B", "A"});
    writeTiff(file("tall.tif"), 16, 1000, 16);
    const Box2i band{0, 450, 16, 550};
    for (const std::string name : {"tall.exr", "tall.tif"}) {
        NodeHarness part("Read"), whole("Read");
        part.set("file", file(name));
        whole.set("file", file(name));
        ImagePtr img;
        const long long rows = rowsDecodedBy([&] { img = part.evaluateRegion(band); });
        EXPECT_GE(rows, 100) << name;
        EXPECT_LE(rows, 100 + 2 * 16) << name;
        EXPECT_TRUE(band.contains(img->dataWindow())) << name;
        const ImagePtr all = whole.evaluate();
        EXPECT_EQ(compare(*img, all->windowed(intersect(all->dataWindow(), band))).maxAbs, 0.0) << name;
    }
}

// A tiled OpenEXR decodes the tiles under the region: 32 x 32 tiles, the region [40, 80) x
// [70, 130) lies on tile columns 1-2 and tile rows 2-4, 64 x 96 pixels.
TEST_F(ReadTest, ARegionOfATiledExrDecodesTheTilesUnderIt)
{
    writeExr(file("tiled.exr"), 128, 256, {"R", "G", "B", "A"}, 32);
    NodeHarness part("Read"), whole("Read");
    part.set("file", file("tiled.exr"));
    whole.set("file", file("tiled.exr"));
    const Box2i region{40, 70, 80, 130};
    const ReadStats before = readStats();
    const ImagePtr img = part.evaluateRegion(region);
    EXPECT_EQ(readStats().pixels - before.pixels, 64 * 96);
    EXPECT_EQ(img->dataWindow(), region);
    const ImagePtr all = whole.evaluate();
    EXPECT_EQ(compare(*img, all->windowed(region)).maxAbs, 0.0);
}

// A pan: a region moved 40 pixels right of one read before decodes only the tiles under the
// part it had not read (tile columns 5 and 6 of 32, rows 2-4), and gives what a fresh read of
// the moved region gives.
TEST_F(ReadTest, ARegionMovedAcrossATiledExrDecodesOnlyTheTilesItAdds)
{
    writeExr(file("tiled.exr"), 256, 256, {"R", "G", "B", "A"}, 32);
    NodeHarness n("Read"), fresh("Read");
    n.set("file", file("tiled.exr"));
    fresh.set("file", file("tiled.exr"));
    (void)n.evaluateRegion({40, 70, 160, 130});
    const Box2i moved{80, 70, 200, 130};
    const ReadStats before = readStats();
    const ImagePtr img = n.evaluateRegion(moved);
    EXPECT_EQ(readStats().pixels - before.pixels, 64 * 96);
    EXPECT_EQ(img->dataWindow(), moved);
    EXPECT_EQ(n.computeCount(), 2);
    EXPECT_EQ(compare(*img, *fresh.evaluateRegion(moved)).maxAbs, 0.0);
}

// PNG has no random access to its rows: it is decoded whole, and that result serves every later
// region without another read.
TEST_F(ReadTest, APngIsDecodedWholeAndServesEveryRegion)
{
    png("a.png", 40, 30, {200, 100, 50, 255}, Box2i{5, 5, 35, 25});
    NodeHarness n("Read");
    n.set("file", file("a.png"));
    EXPECT_EQ(rowsDecodedBy([&] { n.evaluateRegion({10, 10, 20, 12}); }), 30);
    EXPECT_EQ(rowsDecodedBy([&] { n.evaluateRegion({0, 0, 40, 30}); n.evaluate(1, 8); }), 0);
    EXPECT_EQ(n.computeCount(), 1);
}

// A proxy read of a region reads the full-resolution rows under it (the region times the factor)
// and box-filters them as the whole proxy read does.
TEST_F(ReadTest, AProxyRegionReadsTheFullResolutionRowsUnderIt)
{
    writeExr(file("tall.exr"), 16, 1000, {"R", "G", "B", "A"});
    NodeHarness part("Read"), whole("Read");
    part.set("file", file("tall.exr")).proxy(2);
    whole.set("file", file("tall.exr")).proxy(2);
    const Box2i region{0, 200, 8, 250};  // full-resolution rows 400-500
    ImagePtr img;
    const long long rows = rowsDecodedBy([&] { img = part.evaluateRegion(region); });
    EXPECT_GE(rows, 100);
    EXPECT_LE(rows, 100 + 2 * 16);
    EXPECT_EQ(img->frame(), (Box2i{0, 0, 8, 500}));
    EXPECT_EQ(compare(*img, whole.evaluate()->windowed(region)).maxAbs, 0.0);
}

// Beyond the file's data window there is nothing to decode: the region is zeros.
TEST_F(ReadTest, ARegionBeyondTheDataWindowIsZeros)
{
    writeExr(file("small.exr"), 64, 48, {"R", "G", "B", "A"}, 0, {8, 4, 56, 44});
    NodeHarness n("Read");
    n.set("file", file("small.exr"));
    ImagePtr img;
    EXPECT_EQ(rowsDecodedBy([&] { img = n.evaluateRegion({-30, -20, 8, 4}); }), 0);
    EXPECT_TRUE(img->dataWindow().empty());
    EXPECT_EQ(img->frame(), (Box2i{0, 0, 64, 48}));
}

// The region test's checks (tests/nodes/regions_test.cpp leaves Read to this file), for each
// format: a part of the output is the whole picture's there, to the bit; the data window keeps to
// the region where only the region is decoded; a whole read serves every later region, a part
// read does not serve a larger one.
TEST_F(ReadTest, APartOfTheOutputIsTheSameAsInTheWholePicture)
{
    writeExr(file("scan.exr"), 64, 48, {"R", "G", "B", "A"}, 0, {8, 4, 56, 44});
    writeExr(file("tile.exr"), 64, 48, {"R", "G", "B", "A"}, 16, {8, 4, 56, 44});
    writeTiff(file("strips.tif"), 64, 48, 8);
    png("plate.png", 64, 48, {200, 100, 50, 160}, Box2i{8, 4, 56, 44});
    const std::vector<Box2i> regions = {{20, 14, 36, 30}, {2, 2, 21, 17}, {50, 36, 72, 56}, {0, 23, 64, 24}, {-30, -20, -10, -5}};
    for (const std::string name : {"scan.exr", "tile.exr", "strips.tif", "plate.png"}) {
        const bool partial = name != "plate.png";
        NodeHarness whole("Read");
        whole.set("file", file(name));
        const ImagePtr all = whole.evaluate(1, 32);
        for (const Box2i& r : regions) {
            NodeHarness part("Read");
            part.set("file", file(name));
            const ImagePtr img = part.evaluateRegion(r);
            EXPECT_EQ(img->frame(), all->frame()) << name;
            double worst = 0;
            for (int y = r.y0; y < r.y1; ++y)
                for (int x = r.x0; x < r.x1; ++x)
                    for (int c = 0; c < 4; ++c) worst = std::max(worst, double(std::abs(img->at(x, y, c) - all->at(x, y, c))));
            EXPECT_EQ(worst, 0.0) << name << " over [" << r.x0 << ", " << r.y0 << ", " << r.x1 << ", " << r.y1 << ")";
            if (partial) {
                EXPECT_TRUE(r.contains(img->dataWindow())) << name;
            }
            (void)part.evaluateRegion(r.height() > 2 ? Box2i{r.x0 + 1, r.y0 + 1, r.x1 - 1, r.y1 - 1} : Box2i{r.x0 + 1, r.y0, r.x1 - 1, r.y1});
            EXPECT_EQ(part.computeCount(), 1) << name << ": the region's result serves a smaller one";
            (void)part.evaluate(1, 8);
            EXPECT_EQ(part.computeCount(), partial ? 2 : 1) << name;
        }
        (void)whole.evaluateRegion({10, 10, 30, 30});
        (void)whole.evaluate(1, 64);
        EXPECT_EQ(whole.computeCount(), 1) << name << ": a whole read serves every region";
    }
}

// The partial path keeps the whole read's guards: rows past the end of a truncated file fail as
// the whole read does, naming the file.
TEST_F(ReadTest, ARegionOfATruncatedFileFailsAsTheWholeReadDoes)
{
    writeExr(file("full.exr"), 16, 1000, {"R", "G", "B", "A"});
    std::ifstream in(file("full.exr"), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(file("cut.exr"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    NodeHarness n("Read");
    n.set("file", file("cut.exr"));
    const std::string m = errorMessage([&] { n.evaluateRegion({0, 900, 16, 950}); });
    EXPECT_NE(m.find("cut.exr: cannot read image"), std::string::npos) << m;
}

// A proxy read box-filters each band as the file decodes, never holding the full resolution: the
// result is downsample() of the full read to the bit, for every format and layout, odd sizes and a
// data window reaching outside the frame included.
TEST_F(ReadTest, AProxyReadIsTheFullReadDownsampledToTheBit)
{
    png("odd.png", 37, 23, {200, 100, 50, 128}, Box2i{3, 2, 31, 21});
    writeExr(file("scan.exr"), 61, 45, {"R", "G", "B", "A"});
    writeExr(file("tiled.exr"), 70, 50, {"R", "G", "B", "A"}, 16);
    writeExr(file("over.exr"), 40, 30, {"R", "G", "B", "A"}, 0, {-5, -3, 43, 29});
    writeTiff(file("strips.tif"), 33, 70, 16);
    for (const std::string name : {"odd.png", "scan.exr", "tiled.exr", "over.exr", "strips.tif"})
        for (int f : {2, 3, 4}) {
            ReadRequest request;
            request.proxy = f;
            const Image small = readImage(file(name), request);
            const Image expected = downsample(readImage(file(name)), f);
            EXPECT_EQ(small.frame(), expected.frame()) << name << " at " << f;
            EXPECT_EQ(small.dataWindow(), expected.dataWindow()) << name << " at " << f;
            EXPECT_EQ(compare(small, expected).maxAbs, 0.0) << name << " at " << f;
        }
    ReadRequest bad;
    bad.proxy = 0;
    EXPECT_NE(errorMessage([&] { readImage(file("odd.png"), bad); }).find("a proxy factor of 0 (1 to 64)"), std::string::npos);
}
