#include "graph/registry.h"

#include "core/error.h"

namespace kage {

void Registry::add(std::unique_ptr<NodeType> type)
{
    const std::string name = type->name();
    if (types_.count(name)) throw Error("node type '" + name + "' is registered twice");
    types_[name] = std::move(type);
}

const NodeType* Registry::find(const std::string& name) const
{
    auto it = types_.find(name);
    return it == types_.end() ? nullptr : it->second.get();
}

std::vector<const NodeType*> Registry::all() const
{
    std::vector<const NodeType*> out;
    for (const auto& [name, t] : types_) out.push_back(t.get());
    return out;
}

std::vector<std::string> Registry::names() const
{
    std::vector<std::string> out;
    for (const auto& [name, t] : types_) out.push_back(name);
    return out;
}

} // namespace kage
