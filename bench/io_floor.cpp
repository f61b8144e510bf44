// io-floor: the file work of a batch render without the graph. For every frame it decodes the
// input PNG and encodes what the batch job writes: a three-part OpenEXR (the decoded layer as
// the character and shadow parts, cropped to its drawing, and once more over the whole frame as
// the preview part) and a full-frame PNG, with kage's own readImage and writeImage (OpenImageIO,
// OpenColorIO, the same codecs and defaults). Like `kage render`, it encodes a frame on another
// thread while it decodes the next. bench/batch.sh runs it beside kage render.
//
//   kage_iofloor IN_DIR OUT_DIR FRAMES [--no-overlap]   (IN_DIR/walk.0001.png ...)
#include "core/error.h"
#include "core/image_io.h"

#include <chrono>
#include <cstdio>
#include <future>
#include <optional>
#include <string>

using namespace kage;

int main(int argc, char** argv)
{
    if (argc < 4) {
        std::fprintf(stderr, "usage: kage_iofloor IN_DIR OUT_DIR FRAMES [--no-overlap]\n");
        return 2;
    }
    const std::string in = argv[1], out = argv[2];
    const int frames = std::stoi(argv[3]);
    const bool overlap = !(argc > 4 && std::string(argv[4]) == "--no-overlap");
    const auto name = [](const std::string& dir, const char* stem, int f, const char* ext) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "/%s.%04d.%s", stem, f, ext);
        return dir + buf;
    };
    try {
        const auto t0 = std::chrono::steady_clock::now();
        std::optional<std::future<void>> encoding;
        for (int f = 1; f <= frames; ++f) {
            auto layer = std::make_shared<Image>(readImage(name(in, "walk", f, "png")));
            auto full = std::make_shared<Image>(layer->windowed(layer->frame()));
            auto encode = [=, &name] {
                writeImage(name(out, "layers", f, "exr"), {{"character", layer.get()}, {"shadow", layer.get()}, {"preview", full.get()}});
                writeImage(name(out, "preview", f, "png"), {{"", full.get()}});
            };
            if (encoding) encoding->get();
            encoding = std::async(overlap ? std::launch::async : std::launch::deferred, encode);
            if (!overlap) encoding->get(), encoding.reset();
        }
        if (encoding) encoding->get();
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("io-floor: %d frames in %.2f s, %.2f frames/s\n", frames, s, frames / s);
    } catch (const Error& e) {
        std::fprintf(stderr, "kage_iofloor: %s\n", e.what());
        return 1;
    }
}
