#include "graph/registry.h"

#include "core/error.h"

namespace kage {

namespace {
std::string describeOrigin(const std::string& origin)
{
    return origin.empty() ? "a built-in type" : "a type of the plugin " + origin;
}
} // namespace

void Registry::add(std::unique_ptr<NodeType> type)
{
    const std::string name = type->name();
    if (find(name)) throw Error("node type '" + name + "' is registered twice: it is already " + describeOrigin(origin(name)));
    types_[name] = std::move(type);
}

void Registry::merge(Registry&& from, const std::string& origin)
{
    for (const auto& [name, type] : from.types_)
        if (find(name))
            throw Error("node type '" + name + "' is already " + describeOrigin(this->origin(name)));
    for (auto& [name, type] : from.types_) {
        types_[name] = std::move(type);
        if (!origin.empty()) origins_[name] = origin;
    }
    merged_.insert(origin);
    from.types_.clear();
    from.origins_.clear();
}

bool Registry::hasMerged(const std::string& origin) const
{
    return merged_.count(origin) || (parent_ && parent_->hasMerged(origin));
}

std::string Registry::origin(const std::string& name) const
{
    if (auto it = origins_.find(name); it != origins_.end()) return it->second;
    if (types_.count(name)) return "";
    return parent_ ? parent_->origin(name) : "";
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
