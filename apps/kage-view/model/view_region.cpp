#include "apps/kage-view/model/view_region.h"

#include <algorithm>

namespace kage::view {

int proxyForZoom(float zoom)
{
    if (zoom <= 0.25f) return 4;
    if (zoom <= 0.5f) return 2;
    return 1;
}

namespace {
int floorTo(int v, int g) { return v >= 0 ? v / g * g : -((-v + g - 1) / g) * g; }
int ceilTo(int v, int g) { return -floorTo(-v, g); }
} // namespace

Box2i requestRegion(const Box2i& visible, const Box2i& frame, int grid)
{
    if (visible.empty() || frame.empty()) return {};
    // Nothing farther out than this is drawn.
    const Box2i reach = frame.grown(std::max(frame.width(), frame.height()) / 8);
    const Box2i shown = intersect(visible, reach);
    if (shown.empty()) return {};
    // The margin a pan moves into is the frame's: beyond it, only what is on screen is computed
    // (snapped finely), so a frame fitted to the window costs little more than the frame.
    const Box2i ahead = intersect(Box2i{visible.x0 - visible.width() / 16, visible.y0 - visible.height() / 16,
                                        visible.x1 + visible.width() / 16, visible.y1 + visible.height() / 16},
                                  frame);
    const Box2i within{shown.x0 < frame.x0 ? floorTo(shown.x0, 32) : frame.x0, shown.y0 < frame.y0 ? floorTo(shown.y0, 32) : frame.y0,
                       shown.x1 > frame.x1 ? ceilTo(shown.x1, 32) : frame.x1, shown.y1 > frame.y1 ? ceilTo(shown.y1, 32) : frame.y1};
    const Box2i wanted = unite(shown, ahead);
    const Box2i snapped{floorTo(wanted.x0, grid), floorTo(wanted.y0, grid), ceilTo(wanted.x1, grid), ceilTo(wanted.y1, grid)};
    return intersect(snapped, intersect(within, reach));
}

Box2i atProxy(const Box2i& region, int proxy)
{
    if (region.empty()) return {};
    return {floorTo(region.x0, proxy) / proxy, floorTo(region.y0, proxy) / proxy, ceilTo(region.x1, proxy) / proxy, ceilTo(region.y1, proxy) / proxy};
}

} // namespace kage::view
