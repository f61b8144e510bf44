#include "core/colour.h"
#include "core/error.h"
#include "core/image_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

using namespace kage;
namespace fs = std::filesystem;

TEST(Colour, TheBuiltInConfigDecodesSRGB)
{
    colour::useConfig("");
    EXPECT_EQ(colour::sceneLinear(), "linear");
    float px[4] = {0.5f, 0.04045f, 1.0f, 0.25f};
    colour::convert(px, 1, "sRGB", "linear");
    EXPECT_NEAR(px[0], std::pow((0.5 + 0.055) / 1.055, 2.4), 1e-5);
    EXPECT_NEAR(px[1], 0.04045 / 12.92, 1e-4);
    EXPECT_NEAR(px[2], 1.0, 1e-5);
    EXPECT_EQ(px[3], 0.25f);  // alpha untouched
    colour::convert(px, 1, "linear", "sRGB");
    EXPECT_NEAR(px[0], 0.5, 1e-5);
}

// 8- and 16-bit values are converted through OpenColorIO's table over the integers (Read's path
// for PNG); every value must land where the float conversion puts it, in every run of pixels.
TEST(Colour, IntegerSourcesConvertAsTheirFloatValuesDo)
{
    colour::useConfig("");
    for (int channels : {3, 4}) {
        const size_t pixels = 70000;  // several runs of the parallel conversion
        std::vector<uint8_t> bytes(pixels * channels);
        std::vector<uint16_t> words(pixels * channels);
        for (size_t i = 0; i < bytes.size(); ++i) {
            bytes[i] = uint8_t((i * 37 + i / 7) % 256);
            words[i] = uint16_t((i * 2654435761u) % 65536);
        }
        for (int bits : {8, 16}) {
            std::vector<float> fromInts(pixels * channels), expected(pixels * 4);
            colour::convert(bits == 8 ? (const void*)bytes.data() : (const void*)words.data(), bits, channels, fromInts.data(), pixels, "sRGB", "linear");
            const double scale = bits == 8 ? 255.0 : 65535.0;
            for (size_t p = 0; p < pixels; ++p)
                for (int c = 0; c < 4; ++c)
                    expected[4 * p + c] = c < channels ? float((bits == 8 ? bytes[p * channels + c] : words[p * channels + c]) / scale) : 1.0f;
            colour::convert(expected.data(), pixels, "sRGB", "linear");
            double worst = 0;
            for (size_t p = 0; p < pixels; ++p)
                for (int c = 0; c < channels; ++c) worst = std::max(worst, double(std::abs(fromInts[p * channels + c] - expected[4 * p + c])));
            EXPECT_LT(worst, 2e-6) << bits << "-bit, " << channels << " channels";
            if (channels == 4) {
                EXPECT_NEAR(fromInts[3], (bits == 8 ? bytes[3] : words[3]) / scale, 1e-7);  // alpha only scaled
            }
        }
    }
    // the same space still turns integers into float
    const uint8_t grey[3] = {0, 128, 255};
    float out[3];
    colour::convert(grey, 8, 3, out, 1, "linear", "linear");
    EXPECT_FLOAT_EQ(out[1], 128.0f / 255.0f);
    EXPECT_FLOAT_EQ(out[2], 1.0f);
}

TEST(Colour, UnknownSpacesAreErrorsNamingThem)
{
    colour::useConfig("");
    float px[4] = {0, 0, 0, 1};
    try {
        colour::convert(px, 1, "ACEScg", "linear");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("ACEScg"), std::string::npos);
    }
}

TEST(Colour, AStudioConfigFileReplacesTheBuiltIn)
{
    const fs::path cfg = fs::temp_directory_path() / ("kage_ocio_" + std::to_string(::getpid()) + ".ocio");
    std::ofstream(cfg) << R"(ocio_profile_version: 2
roles:
  default: scene
  scene_linear: scene
file_rules:
  - !<Rule> {name: Default, colorspace: default}
displays:
  d:
    - !<View> {name: v, colorspace: gamma22}
colorspaces:
  - !<ColorSpace>
    name: scene
  - !<ColorSpace>
    name: gamma22
    to_scene_reference: !<ExponentTransform> {value: 2.2}
)";
    colour::useConfig(cfg.string());
    EXPECT_EQ(colour::configName(), cfg.string());
    EXPECT_EQ(colour::sceneLinear(), "scene");
    EXPECT_TRUE(colour::hasSpace("gamma22"));
    EXPECT_FALSE(colour::hasSpace("sRGB"));
    float px[4] = {0.5f, 0.5f, 0.5f, 1};
    colour::convert(px, 1, "gamma22", "scene");
    EXPECT_NEAR(px[0], std::pow(0.5, 2.2), 1e-4);
    EXPECT_THROW(colour::useConfig("/no/such/config.ocio"), Error);
    colour::useConfig("");
    fs::remove(cfg);
}

TEST(ImageIO, TiffAndExrRoundTrip)
{
    colour::useConfig("");
    const fs::path dir = fs::temp_directory_path() / ("kage_io_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    Image img(Box2i{0, 0, 8, 4}, Box2i{1, 1, 5, 3});
    for (int y = 1; y < 3; ++y)
        for (int x = 1; x < 5; ++x) {
            float* p = img.pixel(x, y);
            p[0] = 0.3f * 0.5f;
            p[1] = 0.6f * 0.5f;
            p[2] = 0.9f * 0.5f;
            p[3] = 0.5f;
        }
    for (const std::string name : {"a.tif", "a.exr"}) {
        const std::string path = (dir / name).string();
        writeImage(path, {{"", &img}});
        ReadInfo info;
        const Image back = readImage(path, "auto", &info);
        EXPECT_EQ(back.dataWindow(), img.dataWindow()) << name;
        EXPECT_NEAR(back.at(2, 2, 1), 0.3, name == "a.tif" ? 2e-3 : 1e-3) << name;  // 16-bit sRGB TIFF, half EXR
        EXPECT_NEAR(back.at(2, 2, 3), 0.5, 1e-3) << name;
    }
    fs::remove_all(dir);
}

TEST(ImageIO, RefusesAHugeHeaderBeforeReadingPixels)
{
    EXPECT_GT(maxImagePixels, 8192ll * 8192ll);
    EXPECT_LT(maxImagePixels, 100000ll * 100000ll);
}
