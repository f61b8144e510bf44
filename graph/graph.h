#pragma once
// Public (SDK), installed as <kage/graph/graph.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// The document: a graph as the user edits and saves it. Nodes by name, each with its type, the
// parameters that differ from their defaults, its input connections and free-form UI metadata.
// A group node refers to a group definition (another graph file with an interface); evaluation
// never sees groups: compile() (graph/exec.h) flattens them.
#include "graph/node_type.h"
#include "graph/param.h"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace kage {

inline constexpr int formatVersion = 1;
inline const std::string groupTypeName = "Group";

// A connection to an output: `node` names a node of the same graph, or is "@port" for an input
// port of the enclosing group; `output` is empty for a node's first output.
struct Link {
    std::string node;
    std::string output;
    bool operator==(const Link&) const = default;
    bool isGroupInput() const { return !node.empty() && node[0] == '@'; }
    std::string groupPort() const { return node.substr(1); }
    std::string text() const { return output.empty() ? node : node + "." + output; }
};

// The one rule for the names of nodes and of the ports and parameters a group declares: ASCII
// letters and digits, '_' and '-'. A name then never holds the '.' of a link ("node.output"), the '@' of a
// group port, the '=' of --set NODE.PARAM=VALUE, or a space a shell would split.
bool validName(const std::string& name);
// The refusal of a name that breaks it: "<what> '<name>' may hold only ASCII letters and digits, '_' and '-'".
std::string invalidNameMessage(const std::string& what, const std::string& name);

struct GroupDef;

struct NodeDesc {
    std::string name;
    std::string type;                      // a registered type, or "Group"
    std::string groupFile;                 // for a Group: the file as written in the graph
    std::shared_ptr<const GroupDef> group; // for a Group: the loaded definition
    std::map<std::string, ParamValue> params;  // only values set by the user
    std::map<std::string, Link> inputs;
    std::string metadata;                  // UI metadata (node position, ...) as compact JSON, or ""
};

struct PromotedParam {
    std::string name;
    ParamSpec spec;  // the first target's, with its value in the group as default
    std::vector<std::pair<std::string, std::string>> targets;  // (inner node, parameter)
};

struct Graph;

// A group definition: a graph with an interface of ports and promoted parameters.
struct GroupDef {
    std::string name;
    std::string doc;
    std::string path;  // the file it was loaded from
    std::vector<PortSpec> inputs;
    std::vector<PortSpec> outputs;
    std::map<std::string, Link> outputLinks;  // output port -> inner output
    std::vector<PromotedParam> params;
    std::shared_ptr<const Graph> graph;

    const PromotedParam* param(const std::string& n) const;
    const PromotedParam* promotionOf(const std::string& node, const std::string& param) const;
};

struct GraphSettings {
    std::string frames;      // the shot's frame list, "" for Evaluator::graphFrameRange()
    std::string ocioConfig;  // "" for $OCIO or the built-in config
    // Plugin files the graph's node types come from, as written (relative to the graph's folder).
    std::vector<std::string> plugins;
    bool operator==(const GraphSettings&) const = default;
};

struct Graph {
    std::string path;  // where it was loaded from, for messages and relative paths; may be empty
    GraphSettings settings;
    std::map<std::string, NodeDesc> nodes;
    // Present when this graph is a group definition (its file has a "group" section).
    std::optional<GroupDef> interface;

    NodeDesc* find(const std::string& name);
    const NodeDesc* find(const std::string& name) const;
    // Renames node `from` (which exists) to `to` (a free, valid name), and every link from it with
    // it: what kage-view's rename and the Python module's are, once.
    void rename(const std::string& from, const std::string& to);
    std::string directory() const;  // of `path`, for resolving relative file parameters
};

// The parameter spec of `param` on `node`, whatever its kind (a type's or a group's promoted one).
const ParamSpec* findParamSpec(const NodeDesc& node, const NodeType* type, const std::string& param);

} // namespace kage
