#include "apps/kage/freeze.h"

#include "graph/format.h"
#include "graph/graph.h"
#include "graph/registry.h"

#include <filesystem>
#include <map>

namespace kage {
namespace fs = std::filesystem;

namespace {

class Freezer {
public:
    Freezer(const Registry& registry, fs::path groups) : registry_(registry), groups_(std::move(groups)) {}

    void freeze(Graph& g)
    {
        const fs::path dir = g.directory();
        const auto absolute = [&](const std::string& file) { return file.empty() || fs::path(file).is_absolute() ? file : (dir / file).lexically_normal().string(); };
        g.settings.ocioConfig = absolute(g.settings.ocioConfig);
        for (std::string& p : g.settings.plugins) p = absolute(p);
        for (auto& [name, n] : g.nodes) {
            const NodeType* type = n.group ? nullptr : registry_.find(n.type);
            if (type && type->isOutput()) continue;
            // A group's promoted file is the inner node's, relative to the group file's folder.
            const fs::path base = n.group ? fs::path(n.group->path).parent_path() : dir;
            for (auto& [param, value] : n.params) {
                const ParamSpec* spec = findParamSpec(n, type, param);
                if (!spec || spec->type != ParamType::Path || value.animated()) continue;
                if (n.group && promotesAnOutput(*n.group, param)) continue;
                Value v = value.constant();
                if (!v.s.empty() && !fs::path(v.s).is_absolute()) v.s = (base / v.s).lexically_normal().string();
                value.setConstant(v);
            }
            if (n.group) n.groupFile = frozenGroup(*n.group);
        }
    }

private:
    bool promotesAnOutput(const GroupDef& def, const std::string& param) const
    {
        const PromotedParam* p = def.param(param);
        if (!p || !def.graph) return false;
        for (const auto& [node, inner] : p->targets) {
            const NodeDesc* n = def.graph->find(node);
            const NodeType* t = n && !n->group ? registry_.find(n->type) : nullptr;
            if (t && t->isOutput()) return true;
        }
        return false;
    }

    std::string frozenGroup(const GroupDef& def)
    {
        if (auto it = done_.find(def.path); it != done_.end()) return it->second;
        Graph inner = *def.graph;
        GroupDef interface = def;
        interface.graph.reset();
        inner.interface = interface;
        inner.path = def.path;
        freeze(inner);
        fs::create_directories(groups_);
        const std::string file = (groups_ / (std::to_string(done_.size() + 1) + "-" + fs::path(def.path).filename().string())).string();
        writeGraph(inner, registry_, file);
        done_[def.path] = file;
        return file;
    }

    const Registry& registry_;
    fs::path groups_;
    std::map<std::string, std::string> done_;  // group file -> its frozen copy
};

} // namespace

void freezeGraph(Graph& graph, const Registry& registry, const std::string& groupsDir) { Freezer(registry, groupsDir).freeze(graph); }

} // namespace kage
