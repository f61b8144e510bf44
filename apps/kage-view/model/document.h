#pragma once
// The viewer's document: a graph as the user edits it in kage-view, with the selection, the
// current frame, the group being looked into, and undo and redo of every edit. No window, no
// ImGui: the app draws it, the tests drive it directly.
//
// Undo keeps a snapshot of the whole graph before each edit. A graph is a few dozen small nodes
// (groups are shared by pointer), so a copy costs microseconds, and one mechanism covers every
// edit, present and future, with no inverse to get wrong. A drag is one edit: between
// beginGesture() and endGesture() only the first change takes a snapshot.
//
// Refused edits (a type mismatch, a cycle, an unknown parameter, an out-of-range value, a name in
// use) throw kage::Error with the message the UI shows; the graph is then unchanged.
#include "graph/graph.h"
#include "graph/node_type.h"

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace kage {
class Registry;
}

namespace kage::view {

// A numeric parameter value (float, int, bool, vec2, vec3, colour).
inline Value numberValue(double x, double y = 0, double z = 0)
{
    Value v;
    v.v = {x, y, z};
    return v;
}

struct NodePosition {
    double x = 0, y = 0;
};

class Document {
public:
    explicit Document(const Registry& registry);

    // Loads a graph file (throws kage::Error naming file, line and column). Clears the history.
    void open(const std::string& path);
    // Writes the text format to the graph's own file, or to `path` (which becomes its file).
    void save();
    void saveAs(const std::string& path);
    const std::string& path() const { return graph_.path; }
    bool dirty() const { return revision_ != savedRevision_; }
    // Changes with every edit, undo and redo: what a render request is keyed by.
    uint64_t revision() const { return revision_; }

    const Graph& graph() const { return graph_; }
    const Registry& registry() const { return registry_; }
    // A copy of the graph for a render on another thread, shared until the next edit.
    std::shared_ptr<const Graph> snapshot() const;

    // ---- Looking into groups. Inside a group the inner graph is shown read-only: it is the
    // group file's, shared by every node that instantiates it; its promoted parameters are edited
    // on the group node.
    const std::vector<std::string>& groupPath() const { return groupPath_; }
    const Graph& shownGraph() const;
    bool insideGroup() const { return !groupPath_.empty(); }
    void enterGroup(const std::string& node);
    void leaveGroup();

    // ---- Selection (of nodes in the shown graph) and the viewed node.
    const std::set<std::string>& selection() const { return selection_; }
    void select(const std::string& node, bool add = false);
    void clearSelection() { selection_.clear(); }
    // The single selected node, or "".
    std::string selected() const;
    const std::string& viewed() const { return viewed_; }
    void setViewed(const std::string& node);

    // ---- Frames.
    double frame() const { return frame_; }
    void setFrame(double f) { frame_ = f; }
    // The shot's first and last frame: settings.frames, else the range `kage render` takes
    // (Evaluator::graphFrameRange).
    FrameRange frameRange() const;

    // ---- Parameters of top-level nodes (promoted ones on group nodes).
    const ParamSpec* paramSpec(const std::string& node, const std::string& param) const;
    std::vector<const ParamSpec*> paramSpecs(const std::string& node) const;
    // The same, grouped by the sections their node types declare (ParamSpec::section), in the
    // order each section first appears; parameters without a section come first, under "".
    struct ParamSection {
        std::string name;
        std::vector<const ParamSpec*> params;
    };
    std::vector<ParamSection> paramSections(const std::string& node) const;
    // The value that governs the parameter at `frame`: the node's own, else its default.
    Value paramAt(const std::string& node, const std::string& param, double frame) const;
    Value paramAt(const std::string& node, const std::string& param) const { return paramAt(node, param, frame_); }
    bool isSet(const std::string& node, const std::string& param) const;
    bool animated(const std::string& node, const std::string& param) const;
    bool hasKeyAt(const std::string& node, const std::string& param, double frame) const;

    // Sets the value at the current frame: a key there when the parameter is animated, else the
    // constant. Checked against the spec.
    void setParam(const std::string& node, const std::string& param, const Value& value);
    // Sets it from text as a graph file writes it ("40", "[1, 0]", "auto", {"keys": ...}).
    void setParamText(const std::string& node, const std::string& param, const std::string& text);
    // Back to the default (the value no longer appears in the file).
    void resetParam(const std::string& node, const std::string& param);
    // Keys the value the parameter has at the current frame, or removes the key there.
    void setKey(const std::string& node, const std::string& param);
    void removeKey(const std::string& node, const std::string& param);

    // ---- Nodes and links of the top-level graph.
    // `type` is a registered node type, or a group file ("shadow.kage") found as graph files
    // find theirs. Returns the new node's name: `name`, or the type's name in lower case, made
    // unique with a number.
    std::string addNode(const std::string& type, const std::string& name = "", std::optional<NodePosition> pos = std::nullopt);
    void deleteNodes(std::set<std::string> nodes);
    void renameNode(const std::string& from, const std::string& to);
    void moveNode(const std::string& node, NodePosition pos);
    std::optional<NodePosition> position(const std::string& node) const;
    // Connects output `output` ("" for the first) of `from` to input `input` of `to`, replacing
    // what fed it. Refused when a port does not exist, their types differ, or it makes a cycle.
    void connect(const std::string& from, const std::string& output, const std::string& to, const std::string& input);
    void disconnect(const std::string& to, const std::string& input);

    // The ports of a node (a type's, or a group's interface).
    const std::vector<PortSpec>& inputs(const std::string& node) const;
    const std::vector<PortSpec>& outputs(const std::string& node) const;

    // ---- History.
    bool canUndo() const { return !undo_.empty(); }
    bool canRedo() const { return !redo_.empty(); }
    std::string undoLabel() const { return undo_.empty() ? "" : undo_.back().label; }
    std::string redoLabel() const { return redo_.empty() ? "" : redo_.back().label; }
    void undo();
    void redo();
    void beginGesture(const std::string& label);
    void endGesture();
    bool inGesture() const { return gesture_.has_value(); }

private:
    struct Step {
        std::string label;
        Graph before;
        uint64_t revision;  // the revision the graph had
    };
    NodeDesc& editableNode(const std::string& node, const char* what);
    const NodeDesc& node(const std::string& name) const;
    // Records the graph before an edit; every mutation calls it first.
    void record(const std::string& label);
    void changed();
    const NodeType* typeOf(const NodeDesc& n) const;
    bool upstream(const std::string& from, const std::string& target) const;

    const Registry& registry_;
    Graph graph_;
    std::vector<Step> undo_, redo_;
    std::optional<std::string> gesture_;
    bool gestureRecorded_ = false;
    uint64_t revision_ = 0, savedRevision_ = 0, nextRevision_ = 1;
    mutable std::shared_ptr<const Graph> snapshot_;
    mutable uint64_t snapshotRevision_ = ~uint64_t(0);
    mutable std::optional<FrameRange> range_;
    mutable uint64_t rangeRevision_ = ~uint64_t(0);

    std::vector<std::string> groupPath_;
    std::set<std::string> selection_;
    std::string viewed_;
    double frame_ = 1;
};

} // namespace kage::view
