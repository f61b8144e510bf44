#pragma once
// Public (SDK), installed as <kage/graph/node_type.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// A node type: what the registry knows of a kind of node, and how it hashes and computes.
//
// As in Gaffer, every output has a matched pair of steps: hash() says what the result depends on,
// compute() makes it. The evaluator caches results by that hash, so the hash must cover everything
// compute() reads: the default covers the type, its version, every parameter's value at the frame
// and every input's hash, and nothing else (not the frame number, not the node's name), so equal
// work is shared across frames and across identical nodes. A type whose result also depends on
// the frame (Read) or the overscan it was asked for (the shadow) adds that in its own hash().
#include "core/box.h"
#include "core/hash.h"
#include "core/image.h"
#include "graph/param.h"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace kage {

class Context;
class NodeType;

// A parameter as its node type declared it (NodeType::add): where it sits in the type's
// parameters, and the C++ type it is read as. Only the declaring type makes one, so a handle that
// compiles names a parameter that exists.
template <class T>
class Param {
public:
    Param() = default;
    int index() const { return index_; }
    const NodeType* owner() const { return owner_; }

private:
    friend class NodeType;
    Param(const NodeType* owner, int index) : owner_(owner), index_(index) {}
    const NodeType* owner_ = nullptr;
    int index_ = -1;
};

// The values of one node's parameters at one frame, read typed through its type's handles: the
// evaluator's Context while the node hashes or computes, or a document's values where an app
// needs what the node will see (the viewer's shadow controls build the same scene as the node).
class ParamSource {
public:
    virtual ~ParamSource() = default;
    virtual const NodeType& type() const = 0;
    // The value of parameter `index` (of type()), as the node sees it.
    virtual Value value(int index) const = 0;

    template <class T>
    T get(const Param<T>& p) const;
    template <class T>
    bool isAuto(const Param<T>& p) const
    {
        return value(checked(p)).automatic;
    }
    // The value, or nothing where it is "auto".
    template <class T>
    std::optional<T> unlessAuto(const Param<T>& p) const
    {
        if (isAuto(p)) return std::nullopt;
        return get(p);
    }

private:
    // The handle's index; throws kage::Error when the handle is not one of type()'s.
    int checkedIndex(const NodeType* owner, int index) const;
    template <class T>
    int checked(const Param<T>& p) const
    {
        return checkedIndex(p.owner(), p.index());
    }
};

// Port types are names, so that user node types can pass their own kinds of data; built-in nodes
// pass "image".
inline const std::string imagePort = "image";

struct PortSpec {
    std::string name;
    std::string type = imagePort;
    bool optional = false;
    std::string doc;
    // Only the input's frame is read (a generator's `format` input): the node's hash takes that
    // frame, not the input's hash, so an edit upstream that leaves the frame alone changes nothing.
    bool frameOnly = false;
};

struct FrameRange {
    int first = 1, last = 1;
    bool operator==(const FrameRange&) const = default;
};

// A computed result: type-erased data and its size for the cache's budget.
struct Result {
    std::shared_ptr<const void> data;
    size_t bytes = 0;
    // Where the result is right: by default the region it was asked for (Context::region);
    // a node whose result is right everywhere whatever was asked (a file read whole) says so, and
    // the cache then serves every later region from it.
    std::optional<Box2i> valid;

    Result& validEverywhere()
    {
        valid = Box2i::everything();
        return *this;
    }

    static Result image(Image img)
    {
        auto p = std::make_shared<const Image>(std::move(img));
        const size_t b = p->bytes();
        return {std::move(p), b, std::nullopt};
    }
};

class NodeType {
public:
    NodeType(std::string name, int version, std::string doc)
        : name_(std::move(name)), version_(version), doc_(std::move(doc))
    {
    }
    virtual ~NodeType() = default;

    const std::string& name() const { return name_; }
    int version() const { return version_; }
    const std::string& doc() const { return doc_; }
    const std::vector<PortSpec>& inputs() const { return inputs_; }
    const std::vector<PortSpec>& outputs() const { return outputs_; }
    const std::vector<ParamSpec>& params() const { return params_; }
    int inputIndex(const std::string& name) const;
    int outputIndex(const std::string& name) const;
    int paramIndex(const std::string& name) const;
    const ParamSpec* param(const std::string& name) const;

    // The input whose result this node hands on unchanged at the current settings (a blur of
    // sigma 0), or nothing. Such a node shares its input's hash and result (at inputFrame, over
    // the region asked of the node): nothing is computed or cached twice.
    virtual std::optional<int> passThrough(const Context&) const { return std::nullopt; }
    virtual void hash(const Context& ctx, int output, Hasher& h) const;
    virtual Result compute(const Context& ctx, int output) const = 0;
    // Regions of interest, as Nuke's request pass: a node's output is asked for over a region
    // (Context::region, in the pixels of its frame, at the proxy's resolution; it may reach past
    // the frame). inputRegion says what part of an input that takes: the region itself for a
    // per-pixel operation (the default), grown by a filter's reach, mapped back through a
    // transform, or the input's whole frame (ctx.inputFormat) for one that needs all of it.
    virtual Box2i inputRegion(const Context& ctx, int input) const;
    // The frame (format) of an output at ctx.frame(), known without computing pixels: what a
    // request for "the whole picture" asks for. By default the first connected input's; a node
    // with no input to take it from (a generator, Read) says its own.
    virtual Box2i format(const Context& ctx) const;
    // The frame this node asks an input at when its own output is asked at ctx.frame(): the
    // frame itself, or another for a time node (an offset, a hold, a retime). Followed through a
    // pass-through as well, so a held drawing is one result however many frames show it.
    virtual double inputFrame(const Context& ctx, int input) const;
    // The frames this node has material for; by default its first connected input's.
    virtual std::optional<FrameRange> frameRange(const Context& ctx) const;
    // Output nodes (Write) are executed by a render, once a frame, and never cached.
    virtual bool isOutput() const { return false; }
    // What an output does at a frame, in two steps, so that a render can encode one frame while
    // it evaluates the next: prepare() pulls what it needs through ctx and returns the rest of the
    // work (encoding, writing), which must not touch ctx or the evaluator and may run on another
    // thread. An output type overrides execute() (all in one step) or prepare(); the evaluator
    // always calls prepare().
    virtual void execute(const Context&) const {}
    virtual std::function<void()> prepare(const Context& ctx) const
    {
        execute(ctx);
        return {};
    }
    // The files this node reads (Read) or writes (Write) at ctx.frame(), as resolved paths: what
    // a render checks for --skip-existing, to refuse overwriting one of its own inputs and to
    // find a frame that reads another's file. A Read holding a missing frame lists the missing
    // file after the one it holds. May throw kage::Error when the files cannot be resolved (a
    // missing frame).
    virtual std::vector<std::string> inputFiles(const Context&) const { return {}; }
    virtual std::vector<std::string> outputFiles(const Context&) const { return {}; }

protected:
    int addInput(PortSpec p)
    {
        inputs_.push_back(std::move(p));
        return int(inputs_.size()) - 1;
    }
    int addOutput(PortSpec p)
    {
        outputs_.push_back(std::move(p));
        return int(outputs_.size()) - 1;
    }
    // Declares a parameter, in `section` for the viewer (ParamSpec::section), and returns the
    // handle compute() reads it with. Throws kage::Error when the type already has a parameter of
    // that name, or the default is not a legal value: the type then fails to register.
    template <class T>
    Param<T> add(ParamDecl<T> p)
    {
        static_assert(readableAs<T>(ParamType::Float) || readableAs<T>(ParamType::Int) || readableAs<T>(ParamType::Bool) ||
                          readableAs<T>(ParamType::String) || readableAs<T>(ParamType::Vec2) || readableAs<T>(ParamType::Vec3) ||
                          readableAs<T>(ParamType::Enum),
                      "a parameter is read as double, int, bool, std::string, Vec2, Vec3 or an enum");
        return Param<T>(this, declare(std::move(p)));
    }
    template <class T>
    Param<T> add(std::string section, ParamDecl<T> p)
    {
        p.section = std::move(section);
        return add(std::move(p));
    }
    // A parameter without a handle (the testing harness's feeds read theirs by index).
    void addParam(ParamSpec p) { declare(std::move(p)); }
    // Appends every parameter at the frame and every input's hash: the default hash's body.
    void hashParamsAndInputs(const Context& ctx, Hasher& h) const;

private:
    int declare(ParamSpec p);

    std::string name_;
    int version_;
    std::string doc_;
    std::vector<PortSpec> inputs_, outputs_;
    std::vector<ParamSpec> params_;
};

template <class T>
T ParamSource::get(const Param<T>& p) const
{
    const int i = checked(p);
    return valueAs<T>(type().params()[size_t(i)], value(i));
}

} // namespace kage
