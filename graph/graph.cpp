#include "graph/graph.h"

#include <cctype>
#include <filesystem>

namespace kage {

bool validName(const std::string& name)
{
    if (name.empty()) return false;
    for (char c : name)
        if (!(std::isalnum((unsigned char)c) || c == '_' || c == '-')) return false;  // C locale: ASCII only
    return true;
}

std::string invalidNameMessage(const std::string& what, const std::string& name)
{
    return what + " '" + name + "' may hold only ASCII letters and digits, '_' and '-'";
}

const PromotedParam* GroupDef::param(const std::string& n) const
{
    for (const auto& p : params)
        if (p.name == n) return &p;
    return nullptr;
}

const PromotedParam* GroupDef::promotionOf(const std::string& node, const std::string& param) const
{
    for (const auto& p : params)
        for (const auto& [n, q] : p.targets)
            if (n == node && q == param) return &p;
    return nullptr;
}

NodeDesc* Graph::find(const std::string& name)
{
    auto it = nodes.find(name);
    return it == nodes.end() ? nullptr : &it->second;
}

const NodeDesc* Graph::find(const std::string& name) const
{
    auto it = nodes.find(name);
    return it == nodes.end() ? nullptr : &it->second;
}

void Graph::rename(const std::string& from, const std::string& to)
{
    if (from == to) return;
    auto h = nodes.extract(from);
    h.key() = to;
    h.mapped().name = to;
    nodes.insert(std::move(h));
    for (auto& [name, d] : nodes)
        for (auto& [port, link] : d.inputs)
            if (link.node == from) link.node = to;
}

std::string Graph::directory() const
{
    if (path.empty()) return ".";
    const auto dir = std::filesystem::path(path).parent_path();
    return dir.empty() ? "." : dir.string();
}

const ParamSpec* findParamSpec(const NodeDesc& node, const NodeType* type, const std::string& param)
{
    if (node.group) {
        const PromotedParam* p = node.group->param(param);
        return p ? &p->spec : nullptr;
    }
    return type ? type->param(param) : nullptr;
}

} // namespace kage
