#pragma once
// Public (SDK), installed as <kage/graph/registry.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// Node types by name. Built-in types, a plugin's and a program's own register the same way; a
// name is registered once, and a type stays registered (and alive) as long as its registry.
#include "graph/node_type.h"

#include <map>
#include <set>
#include <memory>
#include <string>
#include <vector>

namespace kage {

class Registry {
public:
    Registry() = default;
    // A registry that also finds every type of `parent` (the built-ins, say), for adding a few
    // types locally without owning the rest.
    explicit Registry(const Registry* parent) : parent_(parent) {}

    // Throws kage::Error when a type of that name is already registered.
    void add(std::unique_ptr<NodeType> type);
    // Moves every type of `from` (not its parent's) into this registry, as coming from `origin`, or
    // none: throws kage::Error naming the first type whose name this registry already has, and
    // where that one came from. The plugin loader registers into a scratch registry and merges.
    void merge(Registry&& from, const std::string& origin);
    const NodeType* find(const std::string& name) const;
    // The plugin file `name` was merged from, "" for a built-in (or a type added directly).
    std::string origin(const std::string& name) const;
    // Whether types from `origin` were merged into this registry (or its parent), even none.
    bool hasMerged(const std::string& origin) const;
    std::vector<const NodeType*> all() const;  // sorted by name
    std::vector<std::string> names() const;

    // The process-wide registry holding the built-in nodes, registered on first use (defined in
    // kage_nodes, so the engine itself does not depend on the node library).
    static Registry& global();

private:
    const Registry* parent_ = nullptr;
    std::map<std::string, std::unique_ptr<NodeType>> types_;
    std::map<std::string, std::string> origins_;  // only the types that came from somewhere
    std::set<std::string> merged_;
};

// Registers kage's built-in node types (nodes/); defined in kage_nodes.
void registerBuiltinNodes(Registry& registry);

} // namespace kage
