#pragma once
// Where kage-view's panels sit in its window: a pure function of the window's size, so the
// scripted-mode tests can find the node editor and the viewer in a screenshot.
namespace kage::view {

struct Rect {
    float x = 0, y = 0, w = 0, h = 0;
    bool contains(float px, float py) const { return px >= x && py >= y && px < x + w && py < y + h; }
};

struct Layout {
    Rect viewer, nodes, params, timeline;
};

inline constexpr float menuBarHeight = 19;  // ImGui's default font (13) and frame padding (3)

inline Layout layoutFor(float width, float height)
{
    const float top = menuBarHeight, timelineH = 58, paramsW = width < 900 ? width * 0.35f : 380;
    const float leftW = width - paramsW, bodyH = height - top - timelineH;
    const float viewerH = bodyH * 0.6f;
    Layout l;
    l.viewer = {0, top, leftW, viewerH};
    l.nodes = {0, top + viewerH, leftW, bodyH - viewerH};
    l.params = {leftW, top, paramsW, bodyH};
    l.timeline = {0, top + bodyH, width, timelineH};
    return l;
}

} // namespace kage::view
