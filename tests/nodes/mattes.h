#pragma once
// What the matte nodes' tests share (Dilate, Erode, BoundaryLine, Shape): an anti-aliased disc
// whose area is known, and a matte's area.
#include "core/image.h"

#include <array>
#include <cmath>

namespace kage::testing {

// A disc of radius r about (cx, cy) in a w x h frame, its edge pixels covered as 8 x 8 samples
// find, in `colour` premultiplied by its coverage; the data window is the disc's pixels.
inline Image supersampledDisc(int w, int h, double cx, double cy, double r, std::array<float, 3> colour)
{
    Image img(Box2i{0, 0, w, h}, Box2i{0, 0, w, h});
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int n = 0;
            for (int j = 0; j < 8; ++j)
                for (int i = 0; i < 8; ++i) n += std::hypot(x + (i + 0.5) / 8 - cx, y + (j + 0.5) / 8 - cy) <= r;
            const float a = float(n) / 64;
            float* p = img.pixel(x, y);
            p[0] = colour[0] * a, p[1] = colour[1] * a, p[2] = colour[2] * a, p[3] = a;
        }
    return img.windowed(img.nonZeroBounds());
}

// The sum of a matte's alpha: its area in pixels.
inline double alphaSum(const Image& img)
{
    double s = 0;
    const Box2i w = img.dataWindow();
    for (int y = w.y0; y < w.y1; ++y)
        for (int x = w.x0; x < w.x1; ++x) s += img.at(x, y, 3);
    return s;
}

} // namespace kage::testing
