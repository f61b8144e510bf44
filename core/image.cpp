#include "core/image.h"

#include "core/parallel.h"

#include <algorithm>
#include <cstring>
#include <vector>

namespace kage {

namespace {

// The row loops below run on every core once an image is large enough to pay for it: a result is
// zeroed, cropped or measured on the way out of nearly every node, and done on one thread these
// passes kept the second core idle for a fifth of an interactive edit.
template <class Body>
void forRows(const Box2i& window, const Body& body)
{
    if (window.area() < (1 << 15)) {
        for (int y = window.y0; y < window.y1; ++y) body(y);
    } else {
        kage::parallelFor(window.y0, window.y1, body);
    }
}

} // namespace

Image::Image(Box2i frame, Box2i dataWindow) : Image(uninitialized(frame, dataWindow))
{
    forRows(window_, [&](int y) { std::memset(row(y), 0, rowFloats() * sizeof(float)); });
}

Image Image::uninitialized(Box2i frame, Box2i dataWindow)
{
    Image img;
    img.frame_ = frame;
    img.window_ = dataWindow.empty() ? Box2i{} : dataWindow;
    img.pixels_.resize(size_t(img.window_.area()) * channels);
    return img;
}

void Image::copyRow(int y, int x0, int x1, float* out) const
{
    if (x1 <= x0) return;
    const size_t width = size_t(x1 - x0) * channels;
    const int c0 = std::clamp(window_.x0, x0, x1), c1 = std::clamp(window_.x1, c0, x1);
    if (y < window_.y0 || y >= window_.y1 || c0 == c1) {
        std::memset(out, 0, width * sizeof(float));
        return;
    }
    const size_t before = size_t(c0 - x0) * channels, inside = size_t(c1 - c0) * channels;
    std::memset(out, 0, before * sizeof(float));
    std::memcpy(out + before, pixel(c0, y), inside * sizeof(float));
    std::memset(out + before + inside, 0, (width - before - inside) * sizeof(float));
}

Image Image::windowed(Box2i window) const
{
    Image out = uninitialized(frame_, window);
    forRows(out.window_, [&](int y) { copyRow(y, out.window_.x0, out.window_.x1, out.row(y)); });
    return out;
}

Box2i Image::nonZeroBounds() const
{
    // Each row's first and last non-zero pixel (x1 <= x0 for an empty row), then their union.
    struct Span {
        int x0, x1;
    };
    std::vector<Span> spans(size_t(std::max(window_.height(), 0)));
    const auto nonZero = [](const float* p) { return p[0] != 0.0f || p[1] != 0.0f || p[2] != 0.0f || p[3] != 0.0f; };
    forRows(window_, [&](int y) {
        const float* p = row(y);
        int x0 = window_.x0, x1 = window_.x1;
        while (x0 < x1 && !nonZero(p + size_t(x0 - window_.x0) * channels)) ++x0;
        while (x1 > x0 && !nonZero(p + size_t(x1 - 1 - window_.x0) * channels)) --x1;
        spans[size_t(y - window_.y0)] = {x0, x1};
    });
    Box2i b{window_.x1, window_.y1, window_.x0, window_.y0};
    bool any = false;
    for (int y = window_.y0; y < window_.y1; ++y) {
        const Span& s = spans[size_t(y - window_.y0)];
        if (s.x1 <= s.x0) continue;
        any = true;
        b.x0 = std::min(b.x0, s.x0);
        b.x1 = std::max(b.x1, s.x1);
        b.y0 = std::min(b.y0, y);
        b.y1 = std::max(b.y1, y + 1);
    }
    return any ? b : Box2i{};
}

// An integer-factor box filter is exact in a few lines, and keeps the data window and the
// premultiplied float layout as they are (OpenImageIO's resize would round-trip through an
// ImageBuf and a general filter for the same result).
Image downsample(const Image& in, int factor)
{
    if (factor == 1) return in;
    const auto down = [&](int v) { return v >= 0 ? v / factor : -((-v + factor - 1) / factor); };  // floor
    const auto up = [&](int v) { return -down(-v); };                                              // ceil
    const Box2i& f = in.frame();
    const Box2i frame{down(f.x0), down(f.y0), up(f.x1), up(f.y1)};
    const Box2i& w = in.dataWindow();
    const Box2i win = w.empty() ? Box2i{} : Box2i{down(w.x0), down(w.y0), up(w.x1), up(w.y1)};
    Image out = Image::uninitialized(frame, win);
    const float norm = 1.0f / float(factor * factor);
    kage::parallelFor(win.y0, win.y1, [&](int y) {
        float* o = out.row(y);
        for (int x = win.x0; x < win.x1; ++x, o += Image::channels) {
            float acc[Image::channels] = {};
            for (int sy = y * factor; sy < (y + 1) * factor; ++sy) {
                if (sy < w.y0 || sy >= w.y1) continue;
                const int sx0 = std::max(x * factor, w.x0), sx1 = std::min((x + 1) * factor, w.x1);
                const float* p = sx0 < sx1 ? in.pixel(sx0, sy) : nullptr;
                for (int sx = sx0; sx < sx1; ++sx, p += Image::channels)
                    for (int c = 0; c < Image::channels; ++c) acc[c] += p[c];
            }
            for (int c = 0; c < Image::channels; ++c) o[c] = acc[c] * norm;
        }
    });
    return out;
}

} // namespace kage
