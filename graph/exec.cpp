#include "graph/exec.h"

#include "core/error.h"
#include "graph/registry.h"

#include <deque>
#include <functional>

namespace kage {

int ExecGraph::find(const std::string& path) const
{
    for (size_t i = 0; i < nodes.size(); ++i)
        if (nodes[i].path == path) return int(i);
    return -1;
}

std::optional<Source> ExecGraph::resolve(const std::string& node, const std::string& output) const
{
    auto it = topLevelOutputs.find(output.empty() ? node : node + "." + output);
    return it == topLevelOutputs.end() ? std::nullopt : it->second;
}

namespace {

struct Scope {
    const Graph* graph = nullptr;
    const Scope* parent = nullptr;
    const NodeDesc* groupNode = nullptr;  // the group node this scope instantiates, in parent
    std::string prefix;                   // "" at the top, "shadow/" inside node shadow
};

class Compiler {
public:
    Compiler(const Registry& r, ExecGraph& out) : registry_(r), out_(out) {}

    void instantiate(const Scope* scope)
    {
        for (const auto& [name, desc] : scope->graph->nodes) {
            if (desc.group) {
                scopes_.push_back({desc.group->graph.get(), scope, &desc, scope->prefix + name + "/"});
                childScopes_[{scope, name}] = &scopes_.back();
                instantiate(&scopes_.back());
                continue;
            }
            const NodeType* type = registry_.find(desc.type);
            if (!type) throw Error("node '" + scope->prefix + name + "': unknown node type '" + desc.type + "'");
            ExecNode n;
            n.path = scope->prefix + name;
            n.type = type;
            n.directory = scope->graph->directory();
            for (const ParamSpec& spec : type->params()) {
                auto it = desc.params.find(spec.name);
                const ParamValue* v = resolveParam(scope, name, spec.name, it == desc.params.end() ? nullptr : &it->second);
                if (!v) {
                    out_.defaults.push_back(std::make_unique<ParamValue>(spec.defaultValue));
                    v = out_.defaults.back().get();
                }
                n.params.push_back(v);
            }
            leaves_[{scope, name}] = int(out_.nodes.size());
            pending_.push_back({scope, &desc});
            out_.nodes.push_back(std::move(n));
        }
    }

    void connect()
    {
        for (size_t i = 0; i < pending_.size(); ++i) {
            const auto [scope, desc] = pending_[i];
            ExecNode& n = out_.nodes[i];
            for (const PortSpec& port : n.type->inputs()) {
                std::optional<Source> src;
                std::string why;
                if (auto it = desc->inputs.find(port.name); it != desc->inputs.end())
                    src = resolveLink(scope, it->second, why);
                else
                    why = "is not connected";
                if (!src && !port.optional)
                    throw Error("node '" + n.path + "': required input '" + port.name + "' " + why);
                n.inputs.push_back(src);
            }
            if (n.type->isOutput() && scope->prefix.empty()) out_.outputs.push_back(int(i));
        }
    }

    void recordTopLevel(const Scope* top)
    {
        for (const auto& [name, desc] : top->graph->nodes) {
            std::vector<std::string> outs;
            if (desc.group)
                for (const PortSpec& p : desc.group->outputs) outs.push_back(p.name);
            else if (const NodeType* t = registry_.find(desc.type))
                for (const PortSpec& p : t->outputs()) outs.push_back(p.name);
            for (size_t k = 0; k < outs.size(); ++k) {
                std::string why;
                auto src = resolveLink(top, Link{name, outs[k]}, why);
                out_.topLevelOutputs[name + "." + outs[k]] = src;
                if (k == 0) out_.topLevelOutputs[name] = src;
            }
        }
    }

    void checkCycles() const
    {
        // Depth-first search over the flattened graph; 0 unvisited, 1 on the stack, 2 done.
        std::vector<int> state(out_.nodes.size(), 0);
        std::vector<int> stack;
        std::function<void(int)> visit = [&](int i) {
            state[size_t(i)] = 1;
            stack.push_back(i);
            for (const auto& src : out_.nodes[size_t(i)].inputs) {
                if (!src) continue;
                if (state[size_t(src->node)] == 1) {
                    std::string msg = "cycle: ";
                    bool in = false;
                    for (int s : stack) {
                        if (s == src->node) in = true;
                        if (in) msg += out_.nodes[size_t(s)].path + " <- ";
                    }
                    throw Error(msg + out_.nodes[size_t(src->node)].path);
                }
                if (state[size_t(src->node)] == 0) visit(src->node);
            }
            stack.pop_back();
            state[size_t(i)] = 2;
        };
        for (size_t i = 0; i < out_.nodes.size(); ++i)
            if (state[i] == 0) visit(int(i));
    }

private:
    // The value that governs (node, param) in `scope`: the outermost promoted value set by the
    // user wins over the value set inside, which wins over the default (null here).
    const ParamValue* resolveParam(const Scope* s, const std::string& node, const std::string& param,
                                   const ParamValue* local) const
    {
        if (s->groupNode) {
            if (const PromotedParam* p = s->groupNode->group->promotionOf(node, param)) {
                auto it = s->groupNode->params.find(p->name);
                const ParamValue* outer = it == s->groupNode->params.end() ? nullptr : &it->second;
                if (const ParamValue* r = resolveParam(s->parent, s->groupNode->name, p->name, outer)) return r;
            }
        }
        return local;
    }

    std::optional<Source> resolveLink(const Scope* s, const Link& link, std::string& why) const
    {
        if (link.isGroupInput()) {
            if (!s->groupNode) {
                why = "links to group input '" + link.node + "' outside a group";
                return std::nullopt;
            }
            auto it = s->groupNode->inputs.find(link.groupPort());
            if (it == s->groupNode->inputs.end()) {
                why = "comes from input '" + link.groupPort() + "' of group node '" + s->parent->prefix +
                      s->groupNode->name + "', which is not connected";
                return std::nullopt;
            }
            return resolveLink(s->parent, it->second, why);
        }
        const NodeDesc* target = s->graph->find(link.node);
        if (!target) {
            why = "links to missing node '" + s->prefix + link.node + "'";
            return std::nullopt;
        }
        if (target->group) {
            const GroupDef& def = *target->group;
            const std::string port = link.output.empty() && !def.outputs.empty() ? def.outputs[0].name : link.output;
            auto it = def.outputLinks.find(port);
            if (it == def.outputLinks.end()) {
                why = "links to missing output '" + port + "' of group node '" + s->prefix + link.node + "'";
                return std::nullopt;
            }
            return resolveLink(childScopes_.at({s, link.node}), it->second, why);
        }
        const int leaf = leaves_.at({s, link.node});
        const NodeType* t = out_.nodes[size_t(leaf)].type;
        const int output = link.output.empty() ? 0 : t->outputIndex(link.output);
        if (output < 0 || output >= int(t->outputs().size())) {
            why = "links to missing output '" + link.output + "' of node '" + s->prefix + link.node + "'";
            return std::nullopt;
        }
        return Source{leaf, output};
    }

    const Registry& registry_;
    ExecGraph& out_;
    std::deque<Scope> scopes_;
    std::map<std::pair<const Scope*, std::string>, const Scope*> childScopes_;
    std::map<std::pair<const Scope*, std::string>, int> leaves_;
    std::vector<std::pair<const Scope*, const NodeDesc*>> pending_;
};

} // namespace

ExecGraph compile(const Graph& graph, const Registry& registry)
{
    ExecGraph out;
    Compiler c(registry, out);
    Scope top{&graph, nullptr, nullptr, ""};
    c.instantiate(&top);
    c.connect();
    c.recordTopLevel(&top);
    c.checkCycles();
    return out;
}

} // namespace kage
