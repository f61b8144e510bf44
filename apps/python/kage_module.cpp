// The Python face of kage (`import kage`): the same engine as the kage CLI and kage-view, no second
// implementation of anything. Graphs are the engine's documents (graph/graph.h) edited in place,
// evaluation is graph/evaluator.h over a compiled graph, rendering is apps/kage/render.h, node
// testing is graph/testing.h. What only this file adds:
// - images out without copying: kage.Image holds the engine's ImagePtr and lends its pixels
//   through the buffer protocol, so an array made from it keeps the image alive by itself;
// - images in: the node type PythonArray, whose pixels are a NumPy array fed from Python;
// - the GIL released while the engine computes, and Ctrl-C on the main thread turned into the
//   engine's cancellation (Evaluator::setCancel, RenderOptions::stop) and then KeyboardInterrupt;
// - kage::Error raised as kage.Error, with the node, frame, file and line its message names.
#include "apps/kage/render.h"
#include "core/cache.h"
#include "core/error.h"
#include "core/hash.h"
#include "core/image.h"
#include "core/image_io.h"
#include "graph/evaluator.h"
#include "graph/exec.h"
#include "graph/format.h"
#include "graph/graph.h"
#include "graph/plugin.h"
#include "graph/plugins.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/eval.h>
#include <pybind11/stl.h>

#include <tbb/global_control.h>

#include <atomic>
#include <climits>
#include <cmath>
#include <csignal>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <regex>
#include <shared_mutex>

namespace py = pybind11;
using namespace kage;

namespace {

// ---- kage.Error ---------------------------------------------------------------------------------

py::object& errorType()
{
    static py::object* type = nullptr;  // made in PYBIND11_MODULE, alive as long as the module
    if (!type) type = new py::object();
    return *type;
}

// The parts of a kage message that say where: kage's messages name a file as "file:line:column: "
// (the innermost one, for a group file inside a graph), a node as "node 'path'" and a frame as
// "at frame N"; a file without a line is an absolute path in the message.
struct Where {
    std::optional<std::string> node, file;
    std::optional<int> frame, line;
};

Where whereOf(const std::string& m)
{
    Where w;
    static const std::regex fileLine(R"(([^\s:']+):(\d+):(\d+): )");
    static const std::regex node(R"(node '([^']+)')");
    static const std::regex frame(R"(at frame (-?\d+))");
    static const std::regex path(R"((?:^|[\s'])(/[^\s:']+))");
    std::smatch s;
    for (auto it = std::sregex_iterator(m.begin(), m.end(), fileLine); it != std::sregex_iterator(); ++it) {
        w.file = (*it)[1];
        w.line = std::stoi((*it)[2]);
    }
    if (!w.file && std::regex_search(m, s, path)) w.file = s[1];
    if (std::regex_search(m, s, node)) w.node = s[1];
    if (std::regex_search(m, s, frame)) w.frame = std::stoi(s[1]);
    return w;
}

// Sets kage.Error as the Python error; `frame` when the caller knows it better than the message.
void setError(const std::string& message, std::optional<int> frame = std::nullopt)
{
    const Where w = whereOf(message);
    py::object e = errorType()(message, py::arg("node") = w.node, py::arg("frame") = frame ? frame : w.frame,
                               py::arg("file") = w.file, py::arg("line") = w.line);
    PyErr_SetObject(errorType().ptr(), e.ptr());
}

[[noreturn]] void raise(const std::string& message, std::optional<int> frame = std::nullopt)
{
    setError(message, frame);
    throw py::error_already_set();
}

// ---- Ctrl-C ------------------------------------------------------------------------------------
//
// While the engine computes, the GIL is released and Python's own SIGINT handler only sets a flag
// Python would read once the call returns: a long frame could not be stopped. So, on the main
// thread (where Python handles signals), a call installs a handler of its own that asks the
// engine to stop, and once the engine has stopped, hands the signal back to Python
// (PyErr_SetInterruptEx), whose handler raises KeyboardInterrupt as it always does.

std::atomic<bool> interruptCancel{false};
std::atomic<int> interruptStop{0};
std::mutex interruptMutex;
int interruptDepth = 0;
struct sigaction pythonsAction;
unsigned long mainThread = 0;

extern "C" void onInterrupt(int sig)
{
    interruptStop.store(sig);
    interruptCancel.store(true);
}

class InterruptScope {
public:
    // With the GIL held.
    InterruptScope() : active_(PyThread_get_thread_ident() == mainThread)
    {
        if (!active_) return;
        std::lock_guard lock(interruptMutex);
        if (interruptDepth++ == 0) {
            interruptCancel = false;
            interruptStop = 0;
            struct sigaction ours {};
            ours.sa_handler = onInterrupt;
            sigemptyset(&ours.sa_mask);
            sigaction(SIGINT, &ours, &pythonsAction);
        }
    }
    ~InterruptScope() { leave(); }
    InterruptScope(const InterruptScope&) = delete;
    InterruptScope& operator=(const InterruptScope&) = delete;

    bool active() const { return active_; }
    const std::atomic<bool>* cancel() const { return active_ ? &interruptCancel : nullptr; }

    // With the GIL held, once the engine has returned: raises what Python's handler raises
    // (KeyboardInterrupt) when Ctrl-C came during the call.
    void finish()
    {
        if (leave()) {
            PyErr_SetInterruptEx(SIGINT);
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        }
    }

private:
    // Whether SIGINT came.
    bool leave()
    {
        if (!active_) return false;
        active_ = false;
        std::lock_guard lock(interruptMutex);
        const bool hit = interruptCancel.load();
        if (--interruptDepth == 0) sigaction(SIGINT, &pythonsAction, nullptr);
        return hit;
    }
    bool active_;
};

// Runs `f` with the GIL released under an InterruptScope; a cancellation the engine reports
// becomes KeyboardInterrupt.
template <class F>
auto interruptible(F&& f)
{
    InterruptScope scope;
    using R = decltype(f(scope));
    std::optional<R> result;
    bool cancelled = false;
    {
        py::gil_scoped_release release;
        try {
            result.emplace(f(scope));
        } catch (const Cancelled&) {
            cancelled = true;
        }
    }
    scope.finish();
    if (cancelled) raise("interrupted");  // cancelled, yet no SIGINT: another thread's Ctrl-C
    return std::move(*result);
}

// ---- Images ------------------------------------------------------------------------------------

py::tuple boxTuple(const Box2i& b) { return py::make_tuple(b.x0, b.y0, b.x1, b.y1); }

// An image the engine made, its pixels lent to NumPy (read-only: results are shared in the cache).
struct PyImage {
    ImagePtr image;

    py::buffer_info buffer() const
    {
        const Box2i& w = image->dataWindow();
        const py::ssize_t h = w.height(), width = w.width();
        static float none = 0;  // an empty data window still lends a valid pointer
        float* p = image->data() ? const_cast<float*>(image->data()) : &none;
        return py::buffer_info(p, sizeof(float), py::format_descriptor<float>::format(), 3,
                               {h, width, py::ssize_t(4)},
                               {py::ssize_t(sizeof(float)) * width * 4, py::ssize_t(sizeof(float)) * 4, py::ssize_t(sizeof(float))},
                               /*readonly=*/true);
    }
    // The whole frame, zero outside the data window: a copy.
    py::array_t<float> full() const
    {
        const Box2i& f = image->frame();
        py::array_t<float> out({py::ssize_t(f.height()), py::ssize_t(f.width()), py::ssize_t(4)});
        float* p = out.mutable_data();
        for (int y = f.y0; y < f.y1; ++y)
            image->copyRow(y, f.x0, f.x1, p + size_t(y - f.y0) * size_t(f.width()) * 4);
        return out;
    }
};

// A NumPy array as an engine image: (H, W, 4) premultiplied RGBA, (H, W, 3) opaque RGB, or (H, W) /
// (H, W, 1) a matte (every channel the value: premultiplied white at that coverage). Floats only:
// an 8-bit array would silently be 255 times too bright. `origin` places the array's top-left
// pixel in a frame of `frame` (width, height), by default the array's own size.
Image imageFromArray(const py::array& in, std::optional<std::pair<int, int>> origin, std::optional<std::pair<int, int>> frame,
                     const std::string& what)
{
    if (!in.ptr()) raise(what + ": expected a NumPy array");
    if (in.dtype().kind() != 'f')
        raise(what + ": expected a float array (scene-linear values), got dtype " + std::string(py::str(in.dtype())) +
              " (convert it first, e.g. a.astype(numpy.float32) / 255)");
    const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(in);
    const int nd = int(a.ndim());
    const int channels = nd == 2 ? 1 : nd == 3 ? int(a.shape(2)) : 0;
    if (nd < 2 || nd > 3 || (channels != 1 && channels != 3 && channels != 4))
        raise(what + ": expected an array of shape (height, width, 4), (height, width, 3) or (height, width), got " +
              std::string(py::str(py::module_::import("builtins").attr("tuple")(in.attr("shape")))));
    const long long h = a.shape(0), w = a.shape(1);
    if (h * w > maxImagePixels) raise(what + ": " + std::to_string(w) + " x " + std::to_string(h) + " pixels: at most 2^28");
    const auto [ox, oy] = origin.value_or(std::pair{0, 0});
    const auto [fw, fh] = frame.value_or(std::pair{int(w), int(h)});
    if (fw <= 0 || fh <= 0 || (long long)fw * fh > maxImagePixels)
        raise(what + ": frame " + std::to_string(fw) + " x " + std::to_string(fh) + ": expected a positive size of at most 2^28 pixels");
    if (std::abs(ox) > (1 << 28) || std::abs(oy) > (1 << 28)) raise(what + ": origin too far outside the frame");
    Image img(Box2i{0, 0, fw, fh}, Box2i{ox, oy, ox + int(w), oy + int(h)});
    const float* src = a.data();
    for (long long y = 0; y < h; ++y) {
        float* row = img.row(oy + int(y));
        for (long long x = 0; x < w; ++x) {
            const float* s = src + (y * w + x) * channels;
            float* d = row + x * 4;
            for (int c = 0; c < 4; ++c) {
                float v = channels == 1 ? s[0] : channels == 3 ? (c < 3 ? s[c] : 1.0f) : s[c];
                d[c] = std::isfinite(v) ? v : 0.0f;  // as Read reads non-finite values
            }
        }
    }
    return img;
}

// ---- PythonArray: images fed from Python -------------------------------------------------------

// The arrays fed into graphs, by key: an image for every frame (frame INT_MIN) or one per frame,
// each with its content hash, worked out once when fed.
struct Feed {
    std::map<int, std::pair<std::shared_ptr<const Image>, Hash>> frames;
    std::optional<FrameRange> range;
};

struct FeedStore {
    std::mutex mutex;
    std::map<std::string, std::shared_ptr<const Feed>> feeds;
    long long next = 0;
};
FeedStore& feedStore()
{
    static auto* store = new FeedStore;  // never destroyed: engine threads may still read it at exit
    return *store;
}

class PythonArrayNode final : public NodeType {
public:
    PythonArrayNode()
        : NodeType("PythonArray", 1,
                   "An image fed from Python (kage.Graph.add_array): exists only in the process that fed it; a saved graph holding "
                   "one renders only from that process")
    {
        addOutput({"out", imagePort, false, "the array's image"});
    }
    void hash(const Context& ctx, int, Hasher& h) const override { h.append(entry(ctx).second); }
    Result compute(const Context& ctx, int) const override
    {
        std::shared_ptr<const Image> full = entry(ctx).first;
        if (ctx.proxy() != 1) return Result::image(downsample(*full, ctx.proxy())).validEverywhere();
        const size_t bytes = full->bytes();
        return Result{std::move(full), bytes, std::nullopt}.validEverywhere();  // the fed image itself, not a copy
    }
    Box2i format(const Context& ctx) const override
    {
        const Box2i f = entry(ctx).first->frame();
        const int p = ctx.proxy();
        return {0, 0, (f.width() + p - 1) / p, (f.height() + p - 1) / p};
    }
    std::optional<FrameRange> frameRange(const Context& ctx) const override { return feed(ctx)->range; }

private:
    std::shared_ptr<const Feed> feed(const Context& ctx) const
    {
        const std::string key = ctx.get(key_);
        std::lock_guard lock(feedStore().mutex);
        auto it = feedStore().feeds.find(key);
        if (it == feedStore().feeds.end()) ctx.fail("no array is fed under key '" + key + "' in this process (kage.Graph.add_array feeds one)");
        return it->second;
    }
    std::pair<std::shared_ptr<const Image>, Hash> entry(const Context& ctx) const
    {
        auto f = feed(ctx);
        auto it = f->frames.find(INT_MIN);
        if (it == f->frames.end()) it = f->frames.find(ctx.frameNumber(ctx.frame(), "the frame"));
        if (it == f->frames.end())
            ctx.fail("no array was fed for frame " + std::to_string(int(std::lround(ctx.frame()))) + " (frames " +
                     std::to_string(f->range->first) + " to " + std::to_string(f->range->last) + " have one each)");
        return it->second;
    }
    const Param<std::string> key_ = add(stringParam("key", "", "which array, in this process's store"));
};

// ---- Graphs ------------------------------------------------------------------------------------

Registry& registry() { return Registry::global(); }

// A graph document shared by its Python object and the evaluators made over it. Edits take the
// lock exclusively, evaluations share it; `revision` counts the edits an evaluator must compile
// again for (anything but a new value of a parameter already set: compiled graphs point at the
// values, so that edit is seen in place, as the viewer's edits are).
struct GraphState {
    Graph graph;
    std::shared_mutex mutex;
    unsigned long long revision = 0;
    std::vector<std::string> feedKeys;

    ~GraphState()
    {
        std::lock_guard lock(feedStore().mutex);
        for (const auto& k : feedKeys) feedStore().feeds.erase(k);
    }
};

LoadOptions loadOptions()
{
    LoadOptions o;
    o.plugins = &registry();
    return o;
}

// Python values as the text format writes them: the same checks as a graph file's.
std::string jsonText(const py::handle& value)
{
    return py::str(py::module_::import("json").attr("dumps")(value));
}
py::object fromJson(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

class PyGraph {
public:
    PyGraph() : s_(std::make_shared<GraphState>()) {}
    explicit PyGraph(Graph g) : PyGraph() { s_->graph = std::move(g); }

    static PyGraph load(const std::string& path)
    {
        checkGraphFile(path);
        return PyGraph(loadGraph(path, registry(), loadOptions()));
    }
    static PyGraph parse(const std::string& text, const std::string& path)
    {
        return PyGraph(parseGraph(text, path, registry(), loadOptions()));
    }
    std::string text() const
    {
        std::shared_lock lock(s_->mutex);
        return saveGraph(s_->graph, registry());
    }
    void save(const std::string& path)
    {
        std::unique_lock lock(s_->mutex);
        writeGraph(s_->graph, registry(), path);
        s_->graph.path = path;
        ++s_->revision;  // relative files now resolve against the new folder
    }
    std::string path() const { return s_->graph.path; }

    std::string frames() const { return s_->graph.settings.frames; }
    void setFrames(const std::string& f)
    {
        edit([&](Graph& g) { g.settings.frames = f; });
    }

    std::vector<std::string> nodes() const
    {
        std::shared_lock lock(s_->mutex);
        std::vector<std::string> out;
        for (const auto& [name, n] : s_->graph.nodes) out.push_back(name);
        return out;
    }
    bool contains(const std::string& name) const
    {
        std::shared_lock lock(s_->mutex);
        return s_->graph.nodes.count(name) != 0;
    }

    py::dict node(const std::string& name) const
    {
        std::shared_lock lock(s_->mutex);
        const NodeDesc& n = find(name);
        py::dict d;
        d["name"] = n.name;
        d["type"] = n.type;
        if (n.type == groupTypeName) d["file"] = n.groupFile;
        py::dict inputs;
        for (const auto& [port, link] : n.inputs) inputs[py::str(port)] = link.text();
        d["inputs"] = inputs;
        py::dict params;
        for (const auto& [p, v] : n.params) params[py::str(p)] = fromJson(paramValueText(v, spec(n, p)));
        d["params"] = params;
        d["metadata"] = n.metadata.empty() ? py::object(py::none()) : fromJson(n.metadata);
        return d;
    }

    // Every parameter the node has (a group node: its promoted ones), with its spec.
    py::list params(const std::string& name) const
    {
        std::shared_lock lock(s_->mutex);
        const NodeDesc& n = find(name);
        std::vector<const ParamSpec*> specs;
        if (n.type == groupTypeName) {
            for (const auto& p : n.group->params) specs.push_back(&p.spec);
        } else {
            for (const auto& p : registry().find(n.type)->params()) specs.push_back(&p);
        }
        py::list out;
        for (const ParamSpec* sp : specs) {
            py::dict d;
            d["name"] = sp->name;
            d["type"] = paramTypeName(sp->type);
            d["default"] = fromJson(paramValueText(ParamValue(sp->defaultValue), *sp));
            d["min"] = sp->min ? py::object(py::float_(*sp->min)) : py::object(py::none());
            d["max"] = sp->max ? py::object(py::float_(*sp->max)) : py::object(py::none());
            d["choices"] = sp->choices;
            d["allows_auto"] = sp->allowAuto;
            d["section"] = sp->section;
            d["doc"] = sp->doc;
            d["set"] = n.params.count(sp->name) != 0;
            out.append(d);
        }
        return out;
    }

    std::string add(const std::string& type, std::optional<std::string> name, const py::dict& params, const py::dict& inputs,
                     std::optional<std::string> file)
    {
        std::unique_lock lock(s_->mutex);
        Graph& g = s_->graph;
        const std::string n = name ? *name : freeName(type);
        if (!validName(n)) raise(invalidNameMessage("node name", n));
        if (g.nodes.count(n)) raise("node '" + n + "' already exists");
        NodeDesc desc;
        if (type == groupTypeName) {
            if (!file) raise("node '" + n + "': a Group needs file= (its group definition's file)");
            // Through the loader, so a group file is found, read and checked as a graph's would be.
            const std::string text = R"({"kage": 1, "nodes": {")" + n + R"(": {"type": "Group", "file": )" + jsonText(py::str(*file)) + "}}}";
            Graph one = parseGraph(text, g.path.empty() ? "<python>" : g.path, registry(), loadOptions());
            desc = one.nodes.at(n);
        } else {
            if (file) raise("node '" + n + "': file= is for a Group only");
            if (!registry().find(type)) raise("node '" + n + "': unknown node type '" + type + "' (kage.node_types() lists them)");
            desc.name = n;
            desc.type = type;
        }
        g.nodes[n] = desc;
        try {
            for (auto [k, v] : params) setLocked(n, py::str(k), py::reinterpret_borrow<py::object>(v));
            for (auto [k, v] : inputs) connectLocked(py::str(v), n, py::str(k));
        } catch (...) {
            g.nodes.erase(n);
            throw;
        }
        ++s_->revision;
        return n;
    }

    void remove(const std::string& name)
    {
        std::unique_lock lock(s_->mutex);
        const NodeDesc& n = find(name);
        if (n.type == "PythonArray") {
            // Its array goes with it (results already cached keep theirs).
            const std::string key = n.params.at("key").constant().s;
            std::erase(s_->feedKeys, key);
            std::lock_guard store(feedStore().mutex);
            feedStore().feeds.erase(key);
        }
        s_->graph.nodes.erase(name);
        for (auto& [_, n] : s_->graph.nodes)
            std::erase_if(n.inputs, [&](const auto& in) { return in.second.node == name; });
        ++s_->revision;
    }

    void rename(const std::string& from, const std::string& to)
    {
        std::unique_lock lock(s_->mutex);
        Graph& g = s_->graph;
        find(from);
        if (from == to) return;
        if (!validName(to)) raise(invalidNameMessage("node name", to));
        if (g.nodes.count(to)) raise("node '" + to + "' already exists");
        g.rename(from, to);
        ++s_->revision;
    }

    void connect(const std::string& source, const std::string& node, const std::string& port)
    {
        std::unique_lock lock(s_->mutex);
        connectLocked(source, node, port);
        ++s_->revision;
    }

    void disconnect(const std::string& node, const std::string& port)
    {
        std::unique_lock lock(s_->mutex);
        NodeDesc& n = find(node);
        if (!n.inputs.erase(port)) raise("node '" + node + "': input '" + port + "' is not connected");
        ++s_->revision;
    }

    void set(const std::string& node, const std::string& param, const py::object& value)
    {
        std::unique_lock lock(s_->mutex);
        if (setLocked(node, param, value)) ++s_->revision;
    }

    void setKey(const std::string& node, const std::string& param, double frame, const py::object& value, const std::string& interp)
    {
        std::unique_lock lock(s_->mutex);
        NodeDesc& n = find(node);
        const ParamSpec& sp = spec(n, param);
        if (!isNumeric(sp.type)) raise(where(node, param) + ": a " + paramTypeName(sp.type) + " parameter takes no keys");
        Interp ip;
        if (!parseInterp(interp, ip)) raise(where(node, param) + ": interpolation '" + interp + "': expected constant, linear, smooth or spline");
        if (!std::isfinite(frame)) raise(where(node, param) + ": a key's frame must be finite");
        // The key's value is checked as a constant would be.
        const Value v = parseParamValue(jsonText(value), sp, where(node, param)).constant();
        const bool fresh = n.params.count(param) == 0;
        ParamValue& pv = n.params[param];
        if (fresh) pv = ParamValue(sp.defaultValue);
        if (!pv.animated()) {
            // The first key replaces the constant.
            ParamValue keyed;
            keyed.setKey({frame, v.v, ip});
            pv = keyed;
        } else {
            pv.setKey({frame, v.v, ip});
        }
        if (fresh) ++s_->revision;
    }

    void unset(const std::string& node, const std::string& param)
    {
        std::unique_lock lock(s_->mutex);
        NodeDesc& n = find(node);
        spec(n, param);
        if (n.params.erase(param)) ++s_->revision;
    }

    py::object get(const std::string& node, const std::string& param) const
    {
        std::shared_lock lock(s_->mutex);
        const NodeDesc& n = find(node);
        const ParamSpec& sp = spec(n, param);
        auto it = n.params.find(param);
        return fromJson(paramValueText(it != n.params.end() ? it->second : ParamValue(sp.defaultValue), sp));
    }

    // What the parameter takes at a frame: its keys interpolated, held to its range.
    py::object value(const std::string& node, const std::string& param, double frame) const
    {
        std::shared_lock lock(s_->mutex);
        const NodeDesc& n = find(node);
        const ParamSpec& sp = spec(n, param);
        auto it = n.params.find(param);
        Value v = it != n.params.end() ? it->second.at(frame) : sp.defaultValue;
        if (!v.automatic)
            for (int c = 0; c < componentCount(sp.type); ++c) {
                if (sp.min) v.v[size_t(c)] = std::max(v.v[size_t(c)], *sp.min);
                if (sp.max) v.v[size_t(c)] = std::min(v.v[size_t(c)], *sp.max);
            }
        return fromJson(paramValueText(ParamValue(v), sp));
    }

    void validate() const
    {
        std::shared_lock lock(s_->mutex);
        compile(s_->graph, registry());
    }

    std::string addArray(const py::object& images, std::optional<std::string> name, std::optional<std::pair<int, int>> origin,
                         std::optional<std::pair<int, int>> frame)
    {
        auto feed = makeFeed(images, origin, frame, "add_array");
        std::unique_lock lock(s_->mutex);
        const std::string n = name ? *name : freeName("array");
        if (!validName(n)) raise(invalidNameMessage("node name", n));
        if (s_->graph.nodes.count(n)) raise("node '" + n + "' already exists");
        std::string key;
        {
            std::lock_guard store(feedStore().mutex);
            key = "py" + std::to_string(++feedStore().next);
            feedStore().feeds[key] = feed;
        }
        s_->feedKeys.push_back(key);
        NodeDesc d;
        d.name = n;
        d.type = "PythonArray";
        Value v;
        v.s = key;
        d.params["key"] = ParamValue(v);
        s_->graph.nodes[n] = d;
        ++s_->revision;
        return n;
    }

    void setArray(const std::string& name, const py::object& images, std::optional<std::pair<int, int>> origin,
                  std::optional<std::pair<int, int>> frame)
    {
        auto feed = makeFeed(images, origin, frame, "set_array");
        std::unique_lock lock(s_->mutex);
        const NodeDesc& n = find(name);
        if (n.type != "PythonArray") raise("node '" + name + "' is a " + n.type + ", not a PythonArray (add_array makes one)");
        std::lock_guard store(feedStore().mutex);
        feedStore().feeds[n.params.at("key").constant().s] = feed;  // its hash changes with its content
    }

    const std::shared_ptr<GraphState>& state() const { return s_; }

private:
    template <class F>
    void edit(F&& f)
    {
        std::unique_lock lock(s_->mutex);
        f(s_->graph);
        ++s_->revision;
    }

    NodeDesc& find(const std::string& name) const
    {
        NodeDesc* n = s_->graph.find(name);
        if (!n) raise("no node '" + name + "' in the graph");
        return *n;
    }
    const ParamSpec& spec(const NodeDesc& n, const std::string& param) const
    {
        const ParamSpec* sp = findParamSpec(n, registry().find(n.type), param);
        if (!sp) raise("node '" + n.name + "' (" + n.type + ") has no parameter '" + param + "'");
        return *sp;
    }
    static std::string where(const std::string& node, const std::string& param) { return "node '" + node + "': parameter '" + param + "'"; }

    std::string freeName(const std::string& type) const
    {
        std::string base;
        for (char c : type) base += char(std::tolower(static_cast<unsigned char>(c)));
        for (int i = 1;; ++i) {
            std::string n = base + std::to_string(i);
            if (!s_->graph.nodes.count(n)) return n;
        }
    }

    // Whether the graph must be compiled again (the parameter was not set before).
    bool setLocked(const std::string& node, const std::string& param, const py::object& value)
    {
        NodeDesc& n = find(node);
        ParamValue pv = parseParamValue(value.is_none() ? std::string("null") : jsonText(value), spec(n, param), where(node, param));
        auto it = n.params.find(param);
        if (it != n.params.end()) {
            it->second = std::move(pv);  // in place: compiled graphs see it
            return false;
        }
        n.params.emplace(param, std::move(pv));
        return true;
    }

    void connectLocked(const std::string& source, const std::string& node, const std::string& port)
    {
        Graph& g = s_->graph;
        NodeDesc& n = find(node);
        Link link;
        const auto dot = source.find('.');
        link.node = source.substr(0, dot);
        if (dot != std::string::npos) link.output = source.substr(dot + 1);
        const NodeDesc* src = g.find(link.node);
        if (!src) raise("node '" + node + "': input '" + port + "': no node '" + link.node + "' to connect");
        // The ports as the loader checks them: a type's, or a group's interface.
        auto hasPort = [](const std::vector<PortSpec>& ports, const std::string& p) {
            return std::any_of(ports.begin(), ports.end(), [&](const PortSpec& s) { return s.name == p; });
        };
        const auto& inPorts = n.type == groupTypeName ? n.group->inputs : registry().find(n.type)->inputs();
        if (!hasPort(inPorts, port)) raise("node '" + node + "' (" + n.type + ") has no input '" + port + "'");
        if (link.node == node) raise("node '" + node + "': input '" + port + "': a node cannot feed itself");
        if (!link.output.empty()) {
            const auto& outPorts = src->type == groupTypeName ? src->group->outputs : registry().find(src->type)->outputs();
            if (!hasPort(outPorts, link.output)) raise("node '" + src->name + "' (" + src->type + ") has no output '" + link.output + "'");
        }
        n.inputs[port] = link;
    }

    static std::shared_ptr<const Feed> makeFeed(const py::object& images, std::optional<std::pair<int, int>> origin,
                                                std::optional<std::pair<int, int>> frame, const std::string& what)
    {
        auto feed = std::make_shared<Feed>();
        auto entry = [&](const py::handle& a, const std::string& w) {
            if (!py::isinstance<py::array>(a)) raise(w + ": expected a NumPy array");
            auto img = std::make_shared<const Image>(imageFromArray(py::reinterpret_borrow<py::array>(a), origin, frame, w));
            return std::pair{img, testing::imageHash(*img)};  // hashed once here, not at every evaluation
        };
        if (py::isinstance<py::dict>(images)) {
            for (auto [k, v] : py::reinterpret_borrow<py::dict>(images)) {
                if (!py::isinstance<py::int_>(k)) raise(what + ": the dict's keys are whole frame numbers");
                const int f = k.cast<int>();
                feed->frames[f] = entry(v, what + " (frame " + std::to_string(f) + ")");
            }
            if (feed->frames.empty()) raise(what + ": the dict holds no frame");
            feed->range = FrameRange{feed->frames.begin()->first, feed->frames.rbegin()->first};
        } else {
            if (!py::isinstance<py::array>(images)) raise(what + ": expected a NumPy array, or a dict of frame number to array");
            feed->frames[INT_MIN] = entry(images, what);
        }
        return feed;
    }

    std::shared_ptr<GraphState> s_;
};

// ---- Evaluation --------------------------------------------------------------------------------

size_t budgetBytes(double cacheMb)
{
    if (!(cacheMb > 0) || cacheMb > 1024.0 * 1024) raise("cache_mb " + std::to_string(cacheMb) + ": expected more than 0 and at most 1048576 (1 TiB)");
    return size_t(cacheMb * 1024 * 1024);
}

void checkProxy(int proxy)
{
    if (proxy != 1 && proxy != 2 && proxy != 4) raise("proxy " + std::to_string(proxy) + ": expected 1, 2 or 4");
}
void checkThreads(int threads)
{
    if (threads < 0 || threads > 1024) raise("threads " + std::to_string(threads) + ": expected 0 (every core) to 1024");
}

std::unique_ptr<tbb::global_control> threadLimit(int threads)
{
    if (threads <= 0) return nullptr;
    return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(threads));
}

class PyEvaluator {
public:
    PyEvaluator(const PyGraph& graph, double cacheMb, int threads, int proxy, const std::string& outputDir)
        : s_(graph.state()), cache_(budgetBytes(cacheMb)), threads_(threads), proxy_(proxy), outputDir_(outputDir)
    {
        checkProxy(proxy);
        checkThreads(threads);
        std::shared_lock lock(s_->mutex);
        compileLocked();
    }

    PyImage evaluate(const std::string& node, double frame, const std::string& output, std::optional<std::array<int, 4>> region,
                     int overscan)
    {
        checkFrame(frame);
        if (overscan < 0 || overscan > 1 << 16) raise("overscan " + std::to_string(overscan) + ": expected 0 to 65536");
        return interruptible([&](InterruptScope& scope) {
            auto [lock, ev] = ready(scope);
            const Source src = source(node, output);
            if (region) {
                const Box2i r{(*region)[0], (*region)[1], (*region)[2], (*region)[3]};
                return PyImage{ev->pullImage(src, frame, r)};
            }
            return PyImage{ev->pullImage(src, frame, overscan)};
        });
    }

    std::string hash(const std::string& node, double frame, const std::string& output)
    {
        checkFrame(frame);
        return interruptible([&](InterruptScope& scope) {
            auto [lock, ev] = ready(scope);
            return ev->hash(source(node, output), frame).hex();
        });
    }

    py::tuple format(const std::string& node, double frame, const std::string& output)
    {
        checkFrame(frame);
        const Box2i b = interruptible([&](InterruptScope& scope) {
            auto [lock, ev] = ready(scope);
            return ev->format(source(node, output), frame);
        });
        return boxTuple(b);
    }

    std::optional<std::pair<int, int>> frameRange(const std::string& node)
    {
        auto r = interruptible([&](InterruptScope& scope) {
            auto [lock, ev] = ready(scope);
            if (node.empty()) return ev->graphFrameRange();
            const int i = exec_->find(node);
            if (i < 0) throw Error("no node '" + node + "' to evaluate");
            return ev->frameRange(i);
        });
        if (!r) return std::nullopt;
        return std::pair{r->first, r->last};
    }

    void execute(const std::string& node, double frame)
    {
        checkFrame(frame);
        interruptible([&](InterruptScope& scope) {
            auto [lock, ev] = ready(scope);
            const int i = exec_->find(node);
            if (i < 0 || !exec_->nodes[size_t(i)].type->isOutput()) throw Error("node '" + node + "' is not an output node (a Write) to execute");
            ev->execute(i, frame);
            return 0;
        });
    }

    std::map<std::string, int> computeCounts()
    {
        std::lock_guard lock(mutex_);
        auto counts = countsBefore_;
        for (const auto& [node, n] : eval_->computeCounts()) counts[node] += n;
        return counts;
    }
    void resetCounts()
    {
        std::lock_guard lock(mutex_);
        countsBefore_.clear();
        eval_->resetCounts();
    }
    py::dict cacheStats()
    {
        const auto st = cache_.stats();
        py::dict d;
        d["hits"] = st.hits;
        d["misses"] = st.misses;
        d["evictions"] = st.evictions;
        d["bytes"] = cache_.bytes();
        d["peak_bytes"] = st.peakBytes;
        d["budget_bytes"] = cache_.budget();
        return d;
    }
    int proxy() const { return proxy_; }

private:
    static void checkFrame(double frame)
    {
        if (!std::isfinite(frame) || std::abs(frame) > 1e8) raise("frame " + std::to_string(frame) + ": expected a finite frame within -100000000 to 100000000");
    }

    // Holds the graph for reading while the engine works, compiled afresh if it was edited in a
    // way the compiled form cannot see. Without the GIL.
    struct Held {
        std::shared_lock<std::shared_mutex> graph;
        std::unique_lock<std::mutex> self;
    };
    std::pair<Held, Evaluator*> ready(InterruptScope& scope)
    {
        Held h{std::shared_lock(s_->mutex), std::unique_lock(mutex_)};
        if (revision_ != s_->revision) compileLocked();
        control_ = threadLimit(threads_);
        eval_->setCancel(scope.cancel());
        return {std::move(h), eval_.get()};
    }

    void compileLocked()
    {
        auto exec = std::make_unique<ExecGraph>(compile(s_->graph, registry()));
        // The counts so far are kept across compiles, as NodeHarness keeps them.
        if (eval_)
            for (const auto& [node, n] : eval_->computeCounts()) countsBefore_[node] += n;
        eval_ = std::make_unique<Evaluator>(*exec, cache_);
        eval_->setProxy(proxy_);
        eval_->setOutputDirectory(outputDir_);
        exec_ = std::move(exec);
        revision_ = s_->revision;
    }

    Source source(const std::string& node, const std::string& output) const
    {
        if (!s_->graph.find(node)) throw Error("no node '" + node + "' to evaluate");
        auto src = exec_->resolve(node, output);
        if (!src) throw Error("node '" + node + "' has no output " + (output.empty() ? std::string("to evaluate") : "'" + output + "'") +
                              " (an output node is executed, and a group's output may be fed by an unconnected input)");
        return *src;
    }

    std::shared_ptr<GraphState> s_;
    Cache cache_;
    int threads_, proxy_;
    std::string outputDir_;
    std::mutex mutex_;
    std::unique_ptr<ExecGraph> exec_;
    std::unique_ptr<Evaluator> eval_;
    std::unique_ptr<tbb::global_control> control_;
    std::map<std::string, int> countsBefore_;
    unsigned long long revision_ = 0;
};

// ---- Rendering ---------------------------------------------------------------------------------

py::dict renderFrames(const std::string& graphPath, const std::string& frames, const std::vector<std::string>& sets,
                      const std::string& outputDir, int proxy, double cacheMb, int threads, bool skipExisting, bool skipBadFrames,
                      const py::object& progress, int framesInFlight)
{
    checkProxy(proxy);
    checkThreads(threads);
    if (framesInFlight < 1 || framesInFlight > maxFramesInFlight)
        throw Error("frames_in_flight " + std::to_string(framesInFlight) + " is out of range [1, " + std::to_string(maxFramesInFlight) + "]");
    RenderOptions o;
    o.graphPath = graphPath;
    o.frames = frames;
    o.sets = sets;
    o.outputDir = outputDir;
    o.proxy = proxy;
    o.cacheBytes = cacheMb == 0 ? 0 : budgetBytes(cacheMb);
    o.skipExisting = skipExisting;
    o.skipBadFrames = skipBadFrames;
    o.framesInFlight = framesInFlight;
    if (threads == 1) o.overlapEncode = false;

    // The callback's exception, kept until the render has stopped.
    std::optional<py::error_already_set> callbackError;
    InterruptScope scope;
    // The render stops for Ctrl-C on the main thread (the scope's flags, which the signal handler
    // sets) or for a callback that raised; off the main thread only for the latter.
    std::atomic<int> localStop{0};
    std::atomic<bool> localCancel{false};
    std::atomic<int>& stop = scope.active() ? interruptStop : localStop;
    std::atomic<bool>& cancel = scope.active() ? interruptCancel : localCancel;
    o.stop = &stop;
    o.cancel = &cancel;
    RenderSummary summary;
    std::optional<std::string> error;
    {
        py::gil_scoped_release release;
        auto control = threadLimit(threads);
        try {
            summary = render(o, [&](const FrameReport& f, size_t done, size_t total) {
                if (progress.is_none() || callbackError) return;
                py::gil_scoped_acquire acquire;
                try {
                    progress(f.frame, done, total);
                } catch (py::error_already_set& e) {
                    callbackError.emplace(std::move(e));
                    stop = SIGTERM;  // stops before the next frame; the frame just written stays
                }
            });
        } catch (const Cancelled&) {
        } catch (const Error& e) {
            error = e.what();
        }
    }
    if (callbackError) {
        // Not Ctrl-C: no signal goes to Python (the flags are reset when the scope is entered again).
        interruptCancel = false;
        scope.finish();
        throw std::move(*callbackError);
    }
    scope.finish();
    if (error) raise(*error);
    for (const FrameReport& f : summary.frames)
        if (!f.ok && !skipBadFrames) raise(f.error, f.frame);

    py::list frameList;
    for (const FrameReport& f : summary.frames) {
        py::dict d;
        d["frame"] = f.frame;
        d["ok"] = f.ok;
        d["skipped"] = f.skipped;
        d["error"] = f.error.empty() ? py::object(py::none()) : py::object(py::str(f.error));
        d["seconds"] = f.seconds;
        frameList.append(d);
    }
    py::dict d;
    d["frames"] = frameList;
    d["seconds"] = summary.seconds;
    d["failed"] = summary.failed();
    d["skipped"] = summary.skipped();
    d["total"] = summary.total;
    d["cache_hits"] = summary.cacheHits;
    d["cache_misses"] = summary.cacheMisses;
    d["cache_peak_bytes"] = summary.cachePeakBytes;
    d["most_frames_in_flight"] = summary.mostFramesInFlight;
    d["node_seconds"] = summary.nodeSeconds;
    return d;
}

// Writes an array (or an image) to a file, converted by OpenColorIO as a Write node converts.
void writeArray(const std::string& path, const py::object& what, const std::string& colourSpace, const std::string& dataType)
{
    Image owned;
    const Image* img = nullptr;
    ImagePtr keep;
    if (py::isinstance<PyImage>(what)) {
        keep = what.cast<const PyImage&>().image;
        img = keep.get();
    } else {
        owned = imageFromArray(py::array::ensure(what), std::nullopt, std::nullopt, "write_image '" + path + "'");
        img = &owned;
    }
    WriteOptions wo;
    wo.colourSpace = colourSpace;
    wo.dataType = dataType;
    py::gil_scoped_release release;
    writeImage(path, {Layer{"", img}}, wo);
}

py::array_t<float> readArray(const std::string& path, const std::string& colourSpace)
{
    Image img;
    {
        py::gil_scoped_release release;
        img = readImage(path, colourSpace);
    }
    return PyImage{std::make_shared<const Image>(std::move(img))}.full();
}

// ---- Node testing ------------------------------------------------------------------------------

class PyHarness {
public:
    explicit PyHarness(const std::string& type) : h_(type, registry()) {}
    PyHarness& set(const std::string& param, const py::object& value)
    {
        h_.set(param, py::isinstance<py::str>(value) ? value.cast<std::string>() : jsonText(value));
        return *this;
    }
    PyHarness& input(const std::string& port, const py::object& array, std::optional<std::pair<int, int>> origin,
                     std::optional<std::pair<int, int>> frame)
    {
        Image img;
        if (py::isinstance<PyImage>(array)) img = *array.cast<const PyImage&>().image;
        else img = imageFromArray(py::array::ensure(array), origin, frame, "input '" + port + "'");
        h_.input(port, std::move(img));
        return *this;
    }
    PyHarness& disconnect(const std::string& port)
    {
        h_.disconnect(port);
        return *this;
    }
    PyHarness& proxy(int factor)
    {
        h_.proxy(factor);
        return *this;
    }
    PyImage evaluate(double frame, int overscan, const std::string& output, std::optional<std::array<int, 4>> region)
    {
        return interruptible([&](InterruptScope&) {
            if (region) return PyImage{h_.evaluateRegion(Box2i{(*region)[0], (*region)[1], (*region)[2], (*region)[3]}, frame)};
            if (!output.empty()) return PyImage{h_.evaluateOutput(output, frame, overscan)};
            return PyImage{h_.evaluate(frame, overscan)};
        });
    }
    void execute(double frame, const std::string& outputDir)
    {
        interruptible([&](InterruptScope&) {
            h_.execute(frame, outputDir);
            return 0;
        });
    }
    std::string hash(double frame) { return h_.hash(frame).hex(); }
    std::string inputHash(const std::string& port, double frame) { return h_.inputHash(port, frame).hex(); }
    int computeCount() const { return h_.computeCount(); }

private:
    testing::NodeHarness h_;
};

const Image& asImage(const py::object& o, Image& owned)
{
    if (py::isinstance<PyImage>(o)) return *o.cast<const PyImage&>().image;
    owned = imageFromArray(py::array::ensure(o), std::nullopt, std::nullopt, "compare");
    return owned;
}

} // namespace

PYBIND11_MODULE(kage, m)
{
    m.doc() = "kage: node-graph compositing with shadows for 2D animation, from Python.\n\n"
              "The same engine as the kage command and kage-view: load a graph (kage.Graph.load), edit it, evaluate any\n"
              "node's output as a NumPy array without copying (kage.Evaluator), feed arrays in (Graph.add_array), render\n"
              "frames to files (kage.render) and test node types (kage.NodeHarness). Failures raise kage.Error.";
    mainThread = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();

    py::object scope = m.attr("__dict__");
    py::exec(R"(
class Error(Exception):
    """A kage failure. str(e) is kage's message; the fields are what it names, or None:
    node (the node's path), frame, file and line (of a graph or group file)."""
    def __init__(self, message, node=None, frame=None, file=None, line=None):
        super().__init__(message)
        self.message = message
        self.node = node
        self.frame = frame
        self.file = file
        self.line = line
)",
             scope);
    errorType() = m.attr("Error");

    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const Error& e) {
            setError(e.what());
        }
    });

    static bool registered = false;
    if (!registered) {
        registry().add(std::make_unique<PythonArrayNode>());
        registered = true;
    }
    // As kage and kage-view do at start-up.
    loadPluginsFromEnvironment(registry());

    m.attr("__version__") = KAGE_VERSION;
    m.attr("PLUGIN_API_VERSION") = KAGE_PLUGIN_API_VERSION;

    m.def("node_types", [] { return registry().names(); }, "The names of every node type: the built-ins, the plugins' and PythonArray.");
    m.def(
        "node_type",
        [](const std::string& name) {
            const NodeType* t = registry().find(name);
            if (!t) raise("unknown node type '" + name + "'");
            py::dict d;
            d["name"] = t->name();
            d["doc"] = t->doc();
            d["version"] = t->version();
            py::list ins, outs, params;
            for (const auto& p : t->inputs()) ins.append(py::dict(py::arg("name") = p.name, py::arg("optional") = p.optional, py::arg("doc") = p.doc));
            for (const auto& p : t->outputs()) outs.append(py::dict(py::arg("name") = p.name, py::arg("doc") = p.doc));
            for (const auto& p : t->params())
                params.append(py::dict(py::arg("name") = p.name, py::arg("type") = paramTypeName(p.type),
                                       py::arg("default") = fromJson(paramValueText(ParamValue(p.defaultValue), p)), py::arg("doc") = p.doc));
            d["inputs"] = ins;
            d["outputs"] = outs;
            d["params"] = params;
            d["origin"] = registry().origin(name);
            return d;
        },
        py::arg("name"), "A node type's documentation, ports and parameters (with defaults), and the plugin it came from ('' for a built-in).");
    m.def(
        "load_plugin", [](const std::string& path) { loadPlugin(path, registry()); }, py::arg("path"),
        "Loads node types from a plugin (a shared library built with <kage/plugin.h>), once per process. Plugins on KAGE_PLUGIN_PATH\n"
        "and in a graph's settings.plugins are loaded without asking.");
    m.def("loaded_plugins", [] { return loadedPlugins(); }, "The plugin files loaded so far, in load order.");

    py::class_<PyImage>(m, "Image", py::buffer_protocol(),
                        "An image kage computed: scene-linear, premultiplied float RGBA. Its pixels are kage's own memory: numpy.asarray(image)\n"
                        "(or image.array) is a read-only (height, width, 4) float32 view of its data window, with no copy, and keeps the\n"
                        "pixels alive after the evaluator, the graph and the image are gone. Pixels outside the data window are 0.")
        .def_buffer([](PyImage& i) { return i.buffer(); })
        .def_property_readonly("frame", [](const PyImage& i) { return boxTuple(i.image->frame()); }, "The frame (x0, y0, x1, y1): 0, 0, width, height.")
        .def_property_readonly("data_window", [](const PyImage& i) { return boxTuple(i.image->dataWindow()); },
                               "The data window (x0, y0, x1, y1) in the frame's pixels: where the array's pixels are. It may be smaller than\n"
                               "the frame, or reach past it (overscan).")
        .def_property_readonly("width", [](const PyImage& i) { return i.image->frameWidth(); }, "The frame's width.")
        .def_property_readonly("height", [](const PyImage& i) { return i.image->frameHeight(); }, "The frame's height.")
        .def_property_readonly(
            "array", [](py::object self) { return py::module_::import("numpy").attr("asarray")(self); },
            "numpy.asarray(image): the data window's pixels, (height, width, 4) float32, read-only, not copied.")
        .def("full", &PyImage::full, "The whole frame as a new (height, width, 4) float32 array, 0 outside the data window (a copy).")
        .def_property_readonly("address", [](const PyImage& i) { return reinterpret_cast<uintptr_t>(i.image->data()); },
                               "Where kage holds the pixels (for checking that an array shares them).")
        .def("__repr__", [](const PyImage& i) {
            const Box2i& f = i.image->frame();
            const Box2i& w = i.image->dataWindow();
            return "<kage.Image " + std::to_string(f.width()) + "x" + std::to_string(f.height()) + ", data window (" + std::to_string(w.x0) +
                   ", " + std::to_string(w.y0) + ", " + std::to_string(w.x1) + ", " + std::to_string(w.y1) + ")>";
        });

    py::class_<PyGraph>(m, "Graph",
                        "A graph document as kage saves it: nodes by name, their set parameters, connections and settings.\n"
                        "Edits are checked as a graph file is (types, names, ports, parameter values and ranges); text() and save()\n"
                        "write the same text as kage's C++ writer. Evaluators made over a graph see its edits.")
        .def(py::init<>(), "An empty graph.")
        .def_static("load", &PyGraph::load, py::arg("path"),
                    "Loads a graph file, its group files and the plugins its settings name. Raises kage.Error naming the file and line.")
        .def_static("parse", &PyGraph::parse, py::arg("text"), py::arg("path") = "<python>",
                    "Parses graph text; `path` names it in messages and is where relative files resolve.")
        .def("text", &PyGraph::text, "The graph as kage writes it (byte for byte what save() writes).")
        .def("save", &PyGraph::save, py::arg("path"), "Writes the graph atomically; relative files then resolve against its folder.")
        .def_property_readonly("path", &PyGraph::path, "The file it was loaded from or saved to ('' for none).")
        .def_property("frames", &PyGraph::frames, &PyGraph::setFrames, "The shot's frame list (settings.frames), e.g. '1-24'; '' for the Write nodes' ranges.")
        .def("nodes", &PyGraph::nodes, "The nodes' names, sorted.")
        .def("__contains__", &PyGraph::contains)
        .def("__len__", [](const PyGraph& g) { return g.nodes().size(); })
        .def("node", &PyGraph::node, py::arg("name"),
             "A node as saved: {'name', 'type', 'inputs': {port: 'node[.output]'}, 'params': {set ones, as the file writes them},\n"
             "'metadata', and 'file' for a Group}.")
        .def("params", &PyGraph::params, py::arg("node"),
             "Every parameter the node has (a Group node: its promoted parameters), each a dict: name, type, default, min, max,\n"
             "choices, allows_auto, section, doc, and set (whether the graph sets it).")
        .def("add", &PyGraph::add, py::arg("type"), py::arg("name") = py::none(), py::arg("params") = py::dict(),
             py::arg("inputs") = py::dict(), py::arg("file") = py::none(),
             "Adds a node of a type (a Group with file= its group file, found as a graph file's are) and returns its name (a\n"
             "free one like 'blur1' when none is given). params: {name: value}; inputs: {port: 'node[.output]'}.")
        .def("remove", &PyGraph::remove, py::arg("name"), "Removes a node and every connection from it.")
        .def("rename", &PyGraph::rename, py::arg("old"), py::arg("new"), "Renames a node; the connections follow it.")
        .def("connect", &PyGraph::connect, py::arg("source"), py::arg("node"), py::arg("port"),
             "Feeds input `port` of `node` from `source` ('node' or 'node.output'). A cycle is found by validate().")
        .def("disconnect", &PyGraph::disconnect, py::arg("node"), py::arg("port"), "Leaves input `port` of `node` unconnected.")
        .def("set", &PyGraph::set, py::arg("node"), py::arg("param"), py::arg("value"),
             "Sets a parameter: a constant as the file writes it (2.5, [1, 0.5, 0], 'over', 'auto', True) or keys\n"
             "{'keys': [[frame, value, 'linear'], ...]}. Checked against the parameter's type and range.")
        .def("set_key", &PyGraph::setKey, py::arg("node"), py::arg("param"), py::arg("frame"), py::arg("value"),
             py::arg("interp") = "linear",
             "Sets (or replaces) a key of a numeric parameter; interp: constant, linear, smooth or spline. The first key\n"
             "replaces a constant.")
        .def("unset", &PyGraph::unset, py::arg("node"), py::arg("param"), "Returns a parameter to its default.")
        .def("get", &PyGraph::get, py::arg("node"), py::arg("param"), "A parameter's value as the file writes it (its default when not set).")
        .def("value", &PyGraph::value, py::arg("node"), py::arg("param"), py::arg("frame"),
             "What a parameter resolves to at a frame: keys interpolated, held to its range ('auto' stays 'auto').")
        .def("validate", &PyGraph::validate,
             "Checks the graph as a render would before its first frame (every required input connected, through groups;\n"
             "no cycle). Raises kage.Error naming the node and port.")
        .def("add_array", &PyGraph::addArray, py::arg("images"), py::arg("name") = py::none(), py::arg("origin") = py::none(),
             py::arg("frame") = py::none(),
             "Adds a PythonArray node whose image is a NumPy array: (h, w, 4) premultiplied RGBA, (h, w, 3) opaque RGB or (h, w)\n"
             "a matte, float; or a dict {frame: array} for one per frame. origin=(x, y) places it in a frame=(width, height).\n"
             "The pixels are copied in. Returns the node's name. Such a node exists only in this process.")
        .def("set_array", &PyGraph::setArray, py::arg("node"), py::arg("images"), py::arg("origin") = py::none(), py::arg("frame") = py::none(),
             "Replaces a PythonArray node's image(s); what depends on it is computed again.")
        .def("__repr__", [](const PyGraph& g) { return "<kage.Graph '" + g.path() + "', " + std::to_string(g.nodes().size()) + " nodes>"; });

    py::class_<PyEvaluator>(m, "Evaluator",
                            "Lazy, cached evaluation of a graph, as kage-view evaluates it. Edits to the graph are seen by the next call\n"
                            "(a new value of a set parameter in place, anything else by compiling again); cached results whose inputs did\n"
                            "not change are reused. Calls release the GIL, and Ctrl-C on the main thread stops the engine within a node and\n"
                            "raises KeyboardInterrupt.")
        .def(py::init<const PyGraph&, double, int, int, const std::string&>(), py::arg("graph"), py::arg("cache_mb") = 2048.0,
             py::arg("threads") = 0, py::arg("proxy") = 1, py::arg("output_dir") = "",
             "cache_mb: the cache's budget; threads: 0 for every core; proxy: 1, 2 or 4 (images that many times smaller);\n"
             "output_dir: where Write nodes put relative files.")
        .def("evaluate", &PyEvaluator::evaluate, py::arg("node"), py::arg("frame") = 1.0, py::arg("output") = "",
             py::arg("region") = py::none(), py::arg("overscan") = 0,
             "A node's output at a frame as a kage.Image: the whole picture (grown by overscan), or region=(x0, y0, x1, y1).")
        .def("hash", &PyEvaluator::hash, py::arg("node"), py::arg("frame") = 1.0, py::arg("output") = "",
             "The hash of a node's output at a frame (hex): equal hashes, equal pixels.")
        .def("format", &PyEvaluator::format, py::arg("node"), py::arg("frame") = 1.0, py::arg("output") = "",
             "A node's frame (x0, y0, x1, y1) at a frame, without computing pixels.")
        .def("frame_range", &PyEvaluator::frameRange, py::arg("node") = "",
             "(first, last) frames a node has material for, or the graph's range for node=''; None when unbounded.")
        .def("execute", &PyEvaluator::execute, py::arg("node"), py::arg("frame") = 1.0, "Runs an output node (a Write) at a frame: writes its files.")
        .def("compute_counts", &PyEvaluator::computeCounts, "How often each node (by path) was computed.")
        .def("reset_counts", &PyEvaluator::resetCounts, "Sets every node's compute count to 0.")
        .def("cache_stats", &PyEvaluator::cacheStats, "The cache's hits, misses, evictions, bytes, peak_bytes and budget_bytes.")
        .def_property_readonly("proxy", &PyEvaluator::proxy, "The proxy factor it evaluates at (1, 2 or 4).");

    m.def("render", &renderFrames, py::arg("graph"), py::arg("frames") = "", py::arg("sets") = std::vector<std::string>{},
          py::arg("output_dir") = "", py::arg("proxy") = 1, py::arg("cache_mb") = 0.0, py::arg("threads") = 0,
          py::arg("skip_existing") = false, py::arg("skip_bad_frames") = false, py::arg("progress") = py::none(),
          py::arg("frames_in_flight") = RenderOptions{}.framesInFlight,
          "Renders a saved graph's Write nodes over a frame list, exactly as `kage render` does. sets: ['NODE.PARAM=VALUE'].\n"
          "frames_in_flight: how many frames at most are worked on at once (1 to 8), as --frames-in-flight.\n"
          "progress(frame, done, total) is called after each frame. Returns a summary dict (frames, seconds, failed, ...).\n"
          "A failing frame raises kage.Error (its frame field set) unless skip_bad_frames; Ctrl-C stops it within a node\n"
          "(nothing half-written is left) and raises KeyboardInterrupt.");
    m.def("write_image", &writeArray, py::arg("path"), py::arg("image"), py::arg("colorspace") = "auto", py::arg("data_type") = "auto",
          "Writes a kage.Image or a float array (as add_array takes them) to a file, converted with OpenColorIO as a Write node\n"
          "converts (sRGB for 8- and 16-bit formats, scene-linear for float ones, unless colorspace says).");
    m.def("read_image", &readArray, py::arg("path"), py::arg("colorspace") = "auto",
          "Reads a file as a Read node reads it: scene-linear, premultiplied (height, width, 4) float32.");

    py::class_<PyHarness>(m, "NodeHarness",
                          "Tests one node type on the real engine (graph/testing.h): set parameters, feed arrays, evaluate, hash and count\n"
                          "computations.\n\n    h = kage.NodeHarness('Blur')\n    h.set('sigma', 2).input('in', array)\n"
                          "    out = numpy.asarray(h.evaluate())")
        .def(py::init<const std::string&>(), py::arg("type"))
        .def("set", &PyHarness::set, py::arg("param"), py::arg("value"), py::return_value_policy::reference_internal,
             "A parameter as a graph file writes it (a str is read as the file's bare word: 'over', 'auto', '{\"keys\": ...}').")
        .def("input", &PyHarness::input, py::arg("port"), py::arg("image"), py::arg("origin") = py::none(), py::arg("frame") = py::none(),
             py::return_value_policy::reference_internal, "Feeds an input with an array (as Graph.add_array takes it) or a kage.Image.")
        .def("disconnect", &PyHarness::disconnect, py::arg("port"), py::return_value_policy::reference_internal, "Leaves an input unfed.")
        .def("proxy", &PyHarness::proxy, py::arg("factor"), py::return_value_policy::reference_internal, "Proxy rendering: 1, 2 or 4.")
        .def("evaluate", &PyHarness::evaluate, py::arg("frame") = 1.0, py::arg("overscan") = 0, py::arg("output") = "",
             py::arg("region") = py::none(), "The node's output (the whole picture, a named output or a region) as a kage.Image.")
        .def("execute", &PyHarness::execute, py::arg("frame") = 1.0, py::arg("output_dir") = "", "Runs an output node (a Write).")
        .def("hash", &PyHarness::hash, py::arg("frame") = 1.0, "The hash of the node's output at a frame (hex).")
        .def("input_hash", &PyHarness::inputHash, py::arg("port"), py::arg("frame") = 1.0, "The hash of what feeds an input, as the engine sees it.")
        .def_property_readonly("compute_count", &PyHarness::computeCount, "How many times the node computed so far.");

    m.def(
        "compare",
        [](const py::object& a, const py::object& b) {
            Image ownA, ownB;
            const auto d = testing::compare(asImage(a, ownA), asImage(b, ownB));
            return py::dict(py::arg("max_abs") = d.maxAbs, py::arg("mean_abs") = d.meanAbs, py::arg("frames_differ") = d.framesDiffer);
        },
        py::arg("a"), py::arg("b"), "Compares two images (kage.Image or arrays): max_abs, mean_abs over the data windows, frames_differ.");
    m.def(
        "image_hash", [](const py::object& a) {
            Image own;
            return testing::imageHash(asImage(a, own)).hex();
        },
        py::arg("image"), "The content hash of an image: frame, data window and pixels.");
}
