#include "apps/kage-view/app/view_app.h"

#include "apps/kage-view/model/view_region.h"

#include "core/error.h"

#include <GLFW/glfw3.h>

#include <cmath>
#include <filesystem>
#include <thread>

namespace kage::view {

ViewApp::ViewApp(const Registry& registry, const std::string& graphPath) : doc_(registry), worker_(registry)
{
    doc_.open(graphPath);
    if (!doc_.viewed().empty()) doc_.select(doc_.viewed());
    for (const auto& [name, n] : doc_.graph().nodes)
        if (isShadowNode(doc_, name)) {
            // The shadow is what this viewer is for: start with it selected.
            doc_.select(name);
            break;
        }
}

ViewApp::~ViewApp() { releaseViewer(viewer_); }

std::string ViewApp::title() const
{
    const std::string name = doc_.path().empty() ? "untitled" : std::filesystem::path(doc_.path()).filename().string();
    return "kage-view - " + name + (doc_.dirty() ? " *" : "");
}

std::string ViewApp::shadowNode() const
{
    if (doc_.insideGroup()) return "";
    const std::string s = doc_.selected();
    return !s.empty() && isShadowNode(doc_, s) ? s : "";
}

void ViewApp::toast(const std::string& text, ImVec2 at, double seconds)
{
    toasts_.push_back({text, at, ImGui::GetTime() + seconds});
}

bool ViewApp::requestClose()
{
    if (!doc_.dirty() || quit_) return true;
    quitAsked_ = true;
    return false;
}

bool ViewApp::renderUpToDate() const
{
    return !worker_.busy() && viewer_.shownInfo.id == postedId_ && postedId_ != 0;
}

// ---- Rendering -------------------------------------------------------------------------------

void ViewApp::updateRender()
{
    Wanted w;
    w.revision = doc_.revision();
    w.node = doc_.viewed();
    w.frame = doc_.frame();
    // Auto proxy: what the zoom implies; the region on screen, once a picture has told the frame.
    w.proxy = viewer_.proxy != 0 ? viewer_.proxy : viewer_.zoom > 0 ? proxyForZoom(viewer_.zoom) : 1;
    if (viewer_.shown && viewer_.zoom > 0) {
        const int p = viewer_.shownProxy;
        const Box2i frame{0, 0, viewer_.shown->frameWidth() * p, viewer_.shown->frameHeight() * p};
        w.region = requestRegion(viewer_.visible, frame);
    }
    const std::string shadow = shadowNode();
    if (!shadow.empty()) w.measure = shadowSourceLink(doc_, shadow);
    // The lattice's handles lie on the shadow's cast (the Shadow group's `project`, what its
    // Lattice deforms) when the group has them.
    if (!shadow.empty() && doc_.paramSpec(shadow, "lattice_point_0_0")) w.bound = shadow + "/project";
    if (!w.node.empty() && !(w == posted_)) {
        RenderRequest r;
        r.graph = doc_.snapshot();
        r.node = w.node;
        r.frame = w.frame;
        r.measure = w.measure;
        r.bound = w.bound;
        r.revision = w.revision;
        r.proxy = w.proxy;
        r.region = w.region;
        if (!shadow.empty() && doc_.paramSpec(shadow, "reference_frame")) {
            const Value ref = doc_.paramAt(shadow, "reference_frame");
            if (!ref.automatic) r.referenceFrame = int(ref.v[0]);
        }
        postedId_ = worker_.request(std::move(r));
        posted_ = w;
    }
    if (auto res = worker_.take()) {
        if (res->image) {
            viewer_.shown = res->image;
            viewer_.shownProxy = res->request.proxy;
            viewer_.shownRegion.reset();
            if (res->request.region) viewer_.shownRegion = atProxy(*res->request.region, res->request.proxy);
            viewer_.error.clear();
            viewer_.textureStale = true;
        } else {
            viewer_.error = res->error;
        }
        if (res->image) {
            viewer_.shadowBound = res->bound;
            viewer_.shadowBoundFor = res->request.bound;
        }
        if (res->stats) {
            viewer_.stats = res->stats;
            viewer_.nowStats = res->nowStats;
            viewer_.statsFrame = res->statsFrame;
            viewer_.statsFor = res->request.measure;
        }
        viewer_.shownInfo = std::move(*res);
    }
}

// ---- The frame -------------------------------------------------------------------------------

void ViewApp::draw(float width, float height)
{
    updateRender();
    handleShortcuts();
    const Layout l = layoutFor(width, height);
    drawMenu();
    drawViewerPanel(*this, l.viewer);
    drawNodeEditor(*this, l.nodes);
    drawParamsPanel(*this, l.params);
    drawTimeline(l.timeline);
    drawModals();
    drawToasts();
}

void ViewApp::handleShortcuts()
{
    ImGuiIO& io = ImGui::GetIO();
    if (io.WantTextInput) return;
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Z)) {
        if (io.KeyShift) doc_.redo();
        else doc_.undo();
    }
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Y)) doc_.redo();
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_S)) {
        if (io.KeyShift || doc_.path().empty()) saveAsOpen_ = true;
        else tryEdit([&] { doc_.save(); });
    }
    if (!io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_SPACE)) playing_ = !playing_;
}

void ViewApp::drawMenu()
{
    if (!ImGui::BeginMainMenuBar()) return;
    if (ImGui::BeginMenu("File")) {
        if (ImGui::MenuItem("Save", "Ctrl+S", false, !doc_.path().empty())) tryEdit([&] { doc_.save(); });
        if (ImGui::MenuItem("Save As...", "Ctrl+Shift+S")) saveAsOpen_ = true;
        ImGui::Separator();
        if (ImGui::MenuItem("Quit")) {
            if (requestClose()) quit_ = true;
        }
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Edit")) {
        if (ImGui::MenuItem(("Undo " + doc_.undoLabel()).c_str(), "Ctrl+Z", false, doc_.canUndo())) doc_.undo();
        if (ImGui::MenuItem(("Redo " + doc_.redoLabel()).c_str(), "Ctrl+Shift+Z", false, doc_.canRedo())) doc_.redo();
        ImGui::EndMenu();
    }
    ImGui::TextDisabled("%s", title().c_str() + std::string("kage-view - ").size());
    ImGui::EndMainMenuBar();
}

void ViewApp::drawTimeline(const Rect& r)
{
    ImGui::SetNextWindowPos({r.x, r.y});
    ImGui::SetNextWindowSize({r.w, r.h});
    ImGui::Begin("Timeline", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    const FrameRange range = doc_.frameRange();
    if (ImGui::Button(playing_ ? "Pause" : "Play")) playing_ = !playing_;
    ImGui::SameLine();
    if (ImGui::Button("|<")) doc_.setFrame(range.first);
    ImGui::SameLine();
    if (ImGui::Button("<")) doc_.setFrame(std::max<double>(range.first, doc_.frame() - 1));
    ImGui::SameLine();
    if (ImGui::Button(">")) doc_.setFrame(std::min<double>(range.last, doc_.frame() + 1));
    ImGui::SameLine();
    if (ImGui::Button(">|")) doc_.setFrame(range.last);
    ImGui::SameLine();
    int f = int(doc_.frame());
    ImGui::SetNextItemWidth(-1);
    if (ImGui::SliderInt("##frame", &f, range.first, std::max(range.first, range.last), "frame %d")) doc_.setFrame(f);
    if (playing_) {
        // 24 frames a second, each shown once its render finishes, so playback never outruns the
        // renderer: a slow frame plays slowly rather than being skipped.
        playClock_ += ImGui::GetIO().DeltaTime;
        if (playClock_ >= 1.0 / 24 && renderUpToDate()) {
            playClock_ = 0;
            doc_.setFrame(doc_.frame() >= range.last ? range.first : doc_.frame() + 1);
        }
    }
    ImGui::End();
}

void ViewApp::drawModals()
{
    dialogShown_.clear();
    // A dialog's button, published for the script's press-button.
    const auto button = [&](const char* label) {
        const bool pressed = ImGui::Button(label);
        const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
        anchors[std::string("button:") + label] = {(a.x + b.x) / 2, (a.y + b.y) / 2};
        return pressed;
    };
    if (saveAsOpen_) {
        ImGui::OpenPopup("Save As");
        if (saveAsBuf_[0] == 0) std::snprintf(saveAsBuf_, sizeof saveAsBuf_, "%s", doc_.path().c_str());
        saveAsOpen_ = false;
    }
    if (ImGui::BeginPopupModal("Save As", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        dialogShown_ = "Save As";
        ImGui::Text("Save the graph as (relative Read paths stay as written):");
        ImGui::SetNextItemWidth(500);
        const bool enter = ImGui::InputText("##path", saveAsBuf_, sizeof saveAsBuf_, ImGuiInputTextFlags_EnterReturnsTrue);
        if (button("Save") || enter) {
            if (tryEdit([&] { doc_.saveAs(saveAsBuf_); })) ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (button("Cancel")) ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
    }
    if (quitAsked_) {
        ImGui::OpenPopup("Unsaved changes");
        quitAsked_ = false;
    }
    if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        dialogShown_ = "Unsaved changes";
        ImGui::Text("%s has unsaved changes.", doc_.path().empty() ? "The graph" : doc_.path().c_str());
        if (button("Save and quit")) {
            if (doc_.path().empty()) {
                saveAsOpen_ = true;
                ImGui::CloseCurrentPopup();
            } else if (tryEdit([&] { doc_.save(); })) {
                quit_ = true;
                ImGui::CloseCurrentPopup();
            }
        }
        ImGui::SameLine();
        if (button("Quit without saving")) {
            quit_ = true;
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (button("Cancel")) ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
    }
}

void ViewApp::drawToasts()
{
    const double now = ImGui::GetTime();
    std::erase_if(toasts_, [&](const Toast& t) { return t.until < now; });
    ImDrawList* dl = ImGui::GetForegroundDrawList();
    float dy = 0;
    for (const Toast& t : toasts_) {
        const ImVec2 at{t.at.x + 16, t.at.y + 16 + dy};
        const ImVec2 size = ImGui::CalcTextSize(t.text.c_str(), nullptr, false, 420);
        dl->AddRectFilled({at.x - 6, at.y - 4}, {at.x + size.x + 6, at.y + size.y + 4}, IM_COL32(120, 30, 30, 235), 4);
        dl->AddText(nullptr, 0, at, IM_COL32(255, 240, 240, 255), t.text.c_str(), nullptr, 420);
        dy += size.y + 12;
    }
}

// ---- Scripted mode ---------------------------------------------------------------------------

void ViewApp::feedScriptInput(ImGuiIO& io)
{
    // A scripted double click is two clicks three UI frames apart, which a slow build (the
    // sanitizers, software OpenGL) can stretch past ImGui's 0.3 s; single clicks keep the default,
    // so two separate clicks of a script are never taken for one double click.
    io.MouseDoubleClickTime = drag_.active && drag_.doubleClick ? 60.0f : 0.30f;
    if (!drag_.active) {
        // Keep the real pointer out of the way: only the script moves the mouse.
        io.MouseDown[0] = false;
        return;
    }
    const Drag& d = drag_;
    if (d.step <= -1) {
        io.MousePos = d.from;
        io.MouseDown[0] = d.step == -1;
    } else if (d.step <= d.steps) {
        const float t = float(d.step) / float(std::max(1, d.steps));
        io.MousePos = {d.from.x + t * (d.to.x - d.from.x), d.from.y + t * (d.to.y - d.from.y)};
        io.MouseDown[0] = true;
    } else {
        io.MousePos = d.to;
        io.MouseDown[0] = false;
    }
}

void ViewApp::startDrag(const ScriptAction& a)
{
    drag_ = Drag{};
    drag_.active = true;
    if (a.verb == "click") {
        drag_.from = drag_.to = {float(a.numbers[0]), float(a.numbers[1])};
        drag_.steps = 0;
        return;
    }
    if (a.verb == "mouse-drag") {
        drag_.from = {float(a.numbers[0]), float(a.numbers[1])};
        drag_.to = {float(a.numbers[2]), float(a.numbers[3])};
        if (a.numbers.size() > 4) drag_.steps = int(a.numbers[4]);
        return;
    }
    if (a.verb == "drag-link") {
        // From the output port (the node's first unless named) to the input port, as drawn now.
        std::string from = a.args[0];
        if (from.find('.') == std::string::npos) {
            const NodeDesc* n = doc_.shownGraph().find(from);
            if (!n) throw Error(a.where() + ": drag-link: no node '" + from + "'");
            const auto& outs = doc_.outputs(from);
            if (outs.empty()) throw Error(a.where() + ": drag-link: node '" + from + "' has no output");
            from += "." + outs.front().name;
        }
        const auto out = anchors.find("out:" + from), in = anchors.find("in:" + a.args[1]);
        if (out == anchors.end()) throw Error(a.where() + ": drag-link: no output port " + from + " in the node editor");
        if (in == anchors.end()) throw Error(a.where() + ": drag-link: no input port " + a.args[1] + " in the node editor");
        drag_.from = out->second;
        drag_.to = in->second;
        if (a.numbers.size() > 0) drag_.steps = std::max(1, int(a.numbers[0]));
        return;
    }
    // drag CONTROL ...: from where the control is drawn now to its target.
    const std::string& control = a.args[0];
    const auto anchor = anchors.find(control);
    if (anchor == anchors.end())
        throw Error(a.where() + ": drag " + control + ": the control is not on screen (select a shadow node first; is the viewer showing a picture?)");
    drag_.from = anchor->second;
    const auto image = [&](double u, double v) { return ImVec2{viewer_.origin.x + float(u) * viewer_.zoom, viewer_.origin.y + float(v) * viewer_.zoom}; };
    size_t next = 2;
    if (control == "light-handle") {
        drag_.to = {discCentre.x + float(a.numbers[0]) * discRadius, discCentre.y + float(a.numbers[1]) * discRadius};
    } else if (control == "ground-line") {
        drag_.to = {drag_.from.x, image(0, a.numbers[0]).y};
        next = 1;
    } else if (control == "blur-region-new") {
        // Drawn from one image point to another.
        drag_.from = image(a.numbers[0], a.numbers[1]);
        drag_.to = image(a.numbers[2], a.numbers[3]);
        next = 4;
    } else if (control == "boundary-width") {
        const ImVec2 tick = anchors.at("boundary-width-tick");
        drag_.to = {tick.x + boundaryHandleOffset(a.numbers[0]), tick.y};
        next = 1;
    } else {
        drag_.to = image(a.numbers[0], a.numbers[1]);
    }
    if (a.numbers.size() > next) drag_.steps = std::max(1, int(a.numbers[next]));
}

std::vector<ViewApp::ScriptKey> ViewApp::takeScriptKeys()
{
    std::vector<ScriptKey> out;
    std::swap(out, keys_);
    std::swap(keys_, keyReleases_);  // a key pressed this frame goes up on the next
    return out;
}

std::string ViewApp::takeScreenshotRequest()
{
    std::string s;
    std::swap(s, screenshot_);
    return s;
}

bool ViewApp::scriptWaits()
{
    if (drag_.active) {
        ++drag_.step;
        if (drag_.step > drag_.steps + 1 && drag_.clicks > 1) {
            --drag_.clicks;
            drag_.step = -1;  // press again, within the double-click time
        } else if (drag_.step > drag_.steps + 1) {
            drag_.active = false;  // released, and one frame after
        }
        return true;
    }
    if (waitFrames_ > 0) {
        --waitFrames_;
        return true;
    }
    if (!expectDialog_.empty()) {
        if (dialogShown_ == expectDialog_) {
            expectDialog_.clear();
        } else if (--expectFrames_ <= 0) {
            const std::string want = expectDialog_;
            expectDialog_.clear();
            throw Error(where_ + ": expect-dialog: no dialog '" + want + "' is open" + (dialogShown_.empty() ? "" : " ('" + dialogShown_ + "' is)"));
        }
        return true;
    }
    if (!waitingRender_) return false;
    if (!renderUpToDate()) {
        if (std::chrono::steady_clock::now() - waitStart_ > std::chrono::seconds(300)) throw Error(where_ + ": wait-render: no render finished in 300 s");
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        return true;
    }
    waitingRender_ = false;
    if (!viewer_.error.empty()) throw Error(where_ + ": wait-render: the render failed: " + viewer_.error);
    // One more frame, so the picture that arrived is drawn (and its texture uploaded).
    waitFrames_ = 1;
    return true;
}

bool ViewApp::runDocumentAction(const ScriptAction& a)
{
    const auto nodeParam = [&](const std::string& s) {
        const size_t dot = s.find('.');
        return std::pair<std::string, std::string>{s.substr(0, dot), s.substr(dot + 1)};
    };
    if (a.verb == "select") doc_.select(a.args[0]);
    else if (a.verb == "view") doc_.setViewed(a.args[0]);
    else if (a.verb == "frame") doc_.setFrame(a.numbers[0]);
    else if (a.verb == "set") {
        const auto [n, p] = nodeParam(a.args[0]);
        doc_.setParamText(n, p, a.args[1]);
    } else if (a.verb == "key") {
        const auto [n, p] = nodeParam(a.args[0]);
        doc_.setKey(n, p);
    } else if (a.verb == "unkey") {
        const auto [n, p] = nodeParam(a.args[0]);
        doc_.removeKey(n, p);
    } else if (a.verb == "undo") doc_.undo();
    else if (a.verb == "redo") doc_.redo();
    else if (a.verb == "enter") doc_.enterGroup(a.args[0]);
    else if (a.verb == "leave") doc_.leaveGroup();
    else if (a.verb == "wait") waitFrames_ = int(a.numbers[0]);
    else if (a.verb == "wait-render") {
        waitingRender_ = true;
        waitStart_ = std::chrono::steady_clock::now();
    } else if (a.verb == "save") {
        if (a.args.empty()) doc_.save();
        else doc_.saveAs(a.args[0]);
    } else if (a.verb == "screenshot") screenshot_ = a.args[0];
    else if (a.verb == "proxy") viewer_.proxy = int(a.numbers[0]);
    else return false;
    return true;
}

bool ViewApp::runPointerAction(const ScriptAction& a)
{
    if (a.verb == "drag" || a.verb == "drag-link" || a.verb == "mouse-drag" || a.verb == "click") {
        startDrag(a);
    } else if (a.verb == "click-node" || a.verb == "double-click-node" || a.verb == "drag-node") {
        const auto n = anchors.find("node:" + a.args[0]);
        if (n == anchors.end()) throw Error(a.where() + ": " + a.verb + ": no node '" + a.args[0] + "' in the node editor");
        drag_ = Drag{};
        drag_.active = true;
        drag_.from = drag_.to = n->second;
        drag_.steps = 0;
        if (a.verb == "double-click-node") drag_.clicks = 2, drag_.doubleClick = true;
        if (a.verb == "drag-node") {
            drag_.to = {n->second.x + float(a.numbers[0]), n->second.y + float(a.numbers[1])};
            drag_.steps = a.numbers.size() > 2 ? std::max(1, int(a.numbers[2])) : 12;
        }
    } else if (a.verb == "expect-centered") {
        const auto n = anchors.find("node:" + a.args[0]), c = anchors.find("nodes:centre");
        if (n == anchors.end() || c == anchors.end()) throw Error(a.where() + ": expect-centered: no node '" + a.args[0] + "' in the node editor");
        const float dx = n->second.x - c->second.x, dy = n->second.y - c->second.y;
        // Framing centres the node's box; its title bar is half a box above the centre.
        if (std::abs(dx) > 4 || std::abs(dy) > 60)
            throw Error(a.where() + ": expect-centered: node '" + a.args[0] + "' is " + std::to_string(int(dx)) + ", " + std::to_string(int(dy)) +
                        " pixels from the node editor's centre");
    } else if (a.verb == "press-button") {
        const auto b = anchors.find("button:" + a.args[0]);
        if (b == anchors.end()) throw Error(a.where() + ": press-button: no button '" + a.args[0] + "' on screen");
        drag_ = Drag{};
        drag_.active = true;
        drag_.from = drag_.to = b->second;
        drag_.steps = 0;
    } else {
        return false;
    }
    return true;
}

bool ViewApp::runKeyAction(const ScriptAction& a)
{
    if (a.verb == "press") {
        // Modifiers go down first and up last, as fingers do; the release comes a frame later.
        const KeyChord k = parseKeyChord(a.args[0]);
        std::vector<std::string> order;
        if (k.ctrl) order.push_back("ctrl");
        if (k.shift) order.push_back("shift");
        if (k.alt) order.push_back("alt");
        order.push_back(k.key);
        for (const std::string& n : order) keys_.push_back({n, true});
        for (auto it = order.rbegin(); it != order.rend(); ++it) keyReleases_.push_back({*it, false});
    } else if (a.verb == "type") {
        for (unsigned char c : a.args[0]) keys_.push_back({"", true, c});
    } else if (a.verb == "close") {
        keys_.push_back({"", true, 0, true});
    } else if (a.verb == "expect-dialog") {
        expectDialog_ = a.args[0];
        expectFrames_ = 10;
    } else {
        return false;
    }
    return true;
}

bool ViewApp::advanceScript()
{
    if (scriptWaits()) return false;
    if (scriptIndex_ >= script_.size()) return true;
    const ScriptAction& a = script_[scriptIndex_++];
    where_ = a.where();
    try {
        // The script's parser has checked every verb, so one of these takes it.
        if (!runDocumentAction(a) && !runPointerAction(a) && !runKeyAction(a)) throw Error("internal: no action '" + a.verb + "'");
    } catch (const Error& e) {
        const std::string msg = e.what();
        if (msg.rfind(a.where(), 0) == 0) throw;
        throw Error(a.where() + ": " + msg);
    }
    // Let the UI draw what the action changed before the next one reads it.
    if (!drag_.active && !waitingRender_ && expectDialog_.empty()) waitFrames_ = 1;
    return false;
}

} // namespace kage::view
