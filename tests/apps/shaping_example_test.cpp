// The shaping example (examples/shaping.kage): SuperTux's Tux on the snow hills, his shadow four
// times, plain, with a local blur (soft at the tip, crisp under the feet), with its tip lifted by the
// lattice, and with all of them and a boundary line. Rendered from the art scripts/extract-example-art.sh
// copies, in a folder laid out as the source tree is; each shaping changes the shadow where it
// should and nowhere else it should not.
#include "kage_process.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include <cstdlib>

namespace fs = std::filesystem;
using namespace kage_test;

namespace {

const fs::path artPackage = "/usr/share/games/supertux2/images";

// The largest difference of the RGB of two pictures over a box.
float difference(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, int x0, int y0, int x1, int y1)
{
    float worst = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a.getchannel(x, y, 0, c) - b.getchannel(x, y, 0, c)));
    return worst;
}

} // namespace

TEST(ShapingExample, EachShapingChangesTheShadowWhereItShould)
{
    if (!fs::is_directory(artPackage)) GTEST_SKIP() << "supertux-data is not installed (scripts/setup.sh installs it): no art for the example";
    const fs::path tmp = scratch("kage_shaping_example");
    fs::create_directories(tmp / "examples");
    fs::copy_file(fs::path(KAGE_SOURCE_DIR) / "examples" / "shaping.kage", tmp / "examples" / "shaping.kage");
    const std::string extract = std::string(KAGE_SOURCE_DIR) + "/scripts/extract-example-art.sh '" + (tmp / "render" / "example-art").string() + "' > /dev/null";
    ASSERT_EQ(std::system(extract.c_str()), 0) << extract;
    const Outcome r = runKage("render '" + (tmp / "examples" / "shaping.kage").string() + "' --frames 1 --output-dir '" + (tmp / "out").string() + "'", tmp);
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    std::map<std::string, OIIO::ImageBuf> pic;
    for (const char* k : {"plain", "local_blur", "lattice", "all"}) {
        pic[k] = OIIO::ImageBuf((tmp / "out" / (std::string("shaping_") + k + ".0001.png")).string());
        ASSERT_TRUE(pic[k].read()) << k << ": " << pic[k].geterror();
        ASSERT_EQ(pic[k].spec().width, 640);
    }
    // Under the feet the local blur's region keeps the shadow crisp: the plain shadow there, to the
    // last bit of the file; at the tip, 35 pixels of blur later, it is softer.
    EXPECT_EQ(difference(pic["local_blur"], pic["plain"], 190, 290, 240, 312), 0.0f);
    EXPECT_GT(difference(pic["local_blur"], pic["plain"], 430, 255, 490, 280), 0.2f);
    // The lattice lifts the tip up and to the right, where the plain shadow does not reach.
    EXPECT_GT(difference(pic["lattice"], pic["plain"], 500, 195, 550, 240), 0.3f);
    // And the boundary line, beside both.
    EXPECT_GT(difference(pic["all"], pic["lattice"], 150, 180, 560, 320), 0.2f);
    // Tux himself is the same in all four.
    for (const char* k : {"local_blur", "lattice", "all"}) EXPECT_LT(difference(pic[k], pic["plain"], 165, 170, 240, 285), 1e-6f) << k;
    fs::remove_all(tmp);
}
