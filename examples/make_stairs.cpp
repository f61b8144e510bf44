// Draws a background plate of stairs and its depth, for examples/stairs.kage: the depth-image
// receiver of docs/shadow-extensions.md. The stairs are ray cast with the shadow model's camera, so
// the depth (world z, in R of a float EXR) and the plate (a shaded sRGB PNG) agree pixel for pixel
// with what ShadowMapProject unprojects.
//
//   make_stairs OUTDIR [--width W] [--height H] [--horizon-row R] [--ground-row G]
//
// The camera is the model's default distance, 3 H; the floor lies at the ground row and the first
// riser 40 pixels behind the layer plane, then eight steps 36 deep and 24 high rise away.
#include <CLI/CLI.hpp>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace {

struct Hit {
    double t;
    bool riser;
};

// The first surface of the stairs along o + t d, t > 0: the floor (y = y0) in front of the first
// riser, each tread, each riser (a plane of constant z).
std::optional<Hit> stairs(const double o[3], const double d[3], double y0, double z0, double run, double rise, int steps)
{
    std::optional<Hit> best;
    const auto keep = [&](double t, bool riser) {
        if (t > 0 && (!best || t < best->t)) best = Hit{t, riser};
    };
    for (int k = 0; k <= steps; ++k) {
        const double y = y0 + k * rise;
        if (d[1] < 0) {
            const double t = (y - o[1]) / d[1], z = o[2] + t * d[2];
            const double front = k == 0 ? INFINITY : -z0 - (k - 1) * run, back = k == steps ? -INFINITY : -z0 - k * run;
            if (z <= front && z >= back) keep(t, false);
        }
        if (k < steps && d[2] < 0) {
            const double zr = -z0 - k * run, t = (zr - o[2]) / d[2], yy = o[1] + t * d[1];
            if (yy >= y && yy <= y + rise) keep(t, true);
        }
    }
    return best;
}

bool write(const std::string& path, int W, int H, const std::vector<float>& px, OIIO::TypeDesc type, const char* space)
{
    auto out = OIIO::ImageOutput::create(path);
    OIIO::ImageSpec spec(W, H, 4, type);
    spec.attribute("oiio:ColorSpace", space);
    if (!out || !out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, px.data()) || !out->close()) {
        std::cerr << "make_stairs: cannot write " << path << ": " << OIIO::geterror() << "\n";
        return false;
    }
    return true;
}

} // namespace

int main(int argc, char** argv)
{
    constexpr int maxPixels = 1 << 16;  // a side, a row or a frame count: far past any example
    std::string dir;
    int W = 960, H = 540, horizon = 60, groundRow = 468;
    CLI::App app("make_stairs: renders the stairs plate and its depth for examples/stairs.kage into OUTDIR");
    app.add_option("OUTDIR", dir, "the folder the plate and the depth go into (made when missing)")->required();
    app.add_option("--width", W, "the plate's width in pixels (960)")->check(CLI::Range(1, maxPixels));
    app.add_option("--height", H, "the plate's height in pixels (540)")->check(CLI::Range(1, maxPixels));
    app.add_option("--horizon-row", horizon, "the image row of the horizon (60)")->check(CLI::Range(1, maxPixels));
    app.add_option("--ground-row", groundRow, "the image row of the ground at the front (468)")->check(CLI::Range(1, maxPixels));
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return 2;  // a usage error, as kage's own
    }
    const double D = 3.0 * H, cy = H / 2.0 - horizon, yg = H / 2.0 - groundRow;
    std::vector<float> depth(size_t(W) * H * 4), plate(depth.size());
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const double o[3] = {0, cy, D};
            const double d[3] = {i + 0.5 - W / 2.0, H / 2.0 - (j + 0.5) - cy, -D};
            const auto hit = stairs(o, d, yg, 40, 36, 24, 8);
            float* z = &depth[(size_t(j) * W + i) * 4];
            float* p = &plate[(size_t(j) * W + i) * 4];
            // Beyond the stairs, far away: a finite depth (Read turns non-finite values into 0).
            z[0] = hit ? float(o[2] + hit->t * d[2]) : -1e9f;
            z[1] = z[2] = 0;
            z[3] = 1;
            const float shade = !hit ? 0.75f : hit->riser ? 0.32f : 0.55f;
            p[0] = shade;
            p[1] = shade * 0.97f;
            p[2] = shade * 0.92f;
            p[3] = 1;
        }
    std::filesystem::create_directories(dir);
    const std::string base = (std::filesystem::path(dir) / "stairs").string();
    if (!write(base + "_depth.exr", W, H, depth, OIIO::TypeDesc::FLOAT, "linear") || !write(base + ".png", W, H, plate, OIIO::TypeDesc::UINT8, "sRGB"))
        return 1;
    std::cout << "make_stairs: " << base << ".png and " << base << "_depth.exr, " << W << " x " << H << "\n";
    return 0;
}
