#pragma once
// Public (SDK), installed as <kage/core/box.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// Integer pixel rectangles. Coordinates follow the shadow model: column i from the left, row j
// from the top; a box is half-open, [x0, x1) x [y0, y1), so an empty box has x0 >= x1 or y0 >= y1.
#include <algorithm>
#include <cstdint>

namespace kage {

struct Box2i {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;

    int width() const { return std::max(0, x1 - x0); }
    int height() const { return std::max(0, y1 - y0); }
    bool empty() const { return x1 <= x0 || y1 <= y0; }
    int64_t area() const { return int64_t(width()) * height(); }
    bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
    bool contains(const Box2i& b) const
    {
        return b.empty() || (b.x0 >= x0 && b.y0 >= y0 && b.x1 <= x1 && b.y1 <= y1);
    }
    Box2i grown(int by) const { return empty() ? Box2i{} : Box2i{x0 - by, y0 - by, x1 + by, y1 + by}; }
    bool operator==(const Box2i&) const = default;

    // A box holding every pixel kage can address: what a result valid everywhere (a file read
    // whole) is kept under. Its corners are far inside int, so growing it by a filter's reach
    // and measuring it do not overflow.
    static constexpr Box2i everything() { return {-(1 << 29), -(1 << 29), 1 << 29, 1 << 29}; }
};

inline Box2i intersect(const Box2i& a, const Box2i& b)
{
    Box2i r{std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
    return r.empty() ? Box2i{} : r;
}

inline Box2i unite(const Box2i& a, const Box2i& b)
{
    if (a.empty()) return b;
    if (b.empty()) return a;
    return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

} // namespace kage
