#include "core/image.h"

#include <algorithm>
#include <cstring>

namespace kage {

Image::Image(Box2i frame, Box2i dataWindow)
    : frame_(frame), window_(dataWindow.empty() ? Box2i{} : dataWindow),
      pixels_(size_t(window_.area()) * channels, 0.0f)
{
}

Image Image::uninitialized(Box2i frame, Box2i dataWindow)
{
    Image img;
    img.frame_ = frame;
    img.window_ = dataWindow.empty() ? Box2i{} : dataWindow;
    img.pixels_.resize(size_t(img.window_.area()) * channels);
    return img;
}

Image Image::windowed(Box2i window) const
{
    Image out(frame_, window);
    const Box2i common = intersect(window_, out.window_);
    for (int y = common.y0; y < common.y1; ++y)
        std::memcpy(out.pixel(common.x0, y), pixel(common.x0, y),
                    size_t(common.width()) * channels * sizeof(float));
    return out;
}

Box2i Image::nonZeroBounds() const
{
    Box2i b{window_.x1, window_.y1, window_.x0, window_.y0};
    bool any = false;
    for (int y = window_.y0; y < window_.y1; ++y) {
        const float* p = row(y);
        for (int x = window_.x0; x < window_.x1; ++x, p += channels) {
            if (p[0] != 0.0f || p[1] != 0.0f || p[2] != 0.0f || p[3] != 0.0f) {
                any = true;
                b.x0 = std::min(b.x0, x);
                b.x1 = std::max(b.x1, x + 1);
                b.y0 = std::min(b.y0, y);
                b.y1 = std::max(b.y1, y + 1);
            }
        }
    }
    return any ? b : Box2i{};
}

} // namespace kage
