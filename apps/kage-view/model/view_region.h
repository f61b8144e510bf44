#pragma once
// What the viewer asks the engine for, from what it shows: regions of interest and the proxy the
// zoom implies, as Nuke's viewer has them. Zoomed out, a screen pixel covers several of the
// frame's, so the picture renders at the proxy that loses nothing on screen; zoomed in, only the
// part of the frame on screen (and a margin) renders. The region is snapped to a coarse grid, so a
// pan within it asks for nothing new and a small pan is served from what was computed.
#include "core/box.h"

namespace kage::view {

// The proxy factor (1, 2 or 4) for a zoom (screen pixels per frame pixel): the largest whose
// pixels are no larger than a screen pixel.
int proxyForZoom(float zoom);

// The region to ask for, in the frame's own pixels: `visible` (the frame's pixels on screen)
// grown by a sixteenth of its size on each side within the frame, snapped outward to `grid`
// pixels; beyond the frame only what is visible (snapped to 32 pixels), and nothing farther out
// than an eighth of the frame's larger side (what lies farther out is not drawn: no shadow
// leaving the frame is followed that far). Empty when nothing of it is visible.
Box2i requestRegion(const Box2i& visible, const Box2i& frame, int grid = 128);

// The same region in the pixels of a proxy image: every proxy pixel it touches.
Box2i atProxy(const Box2i& region, int proxy);

} // namespace kage::view
