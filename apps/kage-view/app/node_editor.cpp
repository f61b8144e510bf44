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

} // namespace

void drawNodeEditor(ViewApp& app, const Rect& r)
{
    Document& doc = app.doc();
    NodeEditorState& st = app.editor();
    ImGui::SetNextWindowPos({r.x, r.y});
    ImGui::SetNextWindowSize({r.w, r.h});
    ImGui::Begin("Nodes", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                       ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
    // Where we are: the graph, or the group being looked into.
    if (doc.insideGroup()) {
        if (ImGui::Button("< Back")) {
            doc.leaveGroup();
            st.frameRequested = 2;
        }
        ImGui::SameLine();
        std::string crumbs = "graph";
        for (const std::string& g : doc.groupPath()) crumbs += " > " + g;
        ImGui::Text("%s (the group's inside, read-only: edit its promoted parameters on the group node)", crumbs.c_str());
    } else {
        ImGui::TextDisabled("drag ports to connect | Tab or right-click: add | Del: delete | F2: rename | F: frame | double-click: view, enter group");
    }
    const ImVec2 canvasPos = ImGui::GetCursorScreenPos();
    const ImVec2 canvasSize = ImGui::GetContentRegionAvail();
    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->AddRectFilled(canvasPos, {canvasPos.x + canvasSize.x, canvasPos.y + canvasSize.y}, IM_COL32(32, 34, 38, 255));
    dl->PushClipRect(canvasPos, {canvasPos.x + canvasSize.x, canvasPos.y + canvasSize.y}, true);
    // Grid.
    const float grid = 32 * st.zoom;
    for (float x = std::fmod(st.pan.x, grid); x < canvasSize.x; x += grid)
        dl->AddLine({canvasPos.x + x, canvasPos.y}, {canvasPos.x + x, canvasPos.y + canvasSize.y}, IM_COL32(44, 46, 52, 255));
    for (float y = std::fmod(st.pan.y, grid); y < canvasSize.y; y += grid)
        dl->AddLine({canvasPos.x, canvasPos.y + y}, {canvasPos.x + canvasSize.x, canvasPos.y + y}, IM_COL32(44, 46, 52, 255));

    const Graph& g = doc.shownGraph();
    const Registry& reg = doc.registry();
    const auto laid = autoLayout(g);
    std::vector<Box> boxes;
    for (const auto& [name, n] : g.nodes) {
        Box b;
        b.name = name;
        b.type = n.group ? n.group->name : n.type;
        b.group = bool(n.group);
        const auto p = doc.position(name);
        b.pos = p ? ImVec2{float(p->x), float(p->y)} : laid.at(name);
        if (st.moving && st.moveStart.count(name)) {
            const ImVec2 d{(ImGui::GetIO().MousePos.x - st.moveMouse.x) / st.zoom, (ImGui::GetIO().MousePos.y - st.moveMouse.y) / st.zoom};
            b.pos = {float(st.moveStart[name].x) + d.x, float(st.moveStart[name].y) + d.y};
        }
        b.ins = portsOf(reg, n, true);
        b.outs = portsOf(reg, n, false);
        boxes.push_back(std::move(b));
    }
    const auto toScreen = [&](ImVec2 c) { return ImVec2{canvasPos.x + st.pan.x + c.x * st.zoom, canvasPos.y + st.pan.y + c.y * st.zoom}; };
    const auto inPort = [&](const Box& b, size_t i) { return toScreen({b.pos.x, b.pos.y + headerH + portH * (float(i) + 0.5f)}); };
    const auto outPort = [&](const Box& b, size_t i) { return toScreen({b.pos.x + nodeW, b.pos.y + headerH + portH * (float(i) + 0.5f)}); };
    std::map<std::string, const Box*> byName;
    for (const Box& b : boxes) byName[b.name] = &b;

    if (st.frameRequested && !boxes.empty()) {
        // Frame the selection, or everything.
        float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
        for (const Box& b : boxes) {
            if (st.frameRequested == 1 && !doc.selection().empty() && !doc.selection().count(b.name)) continue;
            x0 = std::min(x0, b.pos.x), y0 = std::min(y0, b.pos.y);
            x1 = std::max(x1, b.pos.x + nodeW), y1 = std::max(y1, b.pos.y + b.height());
        }
        if (x1 > x0) {
            st.zoom = std::clamp(std::min(canvasSize.x / (x1 - x0 + 80), canvasSize.y / (y1 - y0 + 60)), 0.3f, 1.5f);
            st.pan = {canvasSize.x / 2 - (x0 + x1) / 2 * st.zoom, canvasSize.y / 2 - (y0 + y1) / 2 * st.zoom};
        }
        st.frameRequested = 0;
    }

    // The ports, for the script's drag-link; the title bars and the canvas's centre, for its
    // click-node, drag-node and expect-centered.
    app.anchors["nodes:centre"] = {canvasPos.x + canvasSize.x / 2, canvasPos.y + canvasSize.y / 2};
    for (const Box& b : boxes) {
        app.anchors["node:" + b.name] = toScreen({b.pos.x + nodeW / 2, b.pos.y + headerH / 2});
        for (size_t i = 0; i < b.ins.size(); ++i) app.anchors["in:" + b.name + "." + b.ins[i].name] = inPort(b, i);
        for (size_t i = 0; i < b.outs.size(); ++i) app.anchors["out:" + b.name + "." + b.outs[i].name] = outPort(b, i);
    }

    // Links.
    const ImU32 linkCol = IM_COL32(200, 200, 120, 255);
    for (const Box& b : boxes) {
        const NodeDesc* n = g.find(b.name);
        for (size_t i = 0; i < b.ins.size(); ++i) {
            auto it = n->inputs.find(b.ins[i].name);
            if (it == n->inputs.end()) continue;
            const ImVec2 to = inPort(b, i);
            ImVec2 from;
            if (it->second.isGroupInput()) {
                from = {canvasPos.x + 4, to.y};
            } else {
                auto src = byName.find(it->second.node);
                if (src == byName.end()) continue;
                size_t o = 0;
                for (size_t k = 0; k < src->second->outs.size(); ++k)
                    if (src->second->outs[k].name == it->second.output) o = k;
                from = outPort(*src->second, o);
            }
            const float dx = std::max(40.0f, std::abs(to.x - from.x) * 0.5f);
            dl->AddBezierCubic(from, {from.x + dx, from.y}, {to.x - dx, to.y}, to, linkCol, 2.0f);
        }
    }

    // Nodes.
    ImGuiIO& io = ImGui::GetIO();
    // Also while the canvas itself is held: a link is dropped on a port with the button still down.
    const bool canvasHovered = ImGui::IsWindowHovered(ImGuiHoveredFlags_AllowWhenBlockedByActiveItem) && io.MousePos.y >= canvasPos.y;
    std::string hoveredNode, hoveredPort;
    bool hoveredOutput = false;
    for (const Box& b : boxes) {
        const ImVec2 p0 = toScreen(b.pos), p1 = toScreen({b.pos.x + nodeW, b.pos.y + b.height()});
        const bool selected = doc.selection().count(b.name) > 0;
        const bool viewed = !doc.insideGroup() && doc.viewed() == b.name;
        dl->AddRectFilled(p0, p1, IM_COL32(58, 62, 70, 255), 4 * st.zoom);
        dl->AddRectFilled(p0, {p1.x, toScreen({0, b.pos.y + headerH}).y}, b.group ? IM_COL32(70, 96, 140, 255) : IM_COL32(84, 90, 100, 255),
                          4 * st.zoom, ImDrawFlags_RoundCornersTop);
        dl->AddRect(p0, p1, selected ? IM_COL32(255, 200, 60, 255) : IM_COL32(20, 20, 20, 255), 4 * st.zoom, 0, selected ? 2.0f : 1.0f);
        if (st.zoom > 0.45f) {
            const std::string label = b.name + (b.name == b.type ? "" : "  " + b.type) + (viewed ? "  [view]" : "");
            dl->AddText({p0.x + 6, p0.y + 4 * st.zoom}, IM_COL32(240, 240, 240, 255), label.c_str());
        }
        for (size_t i = 0; i < b.ins.size(); ++i) {
            const ImVec2 c = inPort(b, i);
            dl->AddCircleFilled(c, portR * st.zoom, b.ins[i].optional ? IM_COL32(150, 150, 150, 255) : IM_COL32(120, 200, 120, 255));
            if (st.zoom > 0.6f) dl->AddText({c.x + 8, c.y - 7}, IM_COL32(200, 200, 200, 255), b.ins[i].name.c_str());
            const float dx = io.MousePos.x - c.x, dy = io.MousePos.y - c.y;
            if (canvasHovered && dx * dx + dy * dy < 81 * st.zoom * st.zoom) hoveredNode = b.name, hoveredPort = b.ins[i].name, hoveredOutput = false;
        }
        for (size_t i = 0; i < b.outs.size(); ++i) {
            const ImVec2 c = outPort(b, i);
            dl->AddCircleFilled(c, portR * st.zoom, IM_COL32(200, 160, 90, 255));
            const float dx = io.MousePos.x - c.x, dy = io.MousePos.y - c.y;
            if (canvasHovered && dx * dx + dy * dy < 81 * st.zoom * st.zoom) hoveredNode = b.name, hoveredPort = b.outs[i].name, hoveredOutput = true;
        }
    }
    std::string hoveredBox;
    if (canvasHovered)
        for (const Box& b : boxes) {
            const ImVec2 p0 = toScreen(b.pos), p1 = toScreen({b.pos.x + nodeW, b.pos.y + b.height()});
            if (io.MousePos.x >= p0.x && io.MousePos.x < p1.x && io.MousePos.y >= p0.y && io.MousePos.y < p1.y) hoveredBox = b.name;
        }

    // The canvas takes the mouse for everything below.
    ImGui::SetCursorScreenPos(canvasPos);
    ImGui::InvisibleButton("##canvas", {std::max(1.0f, canvasSize.x), std::max(1.0f, canvasSize.y)},
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight | ImGuiButtonFlags_MouseButtonMiddle);
    const bool hovered = ImGui::IsItemHovered();
    if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
        if (!hoveredPort.empty()) {
            st.linking = true;
            st.linkNode = hoveredNode;
            st.linkPort = hoveredPort;
            st.linkFromOutput = hoveredOutput;
        } else if (!hoveredBox.empty()) {
            if (!doc.selection().count(hoveredBox) || io.KeyShift) doc.select(hoveredBox, io.KeyShift);
            if (!doc.insideGroup()) {
                st.moving = true;
                st.moveMouse = io.MousePos;
                st.moveStart.clear();
                for (const std::string& n : doc.selection())
                    if (byName.count(n)) st.moveStart[n] = {byName[n]->pos.x, byName[n]->pos.y};
            }
        } else {
            doc.clearSelection();
        }
    }
    if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && !hoveredBox.empty()) {
        st.moving = false;
        const NodeDesc* n = g.find(hoveredBox);
        if (n && n->group) {
            app.tryEdit([&] { doc.enterGroup(hoveredBox); });
            st.frameRequested = 2;
        } else if (!doc.insideGroup()) {
            doc.setViewed(hoveredBox);
        }
    }
    // A link from a node no longer shown (undone, or the group left) is dropped.
    if (st.linking && !byName.count(st.linkNode)) st.linking = false;
    if (st.linking) {
        const ImVec2 from = [&] {
            const Box& b = *byName[st.linkNode];
            const auto& ports = st.linkFromOutput ? b.outs : b.ins;
            for (size_t i = 0; i < ports.size(); ++i)
                if (ports[i].name == st.linkPort) return st.linkFromOutput ? outPort(b, i) : inPort(b, i);
            return io.MousePos;
        }();
        dl->AddBezierCubic(from, {from.x + (st.linkFromOutput ? 50.0f : -50.0f), from.y}, {io.MousePos.x, io.MousePos.y}, io.MousePos,
                           IM_COL32(255, 255, 160, 255), 2.0f);
        if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
            st.linking = false;
            if (!hoveredPort.empty() && hoveredOutput != st.linkFromOutput) {
                const std::string from = st.linkFromOutput ? st.linkNode : hoveredNode;
                const std::string out = st.linkFromOutput ? st.linkPort : hoveredPort;
                const std::string to = st.linkFromOutput ? hoveredNode : st.linkNode;
                const std::string in = st.linkFromOutput ? hoveredPort : st.linkPort;
                app.tryEdit([&] { doc.connect(from, out, to, in); });
            } else if (hoveredPort.empty() && !st.linkFromOutput) {
                // An input dragged off onto nothing comes unplugged.
                app.tryEdit([&] { doc.disconnect(st.linkNode, st.linkPort); });
            }
        }
    }
    if (st.moving && !ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
        st.moving = false;
        const ImVec2 d{(io.MousePos.x - st.moveMouse.x) / st.zoom, (io.MousePos.y - st.moveMouse.y) / st.zoom};
        if (d.x != 0 || d.y != 0) {
            doc.beginGesture("move nodes");
            for (const auto& [n, p] : st.moveStart) doc.moveNode(n, {std::round(p.x + d.x), std::round(p.y + d.y)});
            doc.endGesture();
        }
    }
    // Pan with the middle button or the right button dragged; zoom with the wheel about the mouse.
    if (ImGui::IsItemActive() && (ImGui::IsMouseDragging(ImGuiMouseButton_Middle) || ImGui::IsMouseDragging(ImGuiMouseButton_Right))) {
        st.pan.x += io.MouseDelta.x;
        st.pan.y += io.MouseDelta.y;
    }
    if (hovered && io.MouseWheel != 0) {
        const float old = st.zoom;
        st.zoom = std::clamp(st.zoom * std::pow(1.15f, io.MouseWheel), 0.25f, 3.0f);
        const ImVec2 m{io.MousePos.x - canvasPos.x, io.MousePos.y - canvasPos.y};
        st.pan = {m.x - (m.x - st.pan.x) * st.zoom / old, m.y - (m.y - st.pan.y) * st.zoom / old};
    }
    // Add a node: right-click (without dragging) or Tab.
    const bool rightClick = hovered && ImGui::IsMouseReleased(ImGuiMouseButton_Right) && ImGui::GetMouseDragDelta(ImGuiMouseButton_Right).x == 0 &&
                            ImGui::GetMouseDragDelta(ImGuiMouseButton_Right).y == 0;
    const bool focused = ImGui::IsWindowFocused() && !io.WantTextInput;
    if (!doc.insideGroup() && (rightClick || (focused && ImGui::IsKeyPressed(GLFW_KEY_TAB)))) {
        st.addAt = {(io.MousePos.x - canvasPos.x - st.pan.x) / st.zoom, (io.MousePos.y - canvasPos.y - st.pan.y) / st.zoom};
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
    dl->PopClipRect();

    if (ImGui::BeginPopup("add node")) {
        if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
        ImGui::InputTextWithHint("##search", "search", st.search, sizeof st.search);
        std::vector<std::string> choices = reg.names();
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
    ImGui::End();
}

} // namespace kage::view
