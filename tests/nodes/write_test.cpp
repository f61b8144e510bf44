#include "core/colour.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace kage;
using namespace kage::testing;
namespace fs = std::filesystem;

namespace {

class WriteTest : public ::testing::Test {
protected:
    size_t fileCount() const
    {
        size_t n = 0;
        for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
        return n;
    }
    kage::testing::TempDir tmp{"kage_write"};
    fs::path dir{tmp.path()};
};

double linearToSrgb(double v) { return v <= 0.0031308 ? v * 12.92 : 1.055 * std::pow(v, 1 / 2.4) - 0.055; }

} // namespace

TEST_F(WriteTest, PngIsSRGBUnassociatedAndRoundTripsThroughRead)
{
    const Image img = filled(16, 8, Box2i{2, 2, 6, 6}, 0.1f, 0.2f, 0.3f, 0.5f);  // premultiplied
    NodeHarness w("Write");
    w.input("in", img).set("file", "out.####.png");
    w.execute(7, dir.string());
    const std::string path = (dir / "out.0007.png").string();
    ASSERT_TRUE(fs::exists(path));
    // The file holds unassociated sRGB: colour 0.2 / 0.5 = 0.4 linear.
    OIIO::ImageSpec raw;
    raw.attribute("oiio:UnassociatedAlpha", 1);  // the bytes as stored, not premultiplied on read
    auto in = OIIO::ImageInput::open(path, &raw);
    ASSERT_TRUE(in);
    std::vector<unsigned char> px(16 * 8 * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, px.data()));
    const unsigned char* p = &px[(2 * 16 + 3) * 4];
    EXPECT_NEAR(p[1], std::lround(255 * linearToSrgb(0.4)), 1);
    EXPECT_NEAR(p[3], 128, 1);
    EXPECT_EQ(px[3], 0);  // outside the data window: transparent
    // And Read brings it back within 8-bit precision.
    NodeHarness r("Read");
    r.set("file", path);
    const ImagePtr back = r.evaluate();
    EXPECT_NEAR(back->at(3, 2, 1), 0.2, 0.01);
    EXPECT_NEAR(back->at(3, 2, 3), 0.5, 0.01);
}

TEST_F(WriteTest, SeveralLayersMakeOneMultiPartExrWithNukeChannelNames)
{
    const Image a = filled(8, 4, Box2i{0, 0, 8, 4}, 0.25f, 0.5f, 1.0f, 1.0f);
    const Image b = filled(8, 4, Box2i{1, 1, 2, 2}, 0.0f, 0.0f, 0.0f, 0.5f);
    NodeHarness w("Write");
    w.input("in", a).input("in2", b).set("file", "layers.exr").set("layers", "character,shadow");
    w.execute(1, dir.string());
    auto in = OIIO::ImageInput::open((dir / "layers.exr").string());
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().channelnames, (std::vector<std::string>{"character.R", "character.G", "character.B", "character.A"}));
    EXPECT_EQ(in->spec().get_string_attribute("name"), "character");
    ASSERT_TRUE(in->seek_subimage(1, 0));
    EXPECT_EQ(in->spec().get_string_attribute("name"), "shadow");
    std::vector<float> px(8 * 4 * 4);
    ASSERT_TRUE(in->read_image(1, 0, 0, 4, OIIO::TypeDesc::FLOAT, px.data()));
    EXPECT_FLOAT_EQ(px[(1 * 8 + 1) * 4 + 3], 0.5f);  // linear, premultiplied, unchanged
    EXPECT_FALSE(in->seek_subimage(2, 0));
}

TEST_F(WriteTest, LayerNamesMustMatchTheConnectedInputs)
{
    const Image a = filled(8, 4, Box2i{0, 0, 8, 4}, 1, 1, 1, 1);
    NodeHarness w("Write");
    w.input("in", a).input("in2", a).set("file", "x.exr");
    EXPECT_THROW(w.execute(1, dir.string()), Error);
    w.set("layers", "one,two,three");
    EXPECT_THROW(w.execute(1, dir.string()), Error);
    EXPECT_EQ(fileCount(), 0u);
}

TEST_F(WriteTest, AMissingFolderIsAnErrorAndLeavesNoFile)
{
    NodeHarness w("Write");
    w.input("in", filled(8, 4, Box2i{0, 0, 8, 4}, 1, 1, 1, 1)).set("file", "no/such/folder/x.png");
    try {
        w.execute(1, dir.string());
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
    }
    EXPECT_EQ(fileCount(), 0u);
}

TEST_F(WriteTest, AFailedWriteLeavesNeitherAPartialNorATemporaryFile)
{
    // Several layers cannot go to a PNG: the write fails before any byte, and nothing is left.
    const Image a = filled(8, 4, Box2i{0, 0, 8, 4}, 1, 1, 1, 1);
    NodeHarness w("Write");
    w.input("in", a).input("in2", a).set("file", "x.png").set("layers", "a,b");
    EXPECT_THROW(w.execute(1, dir.string()), Error);
    EXPECT_EQ(fileCount(), 0u);
}

TEST_F(WriteTest, ReplacesAnExistingFrameWhole)
{
    NodeHarness w("Write");
    w.input("in", filled(8, 4, Box2i{0, 0, 8, 4}, 1, 1, 1, 1)).set("file", "x.exr");
    w.execute(1, dir.string());
    w.input("in", filled(8, 4, Box2i{0, 0, 8, 4}, 0.5f, 0.5f, 0.5f, 0.5f));
    w.execute(1, dir.string());
    EXPECT_EQ(fileCount(), 1u);
    NodeHarness r("Read");
    r.set("file", (dir / "x.exr").string());
    EXPECT_FLOAT_EQ(r.evaluate()->at(0, 0, 3), 0.5f);
}

namespace {

// A premultiplied picture that differs at every pixel, channel and layer.
Image layerPicture(int w, int h, int k)
{
    Image img(Box2i{0, 0, w, h}, Box2i{0, 0, w, h});
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = img.pixel(x, y);
            p[3] = float((x + 3 * y + 5 * k) % 9 + 1) / 9.0f;
            for (int c = 0; c < 3; ++c) p[c] = p[3] * float((2 * x + y + c + 7 * k) % 11) / 10.0f;
        }
    return img;
}

std::string layerInput(int k) { return k == 0 ? "in" : "in" + std::to_string(k + 1); }

} // namespace

// Up to 16 layers, on the ports in, in2, ... in16 (today's names, in today's order): each part
// reads back by its name, to the bit (float, read as scene-linear: nothing converted either way).
TEST_F(WriteTest, FiveAndSixteenLayersRoundTrip)
{
    const std::vector<PortSpec>& ports = Registry::global().find("Write")->inputs();
    ASSERT_EQ(ports.size(), 16u);
    for (int k = 0; k < 16; ++k) EXPECT_EQ(ports[size_t(k)].name, layerInput(k));
    for (const int count : {5, 16}) {
        NodeHarness w("Write");
        std::string names;
        for (int k = 0; k < count; ++k) {
            w.input(layerInput(k), layerPicture(32, 24, k));
            names += (k ? "," : "") + std::string("layer") + std::to_string(k);
        }
        const std::string file = "many" + std::to_string(count) + ".exr";
        w.set("file", file).set("layers", names).set("data_type", "float");
        w.execute(1, dir.string());
        auto in = OIIO::ImageInput::open((dir / file).string());
        ASSERT_TRUE(in);
        EXPECT_TRUE(in->seek_subimage(count - 1, 0));
        EXPECT_FALSE(in->seek_subimage(count, 0));
        NodeHarness r("Read");
        r.set("file", (dir / file).string()).set("colorspace", colour::sceneLinear());
        for (int k = 0; k < count; ++k) {
            r.set("layer", "layer" + std::to_string(k));
            EXPECT_EQ(compare(*r.evaluate(), layerPicture(32, 24, k)).maxAbs, 0.0) << count << " layers, layer " << k;
        }
    }
}

TEST_F(WriteTest, MoreThanSixteenLayerNamesAreRefused)
{
    NodeHarness w("Write");
    w.input("in", layerPicture(8, 4, 0)).set("file", "x.exr").set("layers", "a,b,c,d,e,f,g,h,i,j,k,l,m,n,o,p,q");
    EXPECT_EQ(errorMessage([&] { w.execute(1, dir.string()); }), "node 'subject' at frame 1: parameter 'layers' names 17 layers; a Write writes at most 16");
    EXPECT_EQ(fileCount(), 0u);
}

// The one substitution Write makes, as the convention of the format: a JPEG has no alpha, so the
// colour is written unpremultiplied and the alpha dropped.
TEST_F(WriteTest, JpegDropsTheAlphaAndKeepsTheUnpremultipliedColour)
{
    const Image img = filled(16, 16, Box2i{0, 0, 16, 16}, 0.1f, 0.2f, 0.3f, 0.5f);  // premultiplied
    NodeHarness w("Write");
    w.input("in", img).set("file", "out.####.jpg");
    w.execute(1, dir.string());
    auto in = OIIO::ImageInput::open((dir / "out.0001.jpg").string());
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().nchannels, 3);
    std::vector<unsigned char> px(16 * 16 * 3);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
    const unsigned char* p = &px[(8 * 16 + 8) * 3];
    EXPECT_NEAR(p[0], std::lround(255 * linearToSrgb(0.2)), 3);
    EXPECT_NEAR(p[1], std::lround(255 * linearToSrgb(0.4)), 3);
    EXPECT_NEAR(p[2], std::lround(255 * linearToSrgb(0.6)), 3);
}

// What a format cannot hold is an error naming what it can, and nothing is written: no silent
// 8-bit PNG for half, no half OpenEXR for uint8, no zip for an unknown compression.
TEST_F(WriteTest, ADataTypeOrCompressionTheFormatCannotHoldIsAnError)
{
    const Image img = filled(8, 4, Box2i{0, 0, 8, 4}, 0.5f, 0.5f, 0.5f, 1);
    const struct {
        const char *file, *param, *value, *message;
    } cases[] = {
        {"x.png", "data_type", "half", "PNG (.png) holds uint8 or uint16 pixels, not half"},
        {"x.png", "data_type", "float", "PNG (.png) holds uint8 or uint16 pixels, not float"},
        {"x.jpg", "data_type", "uint16", "JPEG (.jpg) holds uint8 pixels, not uint16"},
        {"x.sgi", "data_type", "half", "SGI (.sgi, .rgb) holds uint8 or uint16 pixels, not half"},
        {"x.tif", "data_type", "half", "TIFF (.tif) holds uint16, uint8 or float pixels, not half"},
        {"x.exr", "data_type", "uint8", "OpenEXR (.exr) holds half or float pixels, not uint8"},
        {"x.exr", "data_type", "uint16", "OpenEXR (.exr) holds half or float pixels, not uint16"},
        {"x.exr", "compression", "zipp", "OpenEXR (.exr) compression 'zipp' is not one of zip, none"},
        {"x.tif", "compression", "jpeg", "TIFF (.tif) compression 'jpeg' is not one of zip, none, lzw or packbits"},
        {"x.sgi", "compression", "rle", "SGI (.sgi, .rgb) has no compression to choose, not 'rle'"},
        {"x.bmp", "data_type", "auto", "x.bmp: no image format for the extension '.bmp': kage writes PNG (.png), JPEG (.jpg), TIFF (.tif), OpenEXR (.exr) and SGI (.sgi, .rgb)"},
    };
    for (const auto& c : cases) {
        NodeHarness w("Write");
        w.input("in", img).set("file", c.file).set(c.param, std::string("\"") + c.value + "\"");
        const std::string msg = errorMessage([&] { w.execute(1, dir.string()); });
        EXPECT_NE(msg.find(c.message), std::string::npos) << c.file << " " << c.value << ": " << msg;
        EXPECT_EQ(fileCount(), 0u);
    }
    // And each format writes what it can hold, read back as it was written.
    for (const char* ok : {"a.png:uint16", "b.jpg:uint8", "c.sgi:uint16", "d.tif:float", "e.exr:float", "f.tif:uint8"}) {
        const std::string s = ok, file = s.substr(0, s.find(':')), type = s.substr(s.find(':') + 1);
        NodeHarness w("Write");
        w.input("in", img).set("file", file).set("data_type", "\"" + type + "\"");
        w.execute(1, dir.string());
        auto in = OIIO::ImageInput::open((dir / file).string());
        ASSERT_TRUE(in) << file;
        EXPECT_EQ(in->spec().format, OIIO::TypeDesc(type)) << file;
    }
}
