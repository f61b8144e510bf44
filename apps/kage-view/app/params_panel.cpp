// The parameters panel: one widget per parameter of the selected node, chosen by the registry's
// type for it (sliders over its range, checkboxes, combos, colour pickers, text and path fields),
// an "auto" switch where the parameter takes one, and a key button that sets or removes a key at
// the current frame, with a mark on animated parameters.
#include "apps/kage-view/app/view_app.h"

#include "core/error.h"
#include "graph/registry.h"

#include <imgui_stdlib.h>

#include <cmath>
#include <sstream>

namespace kage::view {

namespace {

std::string valueText(const ParamSpec& spec, const Value& v)
{
    if (v.automatic) return "auto";
    const int n = componentCount(spec.type);
    if (n == 0) return v.s;
    std::ostringstream os;
    for (int c = 0; c < n; ++c) os << (c ? ", " : "") << v.v[size_t(c)];
    return os.str();
}

std::optional<double> effectiveAuto(ViewApp& app, const std::string& node, const std::string& param)
{
    const ViewerState& v = app.viewer();
    if (!isShadowNode(app.doc(), node) || !v.stats || v.stats->count == 0 || v.statsFor != shadowSourceLink(app.doc(), node)) return std::nullopt;
    try {
        const ShadowRig rig = makeRig(ShadowParams(app.doc(), node, app.doc().frame()), v.statsFrame.width(), v.statsFrame.height(), *v.stats, v.nowStats);
        return effectiveValue(rig, param);
    } catch (const shadow::SceneError&) {
        return std::nullopt;  // values that make no scene: the node's own error says why
    }
}

// Edits are one undo step from the widget's activation to its release.
void trackGesture(Document& doc, const std::string& label)
{
    if (ImGui::IsItemActivated()) doc.beginGesture(label);
    if (ImGui::IsItemDeactivated()) doc.endGesture();
}

void paramRow(ViewApp& app, const std::string& node, const ParamSpec& spec)
{
    Document& doc = app.doc();
    const std::string label = node + "." + spec.name;
    ImGui::PushID(spec.name.c_str());
    Value v = doc.paramAt(node, spec.name);
    const bool animated = doc.animated(node, spec.name);
    const bool keyHere = doc.hasKeyAt(node, spec.name, doc.frame());

    // Key button: filled when there is a key at this frame, outlined when keyed elsewhere.
    if (isNumeric(spec.type)) {
        ImGui::PushStyleColor(ImGuiCol_Button, keyHere ? ImVec4(0.85f, 0.65f, 0.1f, 1) : animated ? ImVec4(0.45f, 0.35f, 0.1f, 1) : ImVec4(0.25f, 0.25f, 0.28f, 1));
        if (ImGui::Button(keyHere ? "K" : "k", {20, 0}))
            app.tryEdit([&] { keyHere ? doc.removeKey(node, spec.name) : doc.setKey(node, spec.name); });
        ImGui::PopStyleColor();
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("%s", keyHere ? "remove the key at this frame" : animated ? "key this frame (animated)" : "key this frame");
        ImGui::SameLine();
    } else {
        ImGui::Dummy({20, 0});
        ImGui::SameLine();
    }
    if (spec.allowAuto) {
        bool isAuto = v.automatic;
        if (ImGui::Checkbox("##auto", &isAuto)) {
            Value nv = v;
            nv.automatic = isAuto;
            if (!isAuto) {
                // Off auto, a parameter starts from what auto gave (the shadow's ground row,
                // light distance, ...), so the picture does not jump.
                nv = Value{spec.defaultValue.v, spec.defaultValue.s, false};
                if (const auto e = effectiveAuto(app, node, spec.name)) nv.v[0] = *e;
            }
            app.tryEdit([&] { isAuto ? doc.setParamText(node, spec.name, "\"auto\"") : doc.setParam(node, spec.name, nv); });
            v = doc.paramAt(node, spec.name);
        }
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("auto");
        ImGui::SameLine();
    }
    ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.6f);
    ImGui::BeginDisabled(v.automatic);
    bool changed = false;
    Value nv = v;
    const std::string id = "##" + spec.name;
    const double lo = spec.min.value_or(-1e6), hi = spec.max.value_or(1e6);
    const bool sliderRange = spec.min && spec.max && std::isfinite(*spec.min) && std::isfinite(*spec.max) && *spec.max - *spec.min <= 1000;
    switch (spec.type) {
    case ParamType::Float: {
        float f = float(v.v[0]);
        changed = sliderRange ? ImGui::SliderFloat(id.c_str(), &f, float(lo), float(hi))
                              : ImGui::DragFloat(id.c_str(), &f, 0.5f, float(lo), float(hi));
        nv.v[0] = f;
        break;
    }
    case ParamType::Int: {
        int i = int(v.v[0]);
        changed = sliderRange ? ImGui::SliderInt(id.c_str(), &i, int(lo), int(hi)) : ImGui::DragInt(id.c_str(), &i, 1, int(lo), int(hi));
        if (spec.even && i % 2) i += 1;
        nv.v[0] = i;
        break;
    }
    case ParamType::Bool: {
        bool b = v.v[0] != 0;
        changed = ImGui::Checkbox(id.c_str(), &b);
        nv.v[0] = b;
        break;
    }
    case ParamType::Enum: {
        if (ImGui::BeginCombo(id.c_str(), v.s.c_str())) {
            for (const std::string& c : spec.choices)
                if (ImGui::Selectable(c.c_str(), c == v.s)) {
                    nv.s = c;
                    changed = true;
                }
            ImGui::EndCombo();
        }
        break;
    }
    case ParamType::String:
    case ParamType::Path: {
        std::string s = v.s;
        // Committed on Enter or when the field loses focus: a half-typed path is not a render.
        if (ImGui::InputText(id.c_str(), &s)) nv.s = s;
        if (ImGui::IsItemDeactivatedAfterEdit()) {
            nv.s = s;
            changed = true;
        }
        break;
    }
    case ParamType::Vec2:
    case ParamType::Vec3: {
        float f[3] = {float(v.v[0]), float(v.v[1]), float(v.v[2])};
        changed = spec.type == ParamType::Vec2 ? ImGui::DragFloat2(id.c_str(), f, 0.5f) : ImGui::DragFloat3(id.c_str(), f, 0.5f);
        for (int c = 0; c < 3; ++c) nv.v[size_t(c)] = f[c];
        break;
    }
    case ParamType::Color: {
        float f[3] = {float(v.v[0]), float(v.v[1]), float(v.v[2])};
        changed = ImGui::ColorEdit3(id.c_str(), f, ImGuiColorEditFlags_Float | ImGuiColorEditFlags_HDR);
        for (int c = 0; c < 3; ++c) nv.v[size_t(c)] = f[c];
        break;
    }
    }
    if (spec.type != ParamType::String && spec.type != ParamType::Path) trackGesture(doc, "edit " + label);
    ImGui::EndDisabled();
    if (changed) app.tryEdit([&] { doc.setParam(node, spec.name, nv); });
    ImGui::SameLine();
    if (animated) ImGui::TextColored({0.95f, 0.75f, 0.2f, 1}, "%s ~", spec.name.c_str());
    else if (doc.isSet(node, spec.name)) ImGui::Text("%s", spec.name.c_str());
    else ImGui::TextDisabled("%s", spec.name.c_str());
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s (%s)%s", spec.doc.c_str(), paramTypeName(spec.type), animated ? "\nanimated: edits set a key at this frame" : "");
    if (ImGui::BeginPopupContextItem("reset")) {
        if (ImGui::MenuItem("Reset to default")) app.tryEdit([&] { doc.resetParam(node, spec.name); });
        ImGui::EndPopup();
    }
    ImGui::PopID();
}

} // namespace

void drawParamsPanel(ViewApp& app, const Rect& r)
{
    Document& doc = app.doc();
    ImGui::SetNextWindowPos({r.x, r.y});
    ImGui::SetNextWindowSize({r.w, r.h});
    ImGui::Begin("Parameters", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    const std::string node = doc.selected();
    if (node.empty()) {
        ImGui::TextDisabled(doc.selection().empty() ? "Select a node to edit its parameters." : "Several nodes are selected.");
        ImGui::End();
        return;
    }
    const NodeDesc* n = doc.shownGraph().find(node);
    if (!n) {
        ImGui::End();
        return;
    }
    ImGui::Text("%s", node.c_str());
    ImGui::SameLine();
    ImGui::TextDisabled("%s", n->group ? (n->group->name + " (group " + n->groupFile + ")").c_str() : n->type.c_str());
    if (doc.insideGroup()) {
        // Inside a group: the group file's values, read-only.
        const NodeType* t = doc.registry().find(n->type);
        ImGui::TextWrapped("Inside group '%s' (read-only). Its promoted parameters are edited on the group node.", doc.groupPath().back().c_str());
        ImGui::Separator();
        if (t)
            for (const ParamSpec& s : t->params()) {
                auto it = n->params.find(s.name);
                const Value v = it == n->params.end() ? s.defaultValue : it->second.at(doc.frame());
                ImGui::Text("%s = %s", s.name.c_str(), valueText(s, v).c_str());
            }
        ImGui::End();
        return;
    }
    if (doc.viewed() != node) {
        if (ImGui::Button("View this node")) doc.setViewed(node);
        ImGui::SameLine();
    }
    if (n->group && ImGui::Button("Enter group")) {
        app.tryEdit([&] { doc.enterGroup(node); });
        app.editor().frameRequested = 2;
    }
    ImGui::Text("frame %d", int(doc.frame()));
    ImGui::SameLine();
    ImGui::TextDisabled("k: key here, ~: animated, right-click: reset");
    ImGui::Separator();
    ImGui::BeginChild("params");
    for (const Document::ParamSection& section : doc.paramSections(node)) {
        if (!section.name.empty() && !ImGui::CollapsingHeader(section.name.c_str(), ImGuiTreeNodeFlags_DefaultOpen)) continue;
        for (const ParamSpec* spec : section.params) paramRow(app, node, *spec);
    }
    ImGui::EndChild();
    ImGui::End();
}

} // namespace kage::view
