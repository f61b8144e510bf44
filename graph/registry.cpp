#include "graph/registry.h"

#include "core/error.h"

namespace kage {

void Registry::add(std::unique_ptr<NodeType> type)
{
    const std::string name = type->name();
    if (types_.count(name) || (parent_ && parent_->find(name))) throw Error("node type '" + name + "' is registered twice");
    types_[name] = std::move(type);
}

const NodeType* Registry::find(const std::string& name) const
{
    auto it = types_.find(name);
    if (it != types_.end()) return it->second.get();
    return parent_ ? parent_->find(name) : nullptr;
}

std::vector<const NodeType*> Registry::all() const
{
    std::map<std::string, const NodeType*> merged;
    if (parent_)
        for (const NodeType* t : parent_->all()) merged[t->name()] = t;
    for (const auto& [name, t] : types_) merged[name] = t.get();
    std::vector<const NodeType*> out;
    for (const auto& [name, t] : merged) out.push_back(t);
    return out;
}

std::vector<std::string> Registry::names() const
{
    std::vector<std::string> out;
    for (const NodeType* t : all()) out.push_back(t->name());
    return out;
}

} // namespace kage
