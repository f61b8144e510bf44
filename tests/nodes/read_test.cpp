#include "graph/testing.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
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
