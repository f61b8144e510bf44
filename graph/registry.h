#pragma once
// Node types by name. Built-in types and a user's own register the same way.
#include "graph/node_type.h"

#include <map>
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
    const NodeType* find(const std::string& name) const;
    std::vector<const NodeType*> all() const;  // sorted by name
    std::vector<std::string> names() const;

    // The process-wide registry holding the built-in nodes, registered on first use (defined in
    // kage_nodes, so the engine itself does not depend on the node library).
    static Registry& global();

private:
    const Registry* parent_ = nullptr;
    std::map<std::string, std::unique_ptr<NodeType>> types_;
};

// Registers kage's built-in node types (nodes/); defined in kage_nodes.
void registerBuiltinNodes(Registry& registry);

} // namespace kage
