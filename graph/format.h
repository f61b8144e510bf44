#pragma once
// Public (SDK), installed as <kage/graph/format.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// The text format: graphs saved as JSON, one object per node, parameters by name, only values that
// differ from their defaults, keys in a stable (sorted) order, and no runtime state. A file kage
// wrote reloads and saves byte-identically. Errors name the file, line and column.
//
//   {
//     "kage": 1,
//     "settings": {"frames": "1-24", "plugins": ["plugins/libexposure.so"]},
//     "nodes": {
//       "character": {"type": "Read", "params": {"file": "frames/walk.####.png"}},
//       "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
//                  "params": {"light_azimuth": {"keys": [[1, 30, "linear"], [24, 60, "linear"]]}}}
//     }
//   }
//
// A group definition is the same form with a "group" section naming its ports and promoted
// parameters; inside it, "@port" links to the group's input port.
#include "graph/graph.h"

#include <string>
#include <vector>

namespace kage {

class Registry;

struct LoadOptions {
    // Folders searched for group files after the referring file's own folder: $KAGE_PATH
    // (colon-separated), then kage's own library of groups.
    std::vector<std::string> searchPath = defaultSearchPath();
    static std::vector<std::string> defaultSearchPath();
    // Where the plugins a graph's `settings.plugins` lists are loaded (graph/plugins.h), before its
    // nodes are read; the registry the graph is read with must find its types (be it, or its
    // child). Null: they are kept in the document but not loaded (tests, fuzzers; a program that
    // loads code only when it says so).
    Registry* plugins = nullptr;
};

Graph loadGraph(const std::string& path, const Registry& registry, const LoadOptions& options = {});
// `path` is used for messages and to resolve relative group files.
Graph parseGraph(const std::string& text, const std::string& path, const Registry& registry,
                 const LoadOptions& options = {});

std::string saveGraph(const Graph& graph, const Registry& registry);
// Writes atomically (a temporary file, then rename). Throws kage::Error naming the file.
void writeGraph(const Graph& graph, const Registry& registry, const std::string& path);

// Parses one parameter value written as in the text format, or as a bare word for strings and
// enums ("auto", "point", a path). Checks it against the spec; `where` prefixes any error.
ParamValue parseParamValue(const std::string& text, const ParamSpec& spec, const std::string& where);
// The value as the text format writes it (compact JSON: a constant, or {"keys": [[frame, value,
// interpolation], ...]}), which parseParamValue reads back to the same value.
std::string paramValueText(const ParamValue& value, const ParamSpec& spec);

// Applies `NODE.PARAM=VALUE` to a top-level node (a group node takes its promoted parameters).
// Throws kage::Error naming the node or parameter that is wrong.
void applySet(Graph& graph, const Registry& registry, const std::string& assignment);

} // namespace kage
