#include "apps/kage-view/model/document.h"

#include "core/cache.h"
#include "core/error.h"
#include "graph/evaluator.h"
#include "graph/exec.h"
#include "graph/format.h"
#include "graph/frames.h"
#include "graph/registry.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>

namespace kage::view {

using json = nlohmann::json;

namespace {

const std::vector<PortSpec> noPorts;

} // namespace

Document::Document(const Registry& registry) : registry_(registry) {}

void Document::open(const std::string& path)
{
    // A graph's settings.plugins are loaded where its types are then found: into the process-wide
    // registry when the document reads that one (the app); a registry of a test's own loads none.
    LoadOptions options;
    if (&registry_ == &Registry::global()) options.plugins = &Registry::global();
    Graph g = loadGraph(path, registry_, options);
    if (g.interface)
        throw Error(path + ": a group definition ('" + g.interface->name + "'); open a graph that instantiates it");
    graph_ = std::move(g);
    undo_.clear();
    redo_.clear();
    gesture_.reset();
    groupPath_.clear();
    selection_.clear();
    revision_ = savedRevision_ = 0;
    nextRevision_ = 1;
    snapshot_.reset();
    range_.reset();
    rangeRevision_ = ~uint64_t(0);
    // View what a user most likely wants: of the nodes the Write nodes write, the one that
    // gathers the most of the graph (the preview composite, rather than one of its layers).
    viewed_.clear();
    size_t most = 0;
    for (const auto& [name, n] : graph_.nodes) {
        const NodeType* t = typeOf(n);
        if (!t || !t->isOutput() || t->inputs().empty()) continue;
        auto it = n.inputs.find(t->inputs().front().name);
        if (it == n.inputs.end() || it->second.isGroupInput()) continue;
        size_t count = 0;
        for (const auto& [other, d] : graph_.nodes) count += upstream(it->second.node, other) ? 1 : 0;
        if (count > most) most = count, viewed_ = it->second.node;
    }
    if (viewed_.empty() && !graph_.nodes.empty()) viewed_ = graph_.nodes.begin()->first;
    frame_ = frameRange().first;
}

void Document::save()
{
    if (graph_.path.empty()) throw Error("the graph has no file yet: use Save As");
    writeGraph(graph_, registry_, graph_.path);
    savedRevision_ = revision_;
}

void Document::saveAs(const std::string& path)
{
    if (path.empty()) throw Error("Save As: no file name given");
    writeGraph(graph_, registry_, path);
    // Relative Read paths and group files resolve against the graph's folder: say so when it
    // moves, since they are saved as written.
    graph_.path = path;
    savedRevision_ = revision_;
    snapshot_.reset();
}

std::shared_ptr<const Graph> Document::snapshot() const
{
    if (!snapshot_ || snapshotRevision_ != revision_) {
        snapshot_ = std::make_shared<const Graph>(graph_);
        snapshotRevision_ = revision_;
    }
    return snapshot_;
}

// ---- Groups ----------------------------------------------------------------------------------

const Graph& Document::shownGraph() const
{
    const Graph* g = &graph_;
    for (const std::string& name : groupPath_) {
        const NodeDesc* n = g->find(name);
        if (!n || !n->group || !n->group->graph) return *g;
        g = n->group->graph.get();
    }
    return *g;
}

void Document::enterGroup(const std::string& node)
{
    const NodeDesc* n = shownGraph().find(node);
    if (!n) throw Error("no node '" + node + "'");
    if (!n->group) throw Error("node '" + node + "' is a " + n->type + ", not a group");
    groupPath_.push_back(node);
    selection_.clear();
}

void Document::leaveGroup()
{
    if (groupPath_.empty()) return;
    const std::string left = groupPath_.back();
    groupPath_.pop_back();
    selection_ = {left};
}

// ---- Selection -------------------------------------------------------------------------------

void Document::select(const std::string& node, bool add)
{
    if (!shownGraph().find(node)) throw Error("no node '" + node + "'" + (insideGroup() ? " in this group" : ""));
    if (!add) selection_.clear();
    selection_.insert(node);
}

std::string Document::selected() const { return selection_.size() == 1 ? *selection_.begin() : ""; }

void Document::setViewed(const std::string& node)
{
    if (!graph_.find(node)) throw Error("no node '" + node + "' to view");
    viewed_ = node;
}

FrameRange Document::frameRange() const
{
    if (range_ && rangeRevision_ == revision_) return *range_;
    std::optional<FrameRange> r;
    if (!graph_.settings.frames.empty()) {
        const std::vector<int> frames = parseFrames(graph_.settings.frames);
        if (!frames.empty()) r = FrameRange{*std::min_element(frames.begin(), frames.end()), *std::max_element(frames.begin(), frames.end())};
    } else {
        // As a render finds it. A graph mid-edit may not compile; it keeps the last range it had.
        try {
            const ExecGraph exec = compile(graph_, registry_);
            Cache cache(1 << 20);
            r = Evaluator(exec, cache).graphFrameRange();
        } catch (const Error&) {
            if (range_) r = range_;
        }
    }
    range_ = r ? *r : FrameRange{1, 1};
    rangeRevision_ = revision_;
    return *range_;
}

// ---- Parameters ------------------------------------------------------------------------------

const NodeType* Document::typeOf(const NodeDesc& n) const { return n.group ? nullptr : registry_.find(n.type); }

const NodeDesc& Document::node(const std::string& name) const
{
    const NodeDesc* n = graph_.find(name);
    if (!n) throw Error("no node '" + name + "'");
    return *n;
}

NodeDesc& Document::editableNode(const std::string& name, const char* what)
{
    NodeDesc* n = graph_.find(name);
    if (!n) throw Error(std::string(what) + ": no node '" + name + "'");
    return *n;
}

const ParamSpec* Document::paramSpec(const std::string& name, const std::string& param) const
{
    const NodeDesc& n = node(name);
    return findParamSpec(n, typeOf(n), param);
}

std::vector<const ParamSpec*> Document::paramSpecs(const std::string& name) const
{
    const NodeDesc& n = node(name);
    std::vector<const ParamSpec*> out;
    if (n.group)
        for (const PromotedParam& p : n.group->params) out.push_back(&p.spec);
    else if (const NodeType* t = typeOf(n))
        for (const ParamSpec& p : t->params()) out.push_back(&p);
    return out;
}

std::vector<Document::ParamSection> Document::paramSections(const std::string& name) const
{
    std::vector<ParamSection> out{{"", {}}};
    for (const ParamSpec* p : paramSpecs(name)) {
        auto it = std::find_if(out.begin(), out.end(), [&](const ParamSection& s) { return s.name == p->section; });
        if (it == out.end()) it = out.insert(out.end(), ParamSection{p->section, {}});
        it->params.push_back(p);
    }
    if (out.front().params.empty()) out.erase(out.begin());
    return out;
}

static const ParamSpec& requireSpec(const Document& d, const std::string& node, const std::string& param)
{
    const ParamSpec* s = d.paramSpec(node, param);
    if (!s) throw Error("node '" + node + "': no parameter '" + param + "'");
    return *s;
}

Value Document::paramAt(const std::string& name, const std::string& param, double frame) const
{
    const ParamSpec& spec = requireSpec(*this, name, param);
    const NodeDesc& n = node(name);
    auto it = n.params.find(param);
    return it == n.params.end() ? spec.defaultValue : it->second.at(frame);
}

bool Document::isSet(const std::string& name, const std::string& param) const { return node(name).params.count(param) != 0; }

bool Document::animated(const std::string& name, const std::string& param) const
{
    const NodeDesc& n = node(name);
    auto it = n.params.find(param);
    return it != n.params.end() && it->second.animated();
}

bool Document::hasKeyAt(const std::string& name, const std::string& param, double frame) const
{
    const NodeDesc& n = node(name);
    auto it = n.params.find(param);
    if (it == n.params.end()) return false;
    for (const AnimKey& k : it->second.keys())
        if (k.frame == frame) return true;
    return false;
}

void Document::setParam(const std::string& name, const std::string& param, const Value& value)
{
    const ParamSpec& spec = requireSpec(*this, name, param);
    std::string why;
    if (!spec.accepts(value, why)) throw Error("node '" + name + "': parameter '" + param + "' " + why);
    const NodeDesc& before = node(name);
    auto it = before.params.find(param);
    const bool keyed = it != before.params.end() && it->second.animated();
    if (keyed && (value.automatic || !isNumeric(spec.type)))
        throw Error("node '" + name + "': parameter '" + param + "' is keyed; remove its keys before setting it to " +
                    (value.automatic ? "auto" : "a text value"));
    if (paramAt(name, param) == value && (!keyed || hasKeyAt(name, param, frame_))) return;
    record("set " + name + "." + param);
    ParamValue& pv = editableNode(name, "set").params[param];
    if (keyed) {
        AnimKey k;
        k.frame = frame_;
        for (int c = 0; c < 3; ++c) k.v[size_t(c)] = value.v[size_t(c)];
        // A new key takes the interpolation of the key before it, so a smooth curve stays smooth.
        for (const AnimKey& e : pv.keys())
            if (e.frame <= frame_) k.interp = e.interp;
        pv.setKey(k);
    } else {
        pv.setConstant(value);
    }
    changed();
}

void Document::setParamText(const std::string& name, const std::string& param, const std::string& text)
{
    const ParamSpec& spec = requireSpec(*this, name, param);
    ParamValue pv = parseParamValue(text, spec, "node '" + name + "': parameter '" + param + "'");
    record("set " + name + "." + param);
    editableNode(name, "set").params[param] = std::move(pv);
    changed();
}

void Document::resetParam(const std::string& name, const std::string& param)
{
    requireSpec(*this, name, param);
    if (!isSet(name, param)) return;
    record("reset " + name + "." + param);
    editableNode(name, "reset").params.erase(param);
    changed();
}

void Document::setKey(const std::string& name, const std::string& param)
{
    const ParamSpec& spec = requireSpec(*this, name, param);
    if (!isNumeric(spec.type)) throw Error("node '" + name + "': parameter '" + param + "' is a " + paramTypeName(spec.type) + " and cannot be keyed");
    const Value v = paramAt(name, param);
    if (v.automatic) throw Error("node '" + name + "': parameter '" + param + "' is auto; give it a value before keying it");
    if (hasKeyAt(name, param, frame_)) return;
    record("key " + name + "." + param);
    ParamValue& pv = editableNode(name, "key").params[param];
    AnimKey k;
    k.frame = frame_;
    k.v = v.v;
    for (const AnimKey& e : pv.keys())
        if (e.frame <= frame_) k.interp = e.interp;
    pv.setKey(k);
    changed();
}

void Document::removeKey(const std::string& name, const std::string& param)
{
    requireSpec(*this, name, param);
    if (!hasKeyAt(name, param, frame_)) throw Error("node '" + name + "': parameter '" + param + "' has no key at frame " + std::to_string(int(frame_)));
    const Value held = paramAt(name, param);
    record("remove key " + name + "." + param);
    ParamValue& pv = editableNode(name, "remove key").params[param];
    pv.removeKey(frame_);
    // The last key gone, the parameter keeps the value it had there as its constant.
    if (!pv.animated()) pv.setConstant(held);
    changed();
}

// ---- Nodes and links -------------------------------------------------------------------------

const std::vector<PortSpec>& Document::inputs(const std::string& name) const
{
    const NodeDesc& n = node(name);
    if (n.group) return n.group->inputs;
    const NodeType* t = typeOf(n);
    return t ? t->inputs() : noPorts;
}

const std::vector<PortSpec>& Document::outputs(const std::string& name) const
{
    const NodeDesc& n = node(name);
    if (n.group) return n.group->outputs;
    const NodeType* t = typeOf(n);
    return t ? t->outputs() : noPorts;
}

std::string Document::addNode(const std::string& type, const std::string& wanted, std::optional<NodePosition> pos)
{
    if (insideGroup()) throw Error("add node: a group's inside is read-only here; leave the group first");
    NodeDesc n;
    if (registry_.find(type)) {
        n.type = type;
    } else if (type.size() > 5 && type.substr(type.size() - 5) == ".kage") {
        // Loaded exactly as a graph file loads a group node: beside the graph, on $KAGE_PATH, in
        // kage's library.
        const std::string text = json{{"kage", formatVersion}, {"nodes", {{"g", {{"type", groupTypeName}, {"file", type}}}}}}.dump();
        Graph tmp = parseGraph(text, graph_.path.empty() ? "untitled.kage" : graph_.path, registry_);
        n = tmp.nodes.at("g");
    } else {
        throw Error("add node: unknown node type '" + type + "'");
    }
    std::string base = wanted;
    if (base.empty()) {
        base = n.group ? n.group->name : type;
        for (char& c : base) c = char(std::tolower((unsigned char)c));
    }
    if (!validName(base)) throw Error("add node: " + invalidNameMessage("name", base));
    std::string name = base;
    if (!wanted.empty() && graph_.find(name)) throw Error("add node: a node named '" + name + "' exists");
    for (int i = 2; graph_.find(name); ++i) name = base + std::to_string(i);
    n.name = name;
    record("add " + name);
    graph_.nodes[name] = std::move(n);
    if (pos) {
        json ui = json::object();
        ui["pos"] = {pos->x, pos->y};
        graph_.nodes[name].metadata = ui.dump();
    }
    changed();
    return name;
}

// By value: the node editor deletes the selection itself, which this empties as it goes.
void Document::deleteNodes(std::set<std::string> nodes)
{
    if (insideGroup()) throw Error("delete: a group's inside is read-only here; leave the group first");
    for (const std::string& n : nodes) node(n);
    if (nodes.empty()) return;
    record(nodes.size() == 1 ? "delete " + *nodes.begin() : "delete " + std::to_string(nodes.size()) + " nodes");
    for (const std::string& n : nodes) graph_.nodes.erase(n);
    // What they fed is left unconnected, as the user sees it.
    for (auto& [name, d] : graph_.nodes)
        for (auto it = d.inputs.begin(); it != d.inputs.end();)
            it = nodes.count(it->second.node) ? d.inputs.erase(it) : std::next(it);
    for (const std::string& n : nodes) selection_.erase(n);
    if (nodes.count(viewed_)) viewed_.clear();
    changed();
}

void Document::renameNode(const std::string& from, const std::string& to)
{
    if (insideGroup()) throw Error("rename: a group's inside is read-only here; leave the group first");
    node(from);
    if (from == to) return;
    if (!validName(to)) throw Error("rename: " + invalidNameMessage("name", to));
    if (graph_.find(to)) throw Error("rename: a node named '" + to + "' exists");
    record("rename " + from + " to " + to);
    graph_.rename(from, to);
    if (selection_.erase(from)) selection_.insert(to);
    if (viewed_ == from) viewed_ = to;
    changed();
}

void Document::moveNode(const std::string& name, NodePosition pos)
{
    if (insideGroup()) return;  // positions inside a group file are not the document's
    const NodeDesc& n = node(name);
    json ui = n.metadata.empty() ? json::object() : json::parse(n.metadata);
    if (!ui.is_object()) ui = json::object();
    ui["pos"] = {pos.x, pos.y};
    if (ui.dump() == n.metadata) return;
    record("move " + name);
    editableNode(name, "move").metadata = ui.dump();
    changed();
}

std::optional<NodePosition> Document::position(const std::string& name) const
{
    const NodeDesc* n = shownGraph().find(name);
    if (!n || n->metadata.empty()) return std::nullopt;
    const json ui = json::parse(n->metadata, nullptr, false);
    if (!ui.is_object() || !ui.contains("pos") || !ui["pos"].is_array() || ui["pos"].size() != 2 || !ui["pos"][0].is_number() ||
        !ui["pos"][1].is_number())
        return std::nullopt;
    return NodePosition{ui["pos"][0].get<double>(), ui["pos"][1].get<double>()};
}

bool Document::upstream(const std::string& from, const std::string& target) const
{
    // Whether `target` feeds `from`, directly or through other nodes.
    std::vector<std::string> stack{from};
    std::set<std::string> seen;
    while (!stack.empty()) {
        const std::string n = stack.back();
        stack.pop_back();
        if (n == target) return true;
        if (!seen.insert(n).second) continue;
        if (const NodeDesc* d = graph_.find(n))
            for (const auto& [port, link] : d->inputs)
                if (!link.isGroupInput()) stack.push_back(link.node);
    }
    return false;
}

void Document::connect(const std::string& from, const std::string& output, const std::string& to, const std::string& input)
{
    if (insideGroup()) throw Error("connect: a group's inside is read-only here; leave the group first");
    const std::vector<PortSpec>& outs = outputs(from);
    const std::vector<PortSpec>& ins = inputs(to);
    const PortSpec* out = nullptr;
    for (const PortSpec& p : outs)
        if (p.name == output || (output.empty() && &p == &outs.front())) out = &p;
    if (!out) throw Error("connect: node '" + from + "' has no output '" + output + "'");
    const PortSpec* in = nullptr;
    for (const PortSpec& p : ins)
        if (p.name == input) in = &p;
    if (!in) throw Error("connect: node '" + to + "' has no input '" + input + "'");
    if (in->type != out->type)
        throw Error("connect: " + from + "." + out->name + " gives " + out->type + ", but " + to + "." + input + " takes " + in->type);
    if (from == to || upstream(from, to)) throw Error("connect: " + from + " -> " + to + "." + input + " would make a cycle (" + to + " already feeds " + from + ")");
    // The first output is written as the bare node name, as the format does.
    const Link link{from, out == &outs.front() ? "" : out->name};
    auto it = node(to).inputs.find(input);
    if (it != node(to).inputs.end() && it->second == link) return;
    record("connect " + link.text() + " -> " + to + "." + input);
    editableNode(to, "connect").inputs[input] = link;
    changed();
}

void Document::disconnect(const std::string& to, const std::string& input)
{
    if (insideGroup()) throw Error("disconnect: a group's inside is read-only here; leave the group first");
    if (!node(to).inputs.count(input)) return;
    record("disconnect " + to + "." + input);
    editableNode(to, "disconnect").inputs.erase(input);
    changed();
}

// ---- History ---------------------------------------------------------------------------------

void Document::record(const std::string& label)
{
    if (gesture_ && gestureRecorded_) return;
    undo_.push_back({gesture_ ? *gesture_ : label, graph_, revision_});
    redo_.clear();
    if (gesture_) gestureRecorded_ = true;
}

void Document::changed()
{
    // A gesture is one step: its changes after the first keep the revision's identity fresh for
    // rendering, but undo returns to the revision before the gesture.
    revision_ = nextRevision_++;
}

void Document::undo()
{
    if (undo_.empty()) return;
    endGesture();
    Step s = std::move(undo_.back());
    undo_.pop_back();
    redo_.push_back({s.label, graph_, revision_});
    graph_ = std::move(s.before);
    revision_ = s.revision;
    for (auto it = selection_.begin(); it != selection_.end();) it = graph_.find(*it) ? std::next(it) : selection_.erase(it);
}

void Document::redo()
{
    if (redo_.empty()) return;
    Step s = std::move(redo_.back());
    redo_.pop_back();
    undo_.push_back({s.label, graph_, revision_});
    graph_ = std::move(s.before);
    revision_ = s.revision;
    for (auto it = selection_.begin(); it != selection_.end();) it = graph_.find(*it) ? std::next(it) : selection_.erase(it);
}

void Document::beginGesture(const std::string& label)
{
    gesture_ = label;
    gestureRecorded_ = false;
}

void Document::endGesture()
{
    gesture_.reset();
    gestureRecorded_ = false;
}

} // namespace kage::view
