// The viewer panel: the viewed node's picture at the current frame (the last finished render),
// fit, zoom and pan, RGB or one channel, a checkerboard under transparency, the pixel under the
// cursor, the frame and the data window outlined; and, when a shadow node is selected, the
// paper's controls drawn over it: the light disc with a distance slider, the ground line, the
// shift handle, the declination, and the shadow's tip to drag.
#include "apps/kage-view/app/view_app.h"

#include "core/colour.h"
#include "core/error.h"
#include "nodes/local_blur.h"

#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace kage::view {

namespace {

constexpr int checkerSize = 8;

void uploadTexture(ViewerState& v)
{
    const Image& img = *v.shown;
    // What was rendered: the region asked for, else the frame and whatever lies beyond it.
    const Box2i box = v.shownRegion ? *v.shownRegion : unite(img.frame(), img.dataWindow());
    const int w = std::max(1, box.width()), h = std::max(1, box.height());
    std::vector<float> rgba(size_t(w) * size_t(h) * 4);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int ix = box.x0 + x, iy = box.y0 + y;
            float p[4] = {img.at(ix, iy, 0), img.at(ix, iy, 1), img.at(ix, iy, 2), img.at(ix, iy, 3)};
            float* o = &rgba[(size_t(y) * size_t(w) + size_t(x)) * 4];
            // Premultiplied over the checkerboard (or black): one addition, in scene-linear.
            const int cx = ix * v.shownProxy / checkerSize, cy = iy * v.shownProxy / checkerSize;  // squares of the frame's pixels
            const float bg = !v.checker ? 0.0f : ((cx + cy) & 1) ? 0.18f : 0.08f;
            if (v.channel == 0) {
                for (int c = 0; c < 3; ++c) o[c] = p[c] + (1 - p[3]) * bg;
            } else {
                const float s = p[v.channel == 4 ? 3 : v.channel - 1];
                o[0] = o[1] = o[2] = s;
            }
            o[3] = 1;
        }
    // The view transform: scene-linear to the display's sRGB, with OpenColorIO. Alpha shown as
    // data, untransformed.
    if (v.channel != 4 && colour::hasSpace("sRGB")) colour::convert(rgba.data(), size_t(w) * size_t(h), colour::sceneLinear(), "sRGB");
    std::vector<unsigned char> bytes(rgba.size());
    for (size_t i = 0; i < rgba.size(); ++i) bytes[i] = (unsigned char)std::lround(std::clamp(rgba[i], 0.0f, 1.0f) * 255);
    if (!v.texture) glGenTextures(1, &v.texture);
    glBindTexture(GL_TEXTURE_2D, v.texture);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
    v.texW = w;
    v.texH = h;
    v.texBox = box;
    v.textureStale = false;
}

// A round handle the mouse can grab; true while it is dragged.
bool handle(const char* id, ImVec2 at, float radius, ImU32 colour, ImDrawList* dl, Document& doc, const std::string& label)
{
    ImGui::SetCursorScreenPos({at.x - radius, at.y - radius});
    ImGui::InvisibleButton(id, {2 * radius, 2 * radius});
    const bool hot = ImGui::IsItemHovered() || ImGui::IsItemActive();
    dl->AddCircleFilled(at, radius * (hot ? 0.8f : 0.6f), colour);
    dl->AddCircle(at, radius * 0.8f, IM_COL32(0, 0, 0, 200), 0, 1.5f);
    if (ImGui::IsItemActivated()) doc.beginGesture(label);
    if (ImGui::IsItemDeactivated()) doc.endGesture();
    return ImGui::IsItemActive();
}

// A local blur polygon's corners as LocalBlur reads them (nodes/local_blur.h); none when
// malformed (the node says why in the render's error).
std::vector<glm::dvec2> polygonCorners(const std::string& text)
{
    std::vector<Vec2> corners;
    std::string why;
    if (!parsePolygon(text, corners, why)) return {};
    std::vector<glm::dvec2> out;
    for (const Vec2& c : corners) out.push_back({c[0], c[1]});
    return out;
}

std::string polygonText(const std::vector<glm::dvec2>& corners)
{
    std::string s;
    char buf[64];
    for (const auto& c : corners) {
        std::snprintf(buf, sizeof buf, "%s%.1f,%.1f", s.empty() ? "" : " ", c.x, c.y);
        s += buf;
    }
    return s;
}

// The paper's future work, shaped where the shadow falls (docs/shadow-extensions.md): each enabled
// local blur ellipse, drawn, with a handle at its centre and one at its radius corner (a polygon:
// one at each corner, and its centroid's, which moves it whole); the
// lattice's points on the shadow's cast; and the boundary line's width, a handle on a short
// ruler under the feet. Each drag is one undo step and keys a parameter that is animated
// (Document::setParam).
template <class ToScreen, class ToImage>
void drawShapingControls(ViewApp& app, const std::string& node, std::optional<glm::dvec2> foot, ToScreen toScreen, ToImage toImage, ImDrawList* dl)
{
    Document& doc = app.doc();
    const ViewerState& v = app.viewer();
    const ImGuiIO& io = ImGui::GetIO();
    const auto has = [&](const std::string& p) { return doc.paramSpec(node, p) != nullptr; };
    const auto vec = [&](const std::string& p) {
        const Value x = doc.paramAt(node, p);
        return glm::dvec2(x.v[0], x.v[1]);
    };
    const auto mouse = [&] { return toImage(io.MousePos); };

    for (int n = 1; n <= 4; ++n) {
        const std::string r = "local_blur_region" + std::to_string(n);
        if (!has(r) || doc.paramAt(node, r).v[0] == 0) continue;
        const std::string id = "blur-region" + std::to_string(n);
        const std::string label = "drag " + node + " local blur region " + std::to_string(n);
        if (doc.paramAt(node, r + "_shape").s == "polygon") {
            // The corners, each its own handle, and the centroid, which moves them all.
            std::vector<glm::dvec2> corners = polygonCorners(doc.paramAt(node, r + "_points").s);
            if (corners.size() < 3) continue;
            std::vector<ImVec2> outline;
            glm::dvec2 centroid(0);
            for (const auto& c : corners) outline.push_back(toScreen(c)), centroid += c / double(corners.size());
            dl->AddPolyline(outline.data(), int(outline.size()), IM_COL32(230, 120, 255, 200), ImDrawFlags_Closed, 1.5f);
            const auto write = [&](const std::vector<glm::dvec2>& pts) {
                Value v;
                v.s = polygonText(pts);
                doc.setParam(node, r + "_points", v);
            };
            app.anchors[id] = toScreen(centroid);
            if (handle(("##" + id).c_str(), toScreen(centroid), 7, IM_COL32(230, 120, 255, 255), dl, doc, label))
                app.tryEdit([&] {
                    const glm::dvec2 d = mouse() - centroid;
                    std::vector<glm::dvec2> moved = corners;
                    for (auto& c : moved) c += d;
                    write(moved);
                });
            if (ImGui::IsItemHovered()) ImGui::SetTooltip("local blur region %d: drag to move the polygon (%s_points)", n, r.c_str());
            for (size_t k = 0; k < corners.size(); ++k) {
                const std::string cid = id + "-point-" + std::to_string(k);
                app.anchors[cid] = toScreen(corners[k]);
                if (handle(("##" + cid).c_str(), toScreen(corners[k]), 5, IM_COL32(230, 120, 255, 255), dl, doc, label + " corner"))
                    app.tryEdit([&] {
                        std::vector<glm::dvec2> moved = corners;
                        moved[k] = mouse();
                        write(moved);
                    });
            }
            continue;
        }
        const glm::dvec2 c = vec(r + "_center"), rad = vec(r + "_radius");
        std::vector<ImVec2> outline;
        for (int k = 0; k < 64; ++k) {
            const double t = 2 * M_PI * k / 64;
            outline.push_back(toScreen(c + glm::dvec2(rad.x * std::cos(t), rad.y * std::sin(t))));
        }
        dl->AddPolyline(outline.data(), int(outline.size()), IM_COL32(230, 120, 255, 200), ImDrawFlags_Closed, 1.5f);
        app.anchors[id] = toScreen(c);
        if (handle(("##" + id).c_str(), toScreen(c), 7, IM_COL32(230, 120, 255, 255), dl, doc, label))
            app.tryEdit([&] {
                const glm::dvec2 m = mouse();
                doc.setParam(node, r + "_center", numberValue(m.x, m.y));
            });
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("local blur region %d: drag to move it (%s_center)", n, r.c_str());
        const ImVec2 corner = toScreen(c + rad);
        app.anchors[id + "-radius"] = corner;
        if (handle(("##" + id + "r").c_str(), corner, 6, IM_COL32(230, 120, 255, 255), dl, doc, label + " radius"))
            app.tryEdit([&] {
                const glm::dvec2 m = mouse();
                doc.setParam(node, r + "_radius", numberValue(std::max(1.0, std::abs(m.x - c.x)), std::max(1.0, std::abs(m.y - c.y))));
            });
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("local blur region %d: drag to size it (%s_radius)", n, r.c_str());
    }

    // The lattice, on the cast's bound at this frame (placement bound) or its box.
    if (has("lattice_point_0_0")) {
        std::optional<Box2i> box;
        if (doc.paramAt(node, "lattice_placement").s == "box") {
            const glm::dvec2 c = vec("lattice_box_center"), sz = vec("lattice_box_size");
            box = Box2i{int(std::floor(c.x - sz.x / 2)), int(std::floor(c.y - sz.y / 2)), int(std::ceil(c.x + sz.x / 2)), int(std::ceil(c.y + sz.y / 2))};
        } else if (v.shadowBound && v.shadowBoundFor == node + "/project") {
            box = v.shadowBound->grown(int(std::ceil(doc.paramAt(node, "lattice_margin").v[0])));
        }
        if (box && !box->empty()) {
            const int n = std::clamp(int(doc.paramAt(node, "lattice_size").v[0]), 2, 6);
            ImVec2 at[6][6];
            glm::dvec2 rest[6][6];
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    rest[i][j] = {box->x0 + box->width() * j / double(n - 1), box->y0 + box->height() * i / double(n - 1)};
                    at[i][j] = toScreen(rest[i][j] + vec("lattice_point_" + std::to_string(i) + "_" + std::to_string(j)));
                }
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    if (j + 1 < n) dl->AddLine(at[i][j], at[i][j + 1], IM_COL32(255, 200, 80, 120), 1);
                    if (i + 1 < n) dl->AddLine(at[i][j], at[i + 1][j], IM_COL32(255, 200, 80, 120), 1);
                }
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    const std::string p = "lattice_point_" + std::to_string(i) + "_" + std::to_string(j);
                    const std::string id = "lattice-" + std::to_string(i) + "-" + std::to_string(j);
                    app.anchors[id] = at[i][j];
                    if (handle(("##" + id).c_str(), at[i][j], 5, IM_COL32(255, 200, 80, 255), dl, doc, "drag " + node + " " + p))
                        app.tryEdit([&] {
                            const glm::dvec2 m = mouse() - rest[i][j];
                            doc.setParam(node, p, numberValue(m.x, m.y));
                        });
                    if (ImGui::IsItemHovered()) ImGui::SetTooltip("lattice point: drag to deform the shadow (%s)", p.c_str());
                }
        }
    }

    // The boundary line's width: a handle 16 + 6 x width screen pixels right of a tick under the feet.
    if (has("boundary_width") && foot) {
        const ImVec2 f = toScreen(*foot);
        const ImVec2 tick{f.x - 40, f.y + 30};
        app.anchors["boundary-width-tick"] = tick;
        const double width = doc.paramAt(node, "boundary_width").v[0];
        const ImVec2 h{tick.x + boundaryHandleOffset(width), tick.y};
        dl->AddLine({tick.x, tick.y - 5}, {tick.x, tick.y + 5}, IM_COL32(120, 200, 255, 220), 2);
        dl->AddLine(tick, h, IM_COL32(120, 200, 255, 160), 1);
        app.anchors["boundary-width"] = h;
        if (handle("##boundary", h, 6, IM_COL32(120, 200, 255, 255), dl, doc, "drag " + node + " boundary width"))
            app.tryEdit([&] {
                const double w = std::max(0.0, (io.MousePos.x - tick.x - 16.0) / 6.0);
                doc.setParam(node, "boundary_width", numberValue(std::round(w * 4) / 4));
            });
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("boundary_width %.2f: drag right to widen the shadow's boundary line", width);
    }
}

// A left drag on the picture (not on a handle) draws a new local blur region: the first one not
// enabled becomes an ellipse inscribed in the dragged box, as one undo step. Called right after
// the canvas's button, whose state it reads.
void drawRegionByDragging(ViewApp& app, const std::string& node)
{
    Document& doc = app.doc();
    ViewerState& v = app.viewer();
    const ImGuiIO& io = ImGui::GetIO();
    const auto toImage = [&](ImVec2 s) { return ImVec2((s.x - v.origin.x) / v.zoom, (s.y - v.origin.y) / v.zoom); };
    int free = 0;
    for (int n = 4; n >= 1; --n) {
        const std::string r = "local_blur_region" + std::to_string(n);
        if (doc.paramSpec(node, r) && doc.paramAt(node, r).v[0] == 0) free = n;
    }
    // Where a scripted drag starts: the canvas's centre (the drag gives its own points).
    if (free) app.anchors["blur-region-new"] = {v.origin.x, v.origin.y};
    if (ImGui::IsItemActivated() && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && free) {
        v.drawingRegion = free;
        v.drawStart = toImage(io.MousePos);
        doc.beginGesture("draw " + node + " local blur region " + std::to_string(free));
    }
    if (v.drawingRegion && ImGui::IsItemActive() && ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
        const ImVec2 now = toImage(io.MousePos);
        const double rx = std::abs(now.x - v.drawStart.x) / 2, ry = std::abs(now.y - v.drawStart.y) / 2;
        if (rx >= 1 && ry >= 1) {
            const std::string r = "local_blur_region" + std::to_string(v.drawingRegion);
            app.tryEdit([&] {
                doc.setParam(node, r, numberValue(1));
                doc.setParam(node, r + "_shape", [] {
                    Value e;
                    e.s = "ellipse";
                    return e;
                }());
                doc.setParam(node, r + "_center", numberValue((now.x + v.drawStart.x) / 2.0, (now.y + v.drawStart.y) / 2.0));
                doc.setParam(node, r + "_radius", numberValue(rx, ry));
            });
        }
    }
    if (v.drawingRegion && !ImGui::IsItemActive()) {
        v.drawingRegion = 0;
        doc.endGesture();
    }
}

void drawShadowControls(ViewApp& app, const std::string& node, ImVec2 canvasPos, ImVec2 canvasSize, ImDrawList* dl)
{
    Document& doc = app.doc();
    ViewerState& v = app.viewer();
    if (!v.stats || v.statsFor != shadowSourceLink(doc, node) || v.stats->count == 0) {
        ImGui::SetCursorScreenPos({canvasPos.x + 8, canvasPos.y + canvasSize.y - 24});
        ImGui::TextDisabled(v.stats && v.stats->count == 0 ? "shadow controls: the reference frame has no opaque pixel"
                                                           : "shadow controls: measuring the reference frame...");
        return;
    }
    const ShadowParams p(doc, node, doc.frame());
    const shadow::SceneParams& h = p.handles();
    const double W = v.statsFrame.width(), H = v.statsFrame.height();
    ShadowRig rig;
    try {
        rig = makeRig(p, W, H, *v.stats, v.nowStats);
    } catch (const shadow::SceneError& e) {
        // The node's own error (a layer behind the camera, say): no scene to draw handles on.
        ImGui::SetCursorScreenPos({canvasPos.x + 8, canvasPos.y + canvasSize.y - 24});
        ImGui::TextDisabled("shadow controls: %s", e.what());
        return;
    }
    const ImGuiIO& io = ImGui::GetIO();
    const auto toScreen = [&](glm::dvec2 q) { return ImVec2{v.origin.x + float(q.x) * v.zoom, v.origin.y + float(q.y) * v.zoom}; };
    const auto toImage = [&](ImVec2 s) { return glm::dvec2((s.x - v.origin.x) / v.zoom, (s.y - v.origin.y) / v.zoom); };
    const auto set2 = [&](const char* a, double x, const char* b, double y) {
        app.tryEdit([&] {
            doc.setParam(node, a, numberValue(x));
            doc.setParam(node, b, numberValue(y));
        });
    };

    // The ground line and the horizon.
    const float gy = toScreen({0, H / 2 - rig.ground.yg}).y;
    const float x0 = toScreen({0, 0}).x, x1 = toScreen({W, 0}).x;
    dl->AddLine({x0, gy}, {x1, gy}, IM_COL32(80, 220, 255, 220), 2);
    dl->AddText({x0 + 4, gy - 16}, IM_COL32(80, 220, 255, 255), p.isAuto(h.groundRow) ? "ground_row (auto)" : "ground_row");
    const float hy = toScreen({0, H / 2 - rig.camera.cy}).y;
    dl->AddLine({x0, hy}, {x1, hy}, IM_COL32(255, 255, 255, 60), 1);

    // Handles, smallest first so they win over the line and the canvas beneath.
    if (const auto tip = tipPoint(rig); tip && !rig.placed) {
        const ImVec2 s = toScreen(*tip);
        app.anchors["shadow-tip"] = s;
        if (handle("##tip", s, 9, IM_COL32(255, 120, 60, 255), dl, doc, "drag " + node + " shadow tip")) {
            std::string why;
            if (const auto a = solveTip(rig, toImage(io.MousePos), &why)) set2("light_azimuth", a->azimuth, "light_elevation", a->elevation);
            else dl->AddText({io.MousePos.x + 14, io.MousePos.y + 10}, IM_COL32(255, 120, 120, 255), why.c_str());
        }
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("shadow tip: drag to place the shadow (solves light_azimuth, light_elevation)");
    }
    if (const auto foot = footPoint(rig)) {
        const ImVec2 s = toScreen(*foot);
        app.anchors["shift-handle"] = s;
        if (handle("##shift", s, 8, IM_COL32(120, 255, 120, 255), dl, doc, "drag " + node + " shift")) {
            if (const auto sh = shiftForFoot(rig, toImage(io.MousePos)))
                app.tryEdit([&] { doc.setParam(node, "shift", numberValue(sh->x, sh->y)); });
        }
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("shift: drag the shadow along the ground");
    }

    // The light controller: a disc seen from above in the corner, the viewer's side down.
    const float R = std::min(60.0f, canvasSize.y * 0.22f);
    const ImVec2 c{canvasPos.x + canvasSize.x - R - 24, canvasPos.y + canvasSize.y - R - 70};
    app.discCentre = c;
    app.discRadius = R;
    dl->AddCircleFilled(c, R + 6, IM_COL32(20, 20, 24, 200));
    dl->AddCircle(c, R, IM_COL32(200, 200, 200, 200), 48, 1.5f);
    dl->AddCircle(c, R * 0.5f, IM_COL32(200, 200, 200, 80), 48, 1);
    dl->AddLine({c.x - R, c.y}, {c.x + R, c.y}, IM_COL32(255, 255, 255, 140), 2);  // the layer plane
    dl->AddText({c.x - R, c.y + R + 2}, IM_COL32(200, 200, 200, 255), "viewer");
    dl->AddText({c.x - R - 4, c.y - R - 14}, IM_COL32(200, 200, 200, 255), "light");
    const double azimuth = p.get(h.lightAzimuth), elevation = p.get(h.lightElevation);
    if (!rig.placed) {
        const glm::dvec2 d = discFromLight(azimuth, elevation);
        const ImVec2 hp{c.x + float(d.x) * R, c.y + float(d.y) * R};
        dl->AddLine(c, hp, IM_COL32(255, 230, 120, 160), 1);
        app.anchors["light-handle"] = hp;
        if (handle("##light", hp, 8, IM_COL32(255, 230, 120, 255), dl, doc, "drag " + node + " light")) {
            const LightAngles a = lightFromDisc({(io.MousePos.x - c.x) / R, (io.MousePos.y - c.y) / R});
            set2("light_azimuth", a.azimuth, "light_elevation", a.elevation);
        }
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("light: angle is light_azimuth, distance from the centre is 90 - light_elevation");
    } else {
        dl->AddText({c.x - R, c.y - 7}, IM_COL32(255, 160, 120, 255), "light_position set");
    }
    char text[64];
    std::snprintf(text, sizeof text, "az %.1f  el %.1f", azimuth, elevation);
    dl->AddText({c.x - R, c.y + R + 16}, IM_COL32(255, 230, 120, 255), text);
    // Distance and declination sliders under the disc.
    ImGui::SetCursorScreenPos({c.x - R - 6, c.y + R + 32});
    ImGui::PushItemWidth(2 * R + 12);
    float dist = float(rig.distance);
    if (ImGui::SliderFloat("##distance", &dist, float(H) * 0.25f, float(H) * 8, "distance %.0f", ImGuiSliderFlags_Logarithmic))
        app.tryEdit([&] { doc.setParam(node, "light_distance", numberValue(dist)); });
    if (ImGui::IsItemActivated()) doc.beginGesture("edit " + node + ".light_distance");
    if (ImGui::IsItemDeactivated()) doc.endGesture();
    ImGui::SetCursorScreenPos({c.x - R - 6, c.y + R + 52});
    float decl = float(p.get(h.declination));
    if (ImGui::SliderFloat("##declination", &decl, 1, 179, "declination %.1f"))
        app.tryEdit([&] { doc.setParam(node, "declination", numberValue(decl)); });
    if (ImGui::IsItemActivated()) doc.beginGesture("edit " + node + ".declination");
    if (ImGui::IsItemDeactivated()) doc.endGesture();
    ImGui::PopItemWidth();

    // The ground line itself, grabbed anywhere along it.
    const float grip = x0 + (x1 - x0) * 0.1f;
    app.anchors["ground-line"] = {grip, gy};
    ImGui::SetCursorScreenPos({x0, gy - 5});
    ImGui::InvisibleButton("##ground", {std::max(1.0f, x1 - x0), 10});
    if (ImGui::IsItemHovered() || ImGui::IsItemActive()) dl->AddLine({x0, gy}, {x1, gy}, IM_COL32(160, 240, 255, 255), 4);
    if (ImGui::IsItemActivated()) doc.beginGesture("drag " + node + " ground line");
    if (ImGui::IsItemDeactivated()) doc.endGesture();
    if (ImGui::IsItemActive()) {
        const double row = std::clamp(toImage(io.MousePos).y, 0.0, H);
        app.tryEdit([&] { doc.setParam(node, "ground_row", numberValue(std::round(row * 2) / 2)); });
    }

    drawShapingControls(app, node, footPoint(rig), toScreen, toImage, dl);
}

} // namespace

void releaseViewer(ViewerState& v)
{
    if (v.texture) glDeleteTextures(1, &v.texture);
    v.texture = 0;
}

void drawViewerPanel(ViewApp& app, const Rect& r)
{
    Document& doc = app.doc();
    ViewerState& v = app.viewer();
    app.anchors.clear();
    ImGui::SetNextWindowPos({r.x, r.y});
    ImGui::SetNextWindowSize({r.w, r.h});
    ImGui::Begin("Viewer", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                        ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
    if (ImGui::Button("Fit")) v.zoom = 0;
    ImGui::SameLine();
    if (ImGui::Button("1:1") && v.shown) {
        const ImVec2 avail = ImGui::GetContentRegionAvail();
        v.zoom = 1;
        v.pan = {(avail.x - float(v.shown->frameWidth() * v.shownProxy)) / 2, (avail.y - float(v.shown->frameHeight() * v.shownProxy)) / 2};
    }
    ImGui::SameLine();
    ImGui::SetNextItemWidth(70);
    // Proxy: the engine renders at a half or a quarter of the resolution (Evaluator::setProxy),
    // so a drag stays smooth on large frames; the controls keep working in the frame's pixels.
    const char* proxies[] = {"auto", "full", "1/2", "1/4"};
    int proxyIndex = v.proxy == 4 ? 3 : v.proxy == 2 ? 2 : v.proxy == 1 ? 1 : 0;
    if (ImGui::Combo("##proxy", &proxyIndex, proxies, 4)) v.proxy = proxyIndex == 3 ? 4 : proxyIndex == 2 ? 2 : proxyIndex == 1 ? 1 : 0;
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("proxy: auto (what the zoom shows), or render at full, half or quarter resolution");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(80);
    const char* channels[] = {"RGB", "R", "G", "B", "alpha"};
    if (ImGui::Combo("##channel", &v.channel, channels, 5)) v.textureStale = true;
    ImGui::SameLine();
    if (ImGui::Checkbox("checker", &v.checker)) v.textureStale = true;
    ImGui::SameLine();
    ImGui::Checkbox("controls", &v.overlays);
    ImGui::SameLine();
    ImGui::TextDisabled("| %s @ %d%s", doc.viewed().c_str(), int(doc.frame()), app.renderUpToDate() ? "" : "  rendering...");
    if (!v.error.empty()) {
        ImGui::SameLine();
        ImGui::TextColored({1, 0.4f, 0.4f, 1}, "render failed (hover)");
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", v.error.c_str());
    }
    const ImVec2 canvasPos = ImGui::GetCursorScreenPos();
    const ImVec2 canvasSize{ImGui::GetContentRegionAvail().x, std::max(1.0f, ImGui::GetContentRegionAvail().y - 18)};
    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->AddRectFilled(canvasPos, {canvasPos.x + canvasSize.x, canvasPos.y + canvasSize.y}, IM_COL32(24, 24, 26, 255));
    dl->PushClipRect(canvasPos, {canvasPos.x + canvasSize.x, canvasPos.y + canvasSize.y}, true);
    if (v.shown) {
        if (v.textureStale) uploadTexture(v);
        const float P = float(v.shownProxy);
        const float W = float(v.shown->frameWidth()) * P, H = float(v.shown->frameHeight()) * P;
        if (v.zoom <= 0) {
            v.zoom = std::min(canvasSize.x / W, canvasSize.y / H) * 0.96f;
            v.pan = {(canvasSize.x - W * v.zoom) / 2, (canvasSize.y - H * v.zoom) / 2};
        }
        v.origin = {canvasPos.x + v.pan.x, canvasPos.y + v.pan.y};
        // The frame's pixels on screen: what the next render asks for (ViewApp::updateRender).
        v.visible = {int(std::floor((canvasPos.x - v.origin.x) / v.zoom)), int(std::floor((canvasPos.y - v.origin.y) / v.zoom)),
                     int(std::ceil((canvasPos.x + canvasSize.x - v.origin.x) / v.zoom)), int(std::ceil((canvasPos.y + canvasSize.y - v.origin.y) / v.zoom))};
        const auto toScreen = [&](float u, float vv) { return ImVec2{v.origin.x + u * v.zoom, v.origin.y + vv * v.zoom}; };
        dl->AddImage((ImTextureID)(intptr_t)v.texture, toScreen(float(v.texBox.x0) * P, float(v.texBox.y0) * P),
                     toScreen(float(v.texBox.x1) * P, float(v.texBox.y1) * P));
        const Box2i f = v.shown->frame(), d = v.shown->dataWindow();
        dl->AddRect(toScreen(float(f.x0) * P, float(f.y0) * P), toScreen(float(f.x1) * P, float(f.y1) * P), IM_COL32(230, 230, 230, 160));
        if (!d.empty()) dl->AddRect(toScreen(float(d.x0) * P, float(d.y0) * P), toScreen(float(d.x1) * P, float(d.y1) * P), IM_COL32(240, 200, 60, 200));
    } else {
        dl->AddText({canvasPos.x + 12, canvasPos.y + 12}, IM_COL32(200, 200, 200, 255), v.error.empty() ? "rendering..." : v.error.c_str());
    }
    const std::string shadow = app.shadowNode();
    if (v.shown && v.overlays && !shadow.empty()) drawShadowControls(app, shadow, canvasPos, canvasSize, dl);
    dl->PopClipRect();

    // The canvas: pan with the middle or right button, zoom with the wheel about the mouse.
    ImGui::SetCursorScreenPos(canvasPos);
    ImGui::InvisibleButton("##image", canvasSize, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight | ImGuiButtonFlags_MouseButtonMiddle);
    ImGuiIO& io = ImGui::GetIO();
    if (ImGui::IsItemActive() && (ImGui::IsMouseDragging(ImGuiMouseButton_Middle) || ImGui::IsMouseDragging(ImGuiMouseButton_Right))) {
        v.pan.x += io.MouseDelta.x;
        v.pan.y += io.MouseDelta.y;
    }
    if (v.shown && v.overlays && !shadow.empty()) drawRegionByDragging(app, shadow);
    if (ImGui::IsItemHovered() && io.MouseWheel != 0 && v.zoom > 0) {
        const float old = v.zoom;
        v.zoom = std::clamp(v.zoom * std::pow(1.2f, io.MouseWheel), 0.02f, 64.0f);
        const ImVec2 m{io.MousePos.x - canvasPos.x, io.MousePos.y - canvasPos.y};
        v.pan = {m.x - (m.x - v.pan.x) * v.zoom / old, m.y - (m.y - v.pan.y) * v.zoom / old};
    }
    // The pixel under the cursor, as the engine holds it: scene-linear, premultiplied. Positions in
    // the frame's pixels; at a proxy, the proxy pixel that covers it.
    if (v.shown && ImGui::IsWindowHovered()) {
        const int p = v.shownProxy;
        const int x = int(std::floor((io.MousePos.x - v.origin.x) / v.zoom)), y = int(std::floor((io.MousePos.y - v.origin.y) / v.zoom));
        const int px = x >= 0 ? x / p : -((-x + p - 1) / p), py = y >= 0 ? y / p : -((-y + p - 1) / p);
        const Box2i& d = v.shown->dataWindow();
        ImGui::Text("%d, %d   R %.4f  G %.4f  B %.4f  A %.4f   (scene-linear, premultiplied)   frame %dx%d  data window %d,%d-%d,%d%s", x, y,
                    v.shown->at(px, py, 0), v.shown->at(px, py, 1), v.shown->at(px, py, 2), v.shown->at(px, py, 3), v.shown->frameWidth() * p,
                    v.shown->frameHeight() * p, d.x0 * p, d.y0 * p, d.x1 * p, d.y1 * p, p == 1 ? "" : p == 2 ? "   proxy 1/2" : "   proxy 1/4");
    } else if (v.shown) {
        ImGui::TextDisabled("render %.0f ms%s", v.shownInfo.seconds * 1000, v.shownProxy == 1 ? "" : v.shownProxy == 2 ? " at 1/2" : " at 1/4");
    }
    ImGui::End();
}

} // namespace kage::view
