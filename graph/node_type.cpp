#include "graph/node_type.h"

#include "core/error.h"
#include "graph/evaluator.h"

namespace kage {

namespace {
template <class T>
int indexOf(const std::vector<T>& v, const std::string& name)
{
    for (size_t i = 0; i < v.size(); ++i)
        if (v[i].name == name) return int(i);
    return -1;
}
} // namespace

int NodeType::inputIndex(const std::string& name) const { return indexOf(inputs_, name); }
int NodeType::outputIndex(const std::string& name) const { return indexOf(outputs_, name); }
int NodeType::paramIndex(const std::string& name) const { return indexOf(params_, name); }

const ParamSpec* NodeType::param(const std::string& name) const
{
    const int i = paramIndex(name);
    return i < 0 ? nullptr : &params_[size_t(i)];
}

int NodeType::declare(ParamSpec p)
{
    if (paramIndex(p.name) >= 0) throw Error("node type " + name_ + " declares parameter '" + p.name + "' twice");
    std::string why;
    if (!p.accepts(p.defaultValue, why)) throw Error("node type " + name_ + ": the default of parameter '" + p.name + "' " + why);
    params_.push_back(std::move(p));
    return int(params_.size()) - 1;
}

int ParamSource::checkedIndex(const NodeType* owner, int index) const
{
    const NodeType& t = type();
    if (owner != &t || index < 0 || size_t(index) >= t.params().size())
        throw Error("internal: a parameter handle read on node type " + t.name() + " that did not declare it");
    return index;
}

void NodeType::hashParamsAndInputs(const Context& ctx, Hasher& h) const
{
    h.append(name_).append(version_);
    for (size_t i = 0; i < params_.size(); ++i) hashValue(h, params_[i].type, ctx.value(int(i)));
    for (size_t i = 0; i < inputs_.size(); ++i) {
        if (!ctx.connected(int(i))) {
            h.append("unconnected");
        } else if (inputs_[i].frameOnly) {
            const Box2i f = ctx.inputFormat(int(i));
            h.append("frame").append(f.x0).append(f.y0).append(f.x1).append(f.y1);
        } else {
            h.append(ctx.inputHash(int(i)));
        }
    }
}

void NodeType::hash(const Context& ctx, int output, Hasher& h) const
{
    hashParamsAndInputs(ctx, h);
    h.append(output);
}

Box2i NodeType::inputRegion(const Context& ctx, int) const { return ctx.region(); }

Box2i NodeType::format(const Context& ctx) const
{
    for (int i = 0; i < int(inputs_.size()); ++i)
        if (ctx.connected(i) && inputs_[size_t(i)].type == imagePort) return ctx.inputFormat(i);
    ctx.fail("has no image input to take its frame from (a node type without one says its frame: NodeType::format)");
}

double NodeType::inputFrame(const Context& ctx, int) const { return ctx.frame(); }

std::optional<FrameRange> NodeType::frameRange(const Context& ctx) const
{
    for (size_t i = 0; i < inputs_.size(); ++i)
        if (ctx.connected(int(i)))
            if (auto r = ctx.inputFrameRange(int(i))) return r;
    return std::nullopt;
}

} // namespace kage
