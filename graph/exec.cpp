#include "graph/exec.h"

#include "core/error.h"
#include "graph/limits.h"
#include "graph/registry.h"

#include <algorithm>
#include <cstdint>
#include <deque>
#include <filesystem>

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

    // No cycle, and no chain of inputs longer than limits::chainDepth (the evaluator goes down a
    // chain by recursion). Depth-first over the flattened graph with a stack of its own, as a
    // chain of 150,000 nodes would overflow the thread's by recursion: 0 unvisited, 1 on the
    // stack, 2 done. In post-order each node's depth (nodes on its longest chain of inputs, itself
    // included) is one more than its deepest input's.
    void checkCyclesAndDepth() const
    {
        const size_t count = out_.nodes.size();
        std::vector<int> state(count, 0), depth(count, 0), deepestInput(count, -1);
        std::vector<Visit> stack;
        for (size_t root = 0; root < count; ++root) {
            if (state[root] != 0) continue;
            state[root] = 1;
            stack.push_back({int(root), 0});
            while (!stack.empty()) {
                const int i = stack.back().node;
                const auto& inputs = out_.nodes[size_t(i)].inputs;
                if (stack.back().next < inputs.size()) {
                    const auto& src = inputs[stack.back().next++];
                    if (!src) continue;
                    if (state[size_t(src->node)] == 1) throw Error(cycleMessage(stack, src->node));
                    if (state[size_t(src->node)] == 0) {
                        state[size_t(src->node)] = 1;
                        stack.push_back({src->node, 0});
                    }
                    continue;
                }
                depth[size_t(i)] = 1;
                for (const auto& src : inputs)
                    if (src && depth[size_t(src->node)] + 1 > depth[size_t(i)]) {
                        depth[size_t(i)] = depth[size_t(src->node)] + 1;
                        deepestInput[size_t(i)] = src->node;
                    }
                if (depth[size_t(i)] > limits::chainDepth) {
                    int first = i;
                    while (deepestInput[size_t(first)] >= 0) first = deepestInput[size_t(first)];
                    throw Error("node '" + out_.nodes[size_t(i)].path + "' ends a chain of inputs " + std::to_string(depth[size_t(i)]) +
                                " nodes long, from '" + out_.nodes[size_t(first)].path + "': a chain may be at most " +
                                std::to_string(limits::chainDepth) + " nodes long (evaluation goes down it by recursion)");
                }
                state[size_t(i)] = 2;
                stack.pop_back();
            }
        }
    }

    // Refuses a document whose groups flatten past limits::flatNodes before instantiating any of
    // it, naming the chain of group nodes that holds the most.
    void checkFlatSize(const Graph& top) const
    {
        std::map<const Graph*, uint64_t> memo;
        if (leafCount(top, memo) <= limits::flatNodes) return;
        std::string chain;
        for (const Graph* g = &top; g;) {
            const NodeDesc* biggest = nullptr;
            for (const auto& [name, desc] : g->nodes)
                if (desc.group && (!biggest || memo.at(desc.group->graph.get()) > memo.at(biggest->group->graph.get()))) biggest = &desc;
            if (!biggest) break;
            const uint64_t n = memo.at(biggest->group->graph.get());
            chain += std::string(chain.empty() ? "" : " > ") + "'" + biggest->name + "' (" + std::filesystem::path(biggest->group->path).filename().string() +
                     ", " + (n >= countCap ? "more than " + std::to_string(countCap) : std::to_string(n)) + (n == 1 ? " node)" : " nodes)");
            g = biggest->group->graph.get();
        }
        throw Error("the groups expand to more than " + std::to_string(limits::flatNodes) + " nodes, the most a graph flattens to: group node " + chain);
    }

private:
    // Where leaf counts stop: ten files instancing the next ten times would count ten billion,
    // and a hundred such levels would overflow.
    static constexpr uint64_t countCap = uint64_t(1) << 50;

    // The leaf nodes `g` flattens to (its groups' counted once each, by definition). Recursion is
    // bounded by limits::groupDepth, checked as the files load.
    static uint64_t leafCount(const Graph& g, std::map<const Graph*, uint64_t>& memo)
    {
        if (auto it = memo.find(&g); it != memo.end()) return it->second;
        uint64_t n = 0;
        for (const auto& [name, desc] : g.nodes)
            n = std::min(countCap, n + (desc.group ? leafCount(*desc.group->graph, memo) : 1));
        memo[&g] = n;
        return n;
    }

    struct Visit {
        int node;
        size_t next;  // the input to look at next
    };

    // "cycle: a <- b <- a": the nodes on the stack from `back`, the node an input links back to.
    std::string cycleMessage(const std::vector<Visit>& stack, int back) const
    {
        std::string msg = "cycle: ";
        bool in = false;
        for (const Visit& v : stack) {
            if (v.node == back) in = true;
            if (in) msg += out_.nodes[size_t(v.node)].path + " <- ";
        }
        return msg + out_.nodes[size_t(back)].path;
    }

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

    // Follows a link through group ports to the leaf output that feeds it. A loop, not recursion:
    // a chain of group nodes each handing its input to its output is a step a node. Without a
    // cycle each step enters or leaves a different group node instance, so more steps than twice
    // the instances is a cycle through group ports.
    // Each link passed on the way is remembered with where it led, so that a chain of group nodes
    // resolved from every node along it (recordTopLevel) is walked once, not once a node.
    std::optional<Source> resolveLink(const Scope* s, Link link, std::string& why) const
    {
        std::vector<ResolveKey> passed;
        const auto done = [&](std::optional<Source> src, const std::string& reason) {
            for (ResolveKey& k : passed) resolved_.emplace(std::move(k), Resolved{src, reason});
            why = reason;
            return src;
        };
        const size_t maxSteps = 2 * scopes_.size() + 2;
        std::vector<std::string> through;  // the last group ports passed, for the cycle's message
        for (size_t step = 0;; ++step) {
            ResolveKey key{s, link.node + "." + link.output};
            if (auto it = resolved_.find(key); it != resolved_.end()) return done(it->second.source, it->second.why);
            passed.push_back(std::move(key));
            if (step > maxSteps) {
                std::string chain;
                for (const std::string& port : through) chain += port + " <- ";
                throw Error("cycle through group ports: " + chain + "...");
            }
            const bool last = step + 8 > maxSteps;
            if (link.isGroupInput()) {
                if (!s->groupNode) {
                    return done(std::nullopt, "links to group input '" + link.node + "' outside a group");
                }
                auto it = s->groupNode->inputs.find(link.groupPort());
                if (it == s->groupNode->inputs.end()) {
                    return done(std::nullopt, "comes from input '" + link.groupPort() + "' of group node '" + s->parent->prefix +
                                                  s->groupNode->name + "', which is not connected");
                }
                if (last) through.push_back(s->parent->prefix + s->groupNode->name + "." + link.groupPort());
                link = it->second;
                s = s->parent;
                continue;
            }
            const NodeDesc* target = s->graph->find(link.node);
            if (!target) {
                return done(std::nullopt, "links to missing node '" + s->prefix + link.node + "'");
            }
            if (target->group) {
                const GroupDef& def = *target->group;
                const std::string port = link.output.empty() && !def.outputs.empty() ? def.outputs[0].name : link.output;
                auto it = def.outputLinks.find(port);
                if (it == def.outputLinks.end()) {
                    return done(std::nullopt, "links to missing output '" + port + "' of group node '" + s->prefix + link.node + "'");
                }
                if (last) through.push_back(s->prefix + link.node + "." + port);
                s = childScopes_.at({s, link.node});
                link = it->second;
                continue;
            }
            const int leaf = leaves_.at({s, link.node});
            const NodeType* t = out_.nodes[size_t(leaf)].type;
            const int output = link.output.empty() ? 0 : t->outputIndex(link.output);
            if (output < 0 || output >= int(t->outputs().size())) {
                return done(std::nullopt, "links to missing output '" + link.output + "' of node '" + s->prefix + link.node + "'");
            }
            return done(Source{leaf, output}, "");
        }
    }

    using ResolveKey = std::pair<const Scope*, std::string>;  // a link ("node.output") in a scope
    struct Resolved {
        std::optional<Source> source;
        std::string why;
    };

    const Registry& registry_;
    ExecGraph& out_;
    mutable std::map<ResolveKey, Resolved> resolved_;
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
    c.checkFlatSize(graph);
    Scope top{&graph, nullptr, nullptr, ""};
    c.instantiate(&top);
    c.connect();
    c.recordTopLevel(&top);
    c.checkCyclesAndDepth();
    return out;
}

} // namespace kage
