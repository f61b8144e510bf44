#pragma once
// Public (SDK), installed as <kage/graph/exec.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// The evaluable form of a document: groups flattened into their leaf nodes, every parameter bound
// to the value that governs it (the outermost promoted value the user set, else the value inside
// the group, else the type's default) and every input bound to the leaf output that feeds it.
// Groups are transparent here, so a group's result has exactly its inner output's hash.
#include "graph/graph.h"

#include <map>
#include <string>
#include <vector>

namespace kage {

class Registry;

struct Source {
    int node = -1;
    int output = 0;
};

struct ExecNode {
    std::string path;  // "shadow/project" for a node inside group node "shadow"
    const NodeType* type = nullptr;
    std::vector<const ParamValue*> params;  // indexed like type->params()
    std::vector<std::optional<Source>> inputs;  // indexed like type->inputs()
    std::string directory;  // of the graph file that holds it, for relative paths
};

class ExecGraph {
public:
    std::vector<ExecNode> nodes;
    std::vector<int> outputs;  // output (Write) nodes, in path order

    int find(const std::string& path) const;  // -1 when absent
    // The leaf output a top-level node's output resolves to (through groups); nothing when the
    // node does not exist or its output is fed by an unconnected group input.
    std::optional<Source> resolve(const std::string& node, const std::string& output = "") const;
    std::map<std::string, std::optional<Source>> topLevelOutputs;  // "node" and "node.output"

    // Keeps the defaults the params point to alive.
    std::vector<std::unique_ptr<ParamValue>> defaults;
};

// Flattens and checks the document: every required input connected (also through group ports),
// no cycle. The ExecGraph points into `graph`, which must outlive it. Throws kage::Error naming
// the node and port.
ExecGraph compile(const Graph& graph, const Registry& registry);

} // namespace kage
