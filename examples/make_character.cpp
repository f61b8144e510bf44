// Draws the example shot's character: a synthetic, anti-aliased figure with alpha that walks
// across the frame and then jumps, as an 8-bit sRGB PNG sequence (nothing copyrighted, so the
// examples and tests can ship and regenerate it).
//
//   make_character OUTDIR [--frames N] [--width W] [--height H] [--jump-from F]
//                  [--name NAME] [--feet ROW] [--size PERCENT] [--start PERCENT]
//
// --feet puts the feet on image row ROW (default 0.86 H), --size scales the figure (a character
// further away is drawn smaller), --start is where the walk begins, in percent of the width
// (default 22), and NAME the files' prefix (default walk): a second character for
// examples/two_characters.kage.
#include <CLI/CLI.hpp>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace {

struct Vec {
    double x, y;
};

double segmentDistance(Vec p, Vec a, Vec b)
{
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double t = std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / (dx * dx + dy * dy + 1e-12), 0.0, 1.0);
    return std::hypot(p.x - a.x - t * dx, p.y - a.y - t * dy);
}

struct Capsule {
    Vec a, b;
    double radius;
    float rgb[3];
};

// The figure at frame f: positions in pixels, image rows downward.
struct Placement {
    double feet = -1;     // image row of the feet; < 0: 0.86 H
    double size = 1;      // scale of the figure
    double start = 0.22;  // where the walk starts, as a fraction of the width
};

std::vector<Capsule> pose(int f, int frames, int jumpFrom, double W, double H, const Placement& at)
{
    const double s = at.size * H / 540.0;    // drawn for 540 rows, scaled to the frame
    const double groundV = at.feet >= 0 ? at.feet : 0.86 * H;  // where the feet stand
    const double walkT = double(std::min(f, jumpFrom) - 1) / std::max(1, frames - 1);
    double x = W * (at.start + 0.5 * walkT);
    double lift = 0;
    if (f > jumpFrom) {
        const double t = double(f - jumpFrom) / std::max(1, frames - jumpFrom);  // 0..1 over the jump
        lift = 4 * t * (1 - t) * 0.22 * H;
        x += W * 0.12 * t;
    }
    const double phase = f * 0.9;
    const double swing = f > jumpFrom ? 0.25 : 0.45 * std::sin(phase);
    const double hipV = groundV - 120 * s - lift, shoulderV = hipV - 95 * s;
    const float skin[3] = {0.96f, 0.80f, 0.66f}, shirt[3] = {0.20f, 0.45f, 0.80f}, trousers[3] = {0.25f, 0.22f, 0.30f};
    const double leg = 118 * s, arm = 80 * s;
    std::vector<Capsule> c;
    const auto limb = [&](Vec from, double len, double angle, double r, const float* rgb) {
        c.push_back({from, {from.x + len * std::sin(angle), from.y + len * std::cos(angle)}, r, {rgb[0], rgb[1], rgb[2]}});
    };
    limb({x, hipV}, leg, swing, 13 * s, trousers);
    limb({x, hipV}, leg, -swing, 13 * s, trousers);
    c.push_back({{x, hipV}, {x, shoulderV}, 30 * s, {shirt[0], shirt[1], shirt[2]}});
    limb({x, shoulderV + 8 * s}, arm, -swing * 0.8 + 0.2, 10 * s, shirt);
    limb({x, shoulderV + 8 * s}, arm, swing * 0.8 - 0.2, 10 * s, shirt);
    c.push_back({{x, shoulderV - 42 * s}, {x, shoulderV - 40 * s}, 30 * s, {skin[0], skin[1], skin[2]}});
    return c;
}

} // namespace

int main(int argc, char** argv)
{
    constexpr int maxPixels = 1 << 16;  // a side, a row or a frame count: far past any example
    std::string dir;
    int frames = 24, W = 960, H = 540, jumpFrom = -1, size = 0, startAt = 0;
    std::string name = "walk";
    Placement at;
    CLI::App app("make_character: draws the example character's walk (and jump) as a PNG sequence OUTDIR/NAME.####.png");
    app.add_option("OUTDIR", dir, "the folder the frames go into (made when missing)")->required();
    app.add_option("--frames", frames, "how many frames (24)")->check(CLI::Range(1, maxPixels));
    app.add_option("--width", W, "the frame's width in pixels (960)")->check(CLI::Range(1, maxPixels));
    app.add_option("--height", H, "the frame's height in pixels (540)")->check(CLI::Range(1, maxPixels));
    app.add_option("--jump-from", jumpFrom, "the frame the jump starts at (two thirds of the way)")->check(CLI::Range(1, maxPixels));
    app.add_option("--name", name, "the files' name before the frame number (walk)")->check([](const std::string& v) {
        return v.empty() || v.find('/') != std::string::npos ? std::string("a file name without '/'") : std::string();
    });
    app.add_option("--feet", at.feet, "the row the feet stand on")->check(CLI::Range(1, maxPixels));
    app.add_option("--size", size, "the figure's scale, in percent (100; a character further away is drawn smaller)")->check(CLI::Range(1, 1000));
    app.add_option("--start", startAt, "where the walk starts, in percent of the frame's width")->check(CLI::Range(1, 100));
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return 2;  // a usage error, as kage's own
    }
    if (size) at.size = size / 100.0;
    if (startAt) at.start = startAt / 100.0;
    if (jumpFrom < 0) jumpFrom = std::max(1, frames * 2 / 3);
    std::filesystem::create_directories(dir);
    constexpr int ss = 4;  // 4 x 4 samples a pixel for the anti-aliased edge
    std::vector<unsigned char> px(size_t(W) * H * 4);
    for (int f = 1; f <= frames; ++f) {
        const auto shapes = pose(f, frames, jumpFrom, W, H, at);
        for (int j = 0; j < H; ++j)
            for (int i = 0; i < W; ++i) {
                float rgb[3] = {0, 0, 0};
                int hits = 0;
                for (int sy = 0; sy < ss; ++sy)
                    for (int sx = 0; sx < ss; ++sx) {
                        const Vec p{i + (sx + 0.5) / ss, j + (sy + 0.5) / ss};
                        // The last shape drawn that covers the sample wins (painter's order).
                        const Capsule* top = nullptr;
                        for (const Capsule& c : shapes)
                            if (segmentDistance(p, c.a, c.b) <= c.radius) top = &c;
                        if (!top) continue;
                        ++hits;
                        for (int k = 0; k < 3; ++k) rgb[k] += top->rgb[k];
                    }
                unsigned char* o = &px[(size_t(j) * W + i) * 4];
                for (int k = 0; k < 3; ++k) o[k] = hits ? (unsigned char)std::lround(255 * rgb[k] / hits) : 0;
                o[3] = (unsigned char)std::lround(255.0 * hits / (ss * ss));
            }
        char file[320];
        std::snprintf(file, sizeof file, "%s.%04d.png", name.c_str(), f);
        const std::string path = (std::filesystem::path(dir) / file).string();
        auto out = OIIO::ImageOutput::create(path);
        OIIO::ImageSpec spec(W, H, 4, OIIO::TypeDesc::UINT8);
        spec.attribute("oiio:UnassociatedAlpha", 1);  // colour as drawn; alpha apart
        spec.attribute("oiio:ColorSpace", "sRGB");
        if (!out || !out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, px.data()) || !out->close()) {
            std::cerr << "make_character: cannot write " << path << ": " << OIIO::geterror() << "\n";
            return 1;
        }
    }
    std::cout << "make_character: " << frames << " frames of " << W << " x " << H << " in " << dir << "\n";
    return 0;
}
