// The node editor: boxes with their ports, links as curves, pan and zoom, connect by dragging
// port to port, move, delete, rename, add from the registry's list, enter a group and come back.
#include "apps/kage-view/app/view_app.h"

#include "graph/format.h"
#include "graph/registry.h"

#include <GLFW/glfw3.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <functional>
#include <set>

namespace kage::view {

namespace {

constexpr float nodeW = 150, headerH = 22, portH = 18, portR = 5;

struct Box {
    std::string name;
    ImVec2 pos;  // canvas units
    std::vector<PortSpec> ins, outs;
    std::string type;
    bool group = false;
    float height() const { return headerH + portH * float(std::max<size_t>(1, std::max(ins.size(), outs.size()))) + 6; }
};

const std::vector<PortSpec>& portsOf(const Registry& reg, const NodeDesc& n, bool inputs)
{
    static const std::vector<PortSpec> none;
    if (n.group) return inputs ? n.group->inputs : n.group->outputs;
    const NodeType* t = reg.find(n.type);
    return t ? (inputs ? t->inputs() : t->outputs()) : none;
}

// Positions for nodes the file gives none: columns by depth from the sources, in name order.
std::map<std::string, ImVec2> autoLayout(const Graph& g)
{
    std::map<std::string, int> depth;
    std::function<int(const std::string&, int)> depthOf = [&](const std::string& n, int guard) -> int {
        if (auto it = depth.find(n); it != depth.end()) return it->second;
        const NodeDesc* d = g.find(n);
        int best = 0;
        if (d && guard < 256)
            for (const auto& [port, link] : d->inputs)
                if (!link.isGroupInput() && g.find(link.node)) best = std::max(best, depthOf(link.node, guard + 1) + 1);
        depth[n] = best;
        return best;
    };
    std::map<int, int> rows;
    std::map<std::string, ImVec2> out;
    for (const auto& [name, n] : g.nodes) {
        const int d = depthOf(name, 0);
        out[name] = {float(d) * 200.0f, float(rows[d]++) * 100.0f};
    }
    return out;
}

// Group files in the search path, offered beside the registry's types.
std::vector<std::string> libraryGroupFiles()
{
    std::vector<std::string> out;
    for (const std::string& dir : LoadOptions::defaultSearchPath()) {
        std::error_code ec;
        for (const auto& e : std::filesystem::directory_iterator(dir, ec))
            if (e.path().extension() == ".kage") out.push_back(e.path().filename().string());
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

bool matches(const std::string& name, const std::string& filter)
{
    if (filter.empty()) return true;
    std::string a = name, b = filter;
    for (char& c : a) c = char(std::tolower((unsigned char)c));
    for (char& c : b) c = char(std::tolower((unsigned char)c));
    return a.find(b) != std::string::npos;
}

// One frame of the editor: the canvas on screen, the boxes where they are drawn, and the mapping
// from canvas units to the screen.
struct EditorFrame {
    ImVec2 canvasPos, canvasSize;
    ImDrawList* dl = nullptr;
    const NodeEditorState* st = nullptr;
    std::vector<Box> boxes;
    std::map<std::string, const Box*> byName;

    ImVec2 toScreen(ImVec2 c) const { return {canvasPos.x + st->pan.x + c.x * st->zoom, canvasPos.y + st->pan.y + c.y * st->zoom}; }
    ImVec2 inPort(const Box& b, size_t i) const { return toScreen({b.pos.x, b.pos.y + headerH + portH * (float(i) + 0.5f)}); }
    ImVec2 outPort(const Box& b, size_t i) const { return toScreen({b.pos.x + nodeW, b.pos.y + headerH + portH * (float(i) + 0.5f)}); }
};

// What the mouse is over: a port (of which node, input or output) and a node's box.
struct Hover {
    std::string node, port, box;
    bool output = false;
};

// Where we are: the graph, or the group being looked into.
void drawHeader(Document& doc, NodeEditorState& st)
{
    if (!doc.insideGroup()) {
        ImGui::TextDisabled("drag ports to connect | Tab or right-click: add | Del: delete | F2: rename | F: frame | double-click: view, enter group");
        return;
    }
    if (ImGui::Button("< Back")) {
        doc.leaveGroup();
        st.frameRequested = 2;
    }
    ImGui::SameLine();
    std::string crumbs = "graph";
    for (const std::string& g : doc.groupPath()) crumbs += " > " + g;
    ImGui::Text("%s (the group's inside, read-only: edit its promoted parameters on the group node)", crumbs.c_str());
}

void drawGrid(const EditorFrame& f)
{
    const ImVec2 p = f.canvasPos, sz = f.canvasSize;
    f.dl->AddRectFilled(p, {p.x + sz.x, p.y + sz.y}, IM_COL32(32, 34, 38, 255));
    const float grid = 32 * f.st->zoom;
    for (float x = std::fmod(f.st->pan.x, grid); x < sz.x; x += grid) f.dl->AddLine({p.x + x, p.y}, {p.x + x, p.y + sz.y}, IM_COL32(44, 46, 52, 255));
    for (float y = std::fmod(f.st->pan.y, grid); y < sz.y; y += grid) f.dl->AddLine({p.x, p.y + y}, {p.x + sz.x, p.y + y}, IM_COL32(44, 46, 52, 255));
}

// The boxes at their positions (the file's, else laid out; moved by a drag in progress).
void placeBoxes(const Document& doc, const NodeEditorState& st, EditorFrame& f)
{
    const Graph& g = doc.shownGraph();
    const auto laid = autoLayout(g);
    for (const auto& [name, n] : g.nodes) {
        Box b;
        b.name = name;
        b.type = n.group ? n.group->name : n.type;
        b.group = bool(n.group);
        const auto p = doc.position(name);
        b.pos = p ? ImVec2{float(p->x), float(p->y)} : laid.at(name);
        if (st.moving && st.moveStart.count(name)) {
            const ImVec2 d{(ImGui::GetIO().MousePos.x - st.moveMouse.x) / st.zoom, (ImGui::GetIO().MousePos.y - st.moveMouse.y) / st.zoom};
            b.pos = {float(st.moveStart.at(name).x) + d.x, float(st.moveStart.at(name).y) + d.y};
        }
        b.ins = portsOf(doc.registry(), n, true);
        b.outs = portsOf(doc.registry(), n, false);
        f.boxes.push_back(std::move(b));
    }
    for (const Box& b : f.boxes) f.byName[b.name] = &b;
}

// Frame the selection, or everything.
void frameBoxes(const Document& doc, NodeEditorState& st, const EditorFrame& f)
{
    if (!st.frameRequested || f.boxes.empty()) return;
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (const Box& b : f.boxes) {
        if (st.frameRequested == 1 && !doc.selection().empty() && !doc.selection().count(b.name)) continue;
        x0 = std::min(x0, b.pos.x), y0 = std::min(y0, b.pos.y);
        x1 = std::max(x1, b.pos.x + nodeW), y1 = std::max(y1, b.pos.y + b.height());
    }
    if (x1 > x0) {
        st.zoom = std::clamp(std::min(f.canvasSize.x / (x1 - x0 + 80), f.canvasSize.y / (y1 - y0 + 60)), 0.3f, 1.5f);
        st.pan = {f.canvasSize.x / 2 - (x0 + x1) / 2 * st.zoom, f.canvasSize.y / 2 - (y0 + y1) / 2 * st.zoom};
    }
    st.frameRequested = 0;
}

// The ports, for the script's drag-link; the title bars and the canvas's centre, for its
// click-node, drag-node and expect-centered.
void publishAnchors(ViewApp& app, const EditorFrame& f)
{
    app.anchors["nodes:centre"] = {f.canvasPos.x + f.canvasSize.x / 2, f.canvasPos.y + f.canvasSize.y / 2};
    for (const Box& b : f.boxes) {
        app.anchors["node:" + b.name] = f.toScreen({b.pos.x + nodeW / 2, b.pos.y + headerH / 2});
        for (size_t i = 0; i < b.ins.size(); ++i) app.anchors["in:" + b.name + "." + b.ins[i].name] = f.inPort(b, i);
        for (size_t i = 0; i < b.outs.size(); ++i) app.anchors["out:" + b.name + "." + b.outs[i].name] = f.outPort(b, i);
    }
}

void drawLinks(const Graph& g, const EditorFrame& f)
{
    const ImU32 linkCol = IM_COL32(200, 200, 120, 255);
    for (const Box& b : f.boxes) {
        const NodeDesc* n = g.find(b.name);
        for (size_t i = 0; i < b.ins.size(); ++i) {
            auto it = n->inputs.find(b.ins[i].name);
            if (it == n->inputs.end()) continue;
            const ImVec2 to = f.inPort(b, i);
            ImVec2 from;
            if (it->second.isGroupInput()) {
                from = {f.canvasPos.x + 4, to.y};
            } else {
                auto src = f.byName.find(it->second.node);
                if (src == f.byName.end()) continue;
                size_t o = 0;
                for (size_t k = 0; k < src->second->outs.size(); ++k)
                    if (src->second->outs[k].name == it->second.output) o = k;
                from = f.outPort(*src->second, o);
            }
            const float dx = std::max(40.0f, std::abs(to.x - from.x) * 0.5f);
            f.dl->AddBezierCubic(from, {from.x + dx, from.y}, {to.x - dx, to.y}, to, linkCol, 2.0f);
        }
    }
}

// Draws the boxes and their ports; says what the mouse is over when the canvas is hovered.
Hover drawNodes(const Document& doc, const EditorFrame& f, bool canvasHovered)
{
    const ImGuiIO& io = ImGui::GetIO();
    const float zoom = f.st->zoom;
    Hover h;
    const auto near = [&](ImVec2 c) {
        const float dx = io.MousePos.x - c.x, dy = io.MousePos.y - c.y;
        return canvasHovered && dx * dx + dy * dy < 81 * zoom * zoom;
    };
    for (const Box& b : f.boxes) {
        const ImVec2 p0 = f.toScreen(b.pos), p1 = f.toScreen({b.pos.x + nodeW, b.pos.y + b.height()});
        const bool selected = doc.selection().count(b.name) > 0;
        const bool viewed = !doc.insideGroup() && doc.viewed() == b.name;
        f.dl->AddRectFilled(p0, p1, IM_COL32(58, 62, 70, 255), 4 * zoom);
        f.dl->AddRectFilled(p0, {p1.x, f.toScreen({0, b.pos.y + headerH}).y}, b.group ? IM_COL32(70, 96, 140, 255) : IM_COL32(84, 90, 100, 255), 4 * zoom,
                            ImDrawFlags_RoundCornersTop);
        f.dl->AddRect(p0, p1, selected ? IM_COL32(255, 200, 60, 255) : IM_COL32(20, 20, 20, 255), 4 * zoom, 0, selected ? 2.0f : 1.0f);
        if (zoom > 0.45f) {
            const std::string label = b.name + (b.name == b.type ? "" : "  " + b.type) + (viewed ? "  [view]" : "");
            f.dl->AddText({p0.x + 6, p0.y + 4 * zoom}, IM_COL32(240, 240, 240, 255), label.c_str());
        }
        for (size_t i = 0; i < b.ins.size(); ++i) {
            const ImVec2 c = f.inPort(b, i);
            f.dl->AddCircleFilled(c, portR * zoom, b.ins[i].optional ? IM_COL32(150, 150, 150, 255) : IM_COL32(120, 200, 120, 255));
            if (zoom > 0.6f) f.dl->AddText({c.x + 8, c.y - 7}, IM_COL32(200, 200, 200, 255), b.ins[i].name.c_str());
            if (near(c)) h.node = b.name, h.port = b.ins[i].name, h.output = false;
        }
        for (size_t i = 0; i < b.outs.size(); ++i) {
            const ImVec2 c = f.outPort(b, i);
            f.dl->AddCircleFilled(c, portR * zoom, IM_COL32(200, 160, 90, 255));
            if (near(c)) h.node = b.name, h.port = b.outs[i].name, h.output = true;
        }
    }
    if (canvasHovered)
        for (const Box& b : f.boxes) {
            const ImVec2 p0 = f.toScreen(b.pos), p1 = f.toScreen({b.pos.x + nodeW, b.pos.y + b.height()});
            if (io.MousePos.x >= p0.x && io.MousePos.x < p1.x && io.MousePos.y >= p0.y && io.MousePos.y < p1.y) h.box = b.name;
        }
    return h;
}

// A click starts a link (on a port), selects and starts a move (on a box) or clears the
// selection; a double click views a node or enters a group.
void handleClicks(ViewApp& app, NodeEditorState& st, const EditorFrame& f, const Hover& h, bool hovered)
{
    Document& doc = app.doc();
    const ImGuiIO& io = ImGui::GetIO();
    if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
        if (!h.port.empty()) {
            st.linking = true;
            st.linkNode = h.node;
            st.linkPort = h.port;
            st.linkFromOutput = h.output;
        } else if (!h.box.empty()) {
            if (!doc.selection().count(h.box) || io.KeyShift) doc.select(h.box, io.KeyShift);
            if (!doc.insideGroup()) {
                st.moving = true;
                st.moveMouse = io.MousePos;
                st.moveStart.clear();
                for (const std::string& n : doc.selection())
                    if (f.byName.count(n)) st.moveStart[n] = {f.byName.at(n)->pos.x, f.byName.at(n)->pos.y};
            }
        } else {
            doc.clearSelection();
        }
    }
    if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && !h.box.empty()) {
        st.moving = false;
        const NodeDesc* n = doc.shownGraph().find(h.box);
        if (n && n->group) {
            app.tryEdit([&] { doc.enterGroup(h.box); });
            st.frameRequested = 2;
        } else if (!doc.insideGroup()) {
            doc.setViewed(h.box);
        }
    }
}

// A link being dragged: drawn to the mouse, and on release connected to the port under it, or,
// for an input dropped on nothing, unplugged.
void dragLink(ViewApp& app, NodeEditorState& st, const EditorFrame& f, const Hover& h)
{
    // A link from a node no longer shown (undone, or the group left) is dropped.
    if (st.linking && !f.byName.count(st.linkNode)) st.linking = false;
    if (!st.linking) return;
    const ImGuiIO& io = ImGui::GetIO();
    const ImVec2 from = [&] {
        const Box& b = *f.byName.at(st.linkNode);
        const auto& ports = st.linkFromOutput ? b.outs : b.ins;
        for (size_t i = 0; i < ports.size(); ++i)
            if (ports[i].name == st.linkPort) return st.linkFromOutput ? f.outPort(b, i) : f.inPort(b, i);
        return io.MousePos;
    }();
    f.dl->AddBezierCubic(from, {from.x + (st.linkFromOutput ? 50.0f : -50.0f), from.y}, {io.MousePos.x, io.MousePos.y}, io.MousePos,
                         IM_COL32(255, 255, 160, 255), 2.0f);
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) return;
    st.linking = false;
    Document& doc = app.doc();
    if (!h.port.empty() && h.output != st.linkFromOutput) {
        const std::string src = st.linkFromOutput ? st.linkNode : h.node;
        const std::string out = st.linkFromOutput ? st.linkPort : h.port;
        const std::string to = st.linkFromOutput ? h.node : st.linkNode;
        const std::string in = st.linkFromOutput ? h.port : st.linkPort;
        app.tryEdit([&] { doc.connect(src, out, to, in); });
    } else if (h.port.empty() && !st.linkFromOutput) {
        app.tryEdit([&] { doc.disconnect(st.linkNode, st.linkPort); });
    }
}

// A move ends on release, as one undo step; the middle or right button pans, the wheel zooms
// about the mouse.
void moveAndNavigate(Document& doc, NodeEditorState& st, const EditorFrame& f, bool hovered)
{
    const ImGuiIO& io = ImGui::GetIO();
    if (st.moving && !ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
        st.moving = false;
        const ImVec2 d{(io.MousePos.x - st.moveMouse.x) / st.zoom, (io.MousePos.y - st.moveMouse.y) / st.zoom};
        if (d.x != 0 || d.y != 0) {
            doc.beginGesture("move nodes");
            for (const auto& [n, p] : st.moveStart) doc.moveNode(n, {std::round(p.x + d.x), std::round(p.y + d.y)});
            doc.endGesture();
        }
    }
    if (ImGui::IsItemActive() && (ImGui::IsMouseDragging(ImGuiMouseButton_Middle) || ImGui::IsMouseDragging(ImGuiMouseButton_Right))) {
        st.pan.x += io.MouseDelta.x;
        st.pan.y += io.MouseDelta.y;
    }
    if (hovered && io.MouseWheel != 0) {
        const float old = st.zoom;
        st.zoom = std::clamp(st.zoom * std::pow(1.15f, io.MouseWheel), 0.25f, 3.0f);
        const ImVec2 m{io.MousePos.x - f.canvasPos.x, io.MousePos.y - f.canvasPos.y};
        st.pan = {m.x - (m.x - st.pan.x) * st.zoom / old, m.y - (m.y - st.pan.y) * st.zoom / old};
    }
}

// Right-click (without dragging) or Tab: add; Del: delete; F: frame; F2: rename; Backspace
// inside a group: back.
void handleKeys(ViewApp& app, NodeEditorState& st, const EditorFrame& f, bool hovered)
{
    Document& doc = app.doc();
    const ImGuiIO& io = ImGui::GetIO();
    const bool rightClick = hovered && ImGui::IsMouseReleased(ImGuiMouseButton_Right) && ImGui::GetMouseDragDelta(ImGuiMouseButton_Right).x == 0 &&
                            ImGui::GetMouseDragDelta(ImGuiMouseButton_Right).y == 0;
    const bool focused = ImGui::IsWindowFocused() && !io.WantTextInput;
    if (!doc.insideGroup() && (rightClick || (focused && ImGui::IsKeyPressed(GLFW_KEY_TAB)))) {
        st.addAt = {(io.MousePos.x - f.canvasPos.x - st.pan.x) / st.zoom, (io.MousePos.y - f.canvasPos.y - st.pan.y) / st.zoom};
        st.search[0] = 0;
        ImGui::OpenPopup("add node");
    }
    if (focused && (ImGui::IsKeyPressed(GLFW_KEY_DELETE) || ImGui::IsKeyPressed(GLFW_KEY_BACKSPACE)) && !doc.selection().empty())
        app.tryEdit([&] { doc.deleteNodes(doc.selection()); });
    if (focused && ImGui::IsKeyPressed(GLFW_KEY_F)) st.frameRequested = 1;
    if (focused && ImGui::IsKeyPressed(GLFW_KEY_F2) && !doc.selected().empty() && !doc.insideGroup()) {
        st.renaming = doc.selected();
        std::snprintf(st.renameBuf, sizeof st.renameBuf, "%s", st.renaming.c_str());
        ImGui::OpenPopup("rename node");
    }
    if (focused && ImGui::IsKeyPressed(GLFW_KEY_BACKSPACE) && doc.insideGroup()) doc.leaveGroup();
}

// The add-node search over the registry's types and the library's group files, and the rename box.
void drawPopups(ViewApp& app, NodeEditorState& st)
{
    Document& doc = app.doc();
    if (ImGui::BeginPopup("add node")) {
        if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
        ImGui::InputTextWithHint("##search", "search", st.search, sizeof st.search);
        std::vector<std::string> choices = doc.registry().names();
        for (const std::string& f : libraryGroupFiles()) choices.push_back(f);
        std::string chosen;
        int shown = 0;
        for (const std::string& c : choices) {
            if (!matches(c, st.search)) continue;
            ++shown;
            if (ImGui::Selectable(c.c_str())) chosen = c;
        }
        if (shown == 1 && ImGui::IsKeyPressed(GLFW_KEY_ENTER))
            for (const std::string& c : choices)
                if (matches(c, st.search)) chosen = c;
        if (!chosen.empty()) {
            app.tryEdit([&] {
                const std::string n = doc.addNode(chosen, "", NodePosition{st.addAt.x, st.addAt.y});
                doc.select(n);
            });
            ImGui::CloseCurrentPopup();
        }
        ImGui::EndPopup();
    }
    if (ImGui::BeginPopup("rename node")) {
        if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
        if (ImGui::InputText("name", st.renameBuf, sizeof st.renameBuf, ImGuiInputTextFlags_EnterReturnsTrue)) {
            if (app.tryEdit([&] { doc.renameNode(st.renaming, st.renameBuf); })) ImGui::CloseCurrentPopup();
        }
        ImGui::EndPopup();
    }
}

} // namespace

void drawNodeEditor(ViewApp& app, const Rect& r)
{
    Document& doc = app.doc();
    NodeEditorState& st = app.editor();
    ImGui::SetNextWindowPos({r.x, r.y});
    ImGui::SetNextWindowSize({r.w, r.h});
    ImGui::Begin("Nodes", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                       ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
    drawHeader(doc, st);
    EditorFrame f;
    f.canvasPos = ImGui::GetCursorScreenPos();
    f.canvasSize = ImGui::GetContentRegionAvail();
    f.dl = ImGui::GetWindowDrawList();
    f.st = &st;
    f.dl->PushClipRect(f.canvasPos, {f.canvasPos.x + f.canvasSize.x, f.canvasPos.y + f.canvasSize.y}, true);
    drawGrid(f);
    placeBoxes(doc, st, f);
    frameBoxes(doc, st, f);
    publishAnchors(app, f);
    drawLinks(doc.shownGraph(), f);
    // Also while the canvas itself is held: a link is dropped on a port with the button still down.
    const ImGuiIO& io = ImGui::GetIO();
    const bool canvasHovered = ImGui::IsWindowHovered(ImGuiHoveredFlags_AllowWhenBlockedByActiveItem) && io.MousePos.y >= f.canvasPos.y;
    const Hover h = drawNodes(doc, f, canvasHovered);

    // The canvas takes the mouse for everything below.
    ImGui::SetCursorScreenPos(f.canvasPos);
    ImGui::InvisibleButton("##canvas", {std::max(1.0f, f.canvasSize.x), std::max(1.0f, f.canvasSize.y)},
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight | ImGuiButtonFlags_MouseButtonMiddle);
    const bool hovered = ImGui::IsItemHovered();
    handleClicks(app, st, f, h, hovered);
    dragLink(app, st, f, h);
    moveAndNavigate(doc, st, f, hovered);
    handleKeys(app, st, f, hovered);
    f.dl->PopClipRect();
    drawPopups(app, st);
    ImGui::End();
}

} // namespace kage::view
