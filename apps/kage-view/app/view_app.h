#pragma once
// The kage-view application: the document and the render worker, the panels' state, and the
// scripted mode that feeds mouse input to the panels. Drawn with Dear ImGui each frame; this
// header keeps ImGui's types to the few the panels share.
#include "apps/kage-view/app/layout.h"
#include "apps/kage-view/model/document.h"
#include "apps/kage-view/model/render_worker.h"
#include "apps/kage-view/model/script.h"
#include "apps/kage-view/model/shadow_controls.h"

#include <imgui.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace kage::view {

// A message shown where the user is looking (beside the mouse) for a few seconds: a refused
// connection, an unreachable shadow tip.
struct Toast {
    std::string text;
    ImVec2 at;
    double until = 0;
};

struct NodeEditorState {
    ImVec2 pan{40, 40};
    float zoom = 1;
    // A link being dragged from a port.
    bool linking = false;
    std::string linkNode, linkPort;
    bool linkFromOutput = true;
    // Nodes being moved: their positions at the start of the drag.
    bool moving = false;
    std::map<std::string, NodePosition> moveStart;
    ImVec2 moveMouse;
    char search[128] = "";
    ImVec2 addAt;
    std::string renaming;
    char renameBuf[128] = "";
    int frameRequested = 2;  // fit on the next frame: 1 the selection, 2 everything
};

struct ViewerState {
    float zoom = 0;  // 0: fit on the next frame
    ImVec2 pan{0, 0};
    int channel = 0;  // 0 RGB, 1 R, 2 G, 3 B, 4 alpha
    bool checker = true;
    bool overlays = true;
    // A local blur region being drawn by a left drag on the picture (1 to 4; 0: none), and where
    // the drag started, in the frame's pixels.
    int drawingRegion = 0;
    ImVec2 drawStart{0, 0};
    unsigned texture = 0;
    int texW = 0, texH = 0;
    Box2i texBox;  // the image region the texture holds
    ImagePtr shown;          // the last finished picture
    RenderResult shownInfo;  // what it is of
    std::string error;       // of the last render, when it failed
    bool textureStale = true;
    // The proxy asked for (0 auto: what the zoom implies, view_region.h; 1 full, 2 half, 4 quarter
    // resolution), and the one `shown` is at: its pixel (x, y) covers the frame's pixels from
    // (x, y) * shownProxy. Everything drawn over the image works in the frame's own pixels.
    int proxy = 0, shownProxy = 1;
    // The frame's pixels on screen (drawn each frame), and the region `shown` was rendered for,
    // in its own (proxy) pixels: the texture holds that.
    Box2i visible;
    std::optional<Box2i> shownRegion;
    // Image (u, v) to screen: screen = origin + zoom (u, v), (u, v) in the frame's own pixels.
    ImVec2 origin;
    std::optional<AlphaStats> stats;  // of the selected shadow node's source, reference frame
    std::optional<AlphaStats> nowStats;  // and at the frame shown (a tracking light follows it)
    Box2i statsFrame;
    std::string statsFor;  // the link they were measured on
    // The selected shadow node's cast, its non-zero bound at the frame shown (the lattice lies on
    // it), in the frame's pixels, and the node it was measured for.
    std::optional<Box2i> shadowBound;
    std::string shadowBoundFor;
};

// The boundary line's width handle sits this many screen pixels right of its tick.
inline float boundaryHandleOffset(double width) { return 16.0f + 6.0f * float(width); }

class ViewApp {
public:
    ViewApp(const Registry& registry, const std::string& graphPath);
    ~ViewApp();

    // One UI frame: posts renders, takes results, draws every panel. Between ImGui::NewFrame and
    // ImGui::Render.
    void draw(float width, float height);
    // The window title: file name, '*' when dirty.
    std::string title() const;
    // The user asked to close the window: true when it may close now (otherwise it asks first).
    bool requestClose();
    bool quitConfirmed() const { return quit_; }

    // Scripted mode. Before ImGui::NewFrame: overrides the mouse with the script's; after a frame
    // is drawn: advances. Errors in an action throw kage::Error naming the script line.
    void setScript(std::vector<ScriptAction> actions) { script_ = std::move(actions); }
    bool scripted() const { return !script_.empty() || scriptIndex_ > 0; }
    void feedScriptInput(ImGuiIO& io);
    // Returns true when the script has run to its end.
    bool advanceScript();
    // A screenshot the script asked for, to be taken after this frame renders ("" for none).
    std::string takeScreenshotRequest();
    // Keyboard input and window events the script sends this frame, for the window's own
    // callbacks to deliver (main.cpp) before ImGui::NewFrame.
    struct ScriptKey {
        std::string key;   // a key name of KeyChord, or a modifier: "ctrl", "shift", "alt"
        bool down = true;
        unsigned ch = 0;   // a typed character instead of a key
        bool close = false;  // the window's close button instead
    };
    std::vector<ScriptKey> takeScriptKeys();

    Document& doc() { return doc_; }
    RenderWorker& worker() { return worker_; }
    NodeEditorState& editor() { return editor_; }
    ViewerState& viewer() { return viewer_; }
    void toast(const std::string& text, ImVec2 at, double seconds = 4);
    // Runs an edit and turns a refusal into a toast at the mouse.
    template <class F>
    bool tryEdit(F&& f)
    {
        try {
            f();
            return true;
        } catch (const std::exception& e) {
            toast(e.what(), ImGui::GetIO().MousePos);
            return false;
        }
    }

    // Named screen points the panels publish each frame, for the script's `drag` targets.
    std::map<std::string, ImVec2> anchors;
    float discRadius = 0;
    ImVec2 discCentre;
    // The shadow node the overlays drive (the selected one), or "".
    std::string shadowNode() const;
    bool renderUpToDate() const;

private:
    void drawMenu();
    void drawTimeline(const Rect& r);
    void drawModals();
    void drawToasts();
    void handleShortcuts();
    void updateRender();
    void startDrag(const ScriptAction& a);
    // advanceScript's parts: whether the script still waits (a drag, frames, a dialog, a render),
    // and each family of actions (true when the verb was one of theirs).
    bool scriptWaits();
    bool runDocumentAction(const ScriptAction& a);
    bool runPointerAction(const ScriptAction& a);
    bool runKeyAction(const ScriptAction& a);

    Document doc_;
    RenderWorker worker_;
    NodeEditorState editor_;
    ViewerState viewer_;
    std::vector<Toast> toasts_;
    bool playing_ = false;
    double playClock_ = 0;
    bool quitAsked_ = false, quit_ = false;
    bool saveAsOpen_ = false;
    char saveAsBuf_[1024] = "";

    // The render last posted, to post again only when what is shown should change.
    struct Wanted {
        uint64_t revision = ~uint64_t(0);
        std::string node, measure, bound;
        double frame = 0;
        int proxy = 1;
        std::optional<Box2i> region;
        bool operator==(const Wanted&) const = default;
    };
    Wanted posted_;
    uint64_t postedId_ = 0;

    // Scripted mode.
    std::vector<ScriptAction> script_;
    size_t scriptIndex_ = 0;
    struct Drag {
        ImVec2 from, to;
        int steps = 12, step = -2;  // -2: hover at `from`; -1: press; 0..steps: move; then release
        bool active = false;
        bool click = false;
        int clicks = 1;  // 2: a double click (the press and release again at once)
        bool doubleClick = false;
    };
    Drag drag_;
    int waitFrames_ = 0;
    bool waitingRender_ = false;
    std::chrono::steady_clock::time_point waitStart_;
    std::string screenshot_;
    std::string where_;
    std::vector<ScriptKey> keys_, keyReleases_;
    std::string dialogShown_;  // the modal dialog drawn this frame, "" for none
    std::string expectDialog_;
    int expectFrames_ = 0;
};

// The panels (one file each).
void drawNodeEditor(ViewApp& app, const Rect& r);
void drawParamsPanel(ViewApp& app, const Rect& r);
void drawViewerPanel(ViewApp& app, const Rect& r);
// Releases the viewer's GL texture.
void releaseViewer(ViewerState& v);

} // namespace kage::view
