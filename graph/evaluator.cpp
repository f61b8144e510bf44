#include "graph/evaluator.h"

#include "core/error.h"
#include "core/parallel.h"
#include "graph/frames.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <limits>
#include <thread>
#include <unordered_map>
#include <utility>

namespace kage {

// ---- HashMemo ------------------------------------------------------------------------------

// Made by each top-level call and shared by every nested one, so a node's hash is worked out once
// a call however many nodes ask for it. Locked: a parallel kernel's threads pull through it.
class HashMemo {
public:
    struct Key {
        int node, output;
        double frame;
        bool operator==(const Key&) const = default;
    };

    std::optional<Hash> find(const Key& k) const
    {
        std::lock_guard lock(mutex_);
        const auto it = hashes_.find(k);
        return it == hashes_.end() ? std::nullopt : std::optional<Hash>(it->second);
    }
    void insert(const Key& k, const Hash& h)
    {
        std::lock_guard lock(mutex_);
        hashes_.emplace(k, h);
    }
    // And the frames (formats) of outputs, which a request for the whole picture starts from.
    std::optional<Box2i> findFormat(const Key& k) const
    {
        std::lock_guard lock(mutex_);
        const auto it = formats_.find(k);
        return it == formats_.end() ? std::nullopt : std::optional<Box2i>(it->second);
    }
    void insertFormat(const Key& k, const Box2i& b)
    {
        std::lock_guard lock(mutex_);
        formats_.emplace(k, b);
    }
    std::vector<Hash> hashes() const
    {
        std::lock_guard lock(mutex_);
        std::vector<Hash> out;
        out.reserve(hashes_.size());
        for (const auto& entry : hashes_) out.push_back(entry.second);
        return out;
    }

private:
    struct KeyHash {
        size_t operator()(const Key& k) const
        {
            size_t h = std::hash<int>()(k.node) * 31 + std::hash<int>()(k.output);
            return h * 31 + std::hash<double>()(k.frame);
        }
    };
    mutable std::mutex mutex_;
    std::unordered_map<Key, Hash, KeyHash> hashes_;
    std::unordered_map<Key, Box2i, KeyHash> formats_;
};

// ---- Computes in progress ----------------------------------------------------------------------

namespace {

// The results being computed, by cache and key, so that pulls of one result on several threads at
// once (frames in flight that share a held drawing or a background) compute it once: a pull whose
// region lies inside one being computed waits for it and then finds it in the cache. Waits follow
// the graph's links, which have no cycles, and kage::parallelFor isolates each kernel, so that a
// thread waiting for its kernel runs only that kernel's work. A wait that would still close a
// cycle (a thread's kernel, waiting, runs work that needs what the thread is computing: a plugin's
// own parallel loop can do that) is not made: the pull computes the result itself. One table for
// every evaluator, not a member: Evaluator's layout is part of the plugin ABI.
class Computing {
public:
    // Returns once no compute of `key` over a region containing `region` is in progress on
    // another thread and registers this one; true when it waited (the caller looks in the cache
    // again before it computes).
    bool claim(const Cache* cache, const Hash& key, const Box2i& region)
    {
        const std::thread::id me = std::this_thread::get_id();
        std::unique_lock lock(mutex_);
        bool waited = false;
        for (;;) {
            auto& list = inProgress_[{cache, key}];
            const auto covering = std::find_if(list.begin(), list.end(), [&](const Claim& c) { return c.region.contains(region); });
            if (covering == list.end() || closesCycle(covering->thread, me)) {
                list.push_back({region, me});
                return waited;
            }
            waitingOn_[me] = {{cache, key}, *covering};
            done_.wait(lock);
            waitingOn_.erase(me);
            waited = true;
        }
    }
    void release(const Cache* cache, const Hash& key, const Box2i& region)
    {
        const std::thread::id me = std::this_thread::get_id();
        bool anyWaiting = false;
        {
            std::lock_guard lock(mutex_);
            const auto it = inProgress_.find({cache, key});
            auto& list = it->second;
            list.erase(std::find_if(list.begin(), list.end(), [&](const Claim& c) { return c.region == region && c.thread == me; }));
            if (list.empty()) inProgress_.erase(it);
            // A waiter registers under the lock before it waits, so none is missed: with none,
            // a release (nearly every one, outside frames in flight) wakes nobody.
            anyWaiting = !waitingOn_.empty();
        }
        if (anyWaiting) done_.notify_all();
    }

private:
    // Whether waiting for `holder` would wait, through the threads it waits for, for `me`. A
    // thread woken but not yet running is still listed as waiting: its wait counts only while
    // the claim it waits for is still held.
    bool closesCycle(std::thread::id holder, std::thread::id me) const
    {
        for (size_t steps = 0; steps <= waitingOn_.size(); ++steps) {
            if (holder == me) return true;
            const auto it = waitingOn_.find(holder);
            if (it == waitingOn_.end() || !held(it->second)) return false;
            holder = it->second.claim.thread;
        }
        return true;
    }
    struct Key {
        const Cache* cache;
        Hash hash;
        bool operator==(const Key&) const = default;
    };
    struct KeyHasher {
        size_t operator()(const Key& k) const { return HashHasher()(k.hash) ^ std::hash<const void*>()(k.cache); }
    };
    struct Claim {
        Box2i region;
        std::thread::id thread;
    };
    struct Wait {
        Key key;
        Claim claim;
    };
    bool held(const Wait& w) const
    {
        const auto it = inProgress_.find(w.key);
        return it != inProgress_.end() && std::any_of(it->second.begin(), it->second.end(), [&](const Claim& c) {
                   return c.thread == w.claim.thread && c.region == w.claim.region;
               });
    }
    std::mutex mutex_;
    std::condition_variable done_;
    std::unordered_map<Key, std::vector<Claim>, KeyHasher> inProgress_;
    std::unordered_map<std::thread::id, Wait> waitingOn_;  // a waiting thread -> the claim it waits for
};

Computing& computing()
{
    static Computing table;
    return table;
}

// A claim on computing a result (Computing::claim), released when it goes.
class Claimed {
public:
    Claimed(const Cache& cache, const Hash& key, const Box2i& region) : cache_(&cache), key_(key), region_(region)
    {
        computing().claim(cache_, key_, region_);
    }
    ~Claimed() { computing().release(cache_, key_, region_); }
    Claimed(const Claimed&) = delete;
    Claimed& operator=(const Claimed&) = delete;

private:
    const Cache* cache_;
    Hash key_;
    Box2i region_;
};

} // namespace

// ---- Context ---------------------------------------------------------------------------------

const ExecNode& Context::node() const { return eval_->graph_.nodes[size_t(node_)]; }

const NodeType& Context::type() const { return *node().type; }

Value Context::param(const std::string& name) const
{
    const int i = node().type->paramIndex(name);
    if (i < 0) fail("no parameter '" + name + "'");
    return value(i);
}

Value Context::value(int i) const { return valueAt(i, frame_); }

Value Context::valueAt(int i, double frame) const
{
    const ExecNode& n = node();
    const ParamValue& pv = *n.params[size_t(i)];
    Value v = pv.at(frame);
    // A keyed value is checked key by key as it loads, but a spline between keys can overshoot
    // them (and keys a hair apart can overflow): hold what a node sees to the parameter's range,
    // and where interpolation is not finite, to the key at or before the frame.
    if (pv.animated()) {
        const ParamSpec& spec = n.type->params()[size_t(i)];
        const auto& keys = pv.keys();
        for (size_t c = 0; c < size_t(componentCount(spec.type)); ++c) {
            double& x = v.v[c];
            if (!std::isfinite(x)) {
                size_t k = 0;
                while (k + 1 < keys.size() && keys[k + 1].frame <= frame) ++k;
                x = keys[k].v[c];
            }
            if (spec.min) x = std::max(x, *spec.min);
            if (spec.max) x = std::min(x, *spec.max);
            if (spec.type == ParamType::Int) x = std::clamp(x, -2147483648.0, 2147483647.0);
        }
    }
    const int f = eval_->proxy_;
    if (f != 1 && !v.automatic) {
        const ParamSpec& spec = n.type->params()[size_t(i)];
        if (spec.pixels) {
            for (size_t c = 0; c < size_t(componentCount(spec.type)); ++c) {
                double& x = v.v[c];
                if (spec.type != ParamType::Int) x /= f;
                // A count of pixels (a frame's width, a square's size) covers at least the
                // proxy pixels its full-size pixels touch, as a downsampled frame does.
                else x = spec.min ? std::max(std::ceil(x / f), *spec.min) : std::ceil(x / f);
            }
        }
    }
    return v;
}

int Context::proxy() const { return eval_->proxy_; }

bool Context::connected(int input) const
{
    const ExecNode& n = node();
    return input >= 0 && size_t(input) < n.inputs.size() && n.inputs[size_t(input)].has_value();
}

Hash Context::inputHash(int input) const { return inputHash(input, node().type->inputFrame(*this, input)); }

Hash Context::inputHash(int input, double frame) const
{
    if (!connected(input)) fail("input '" + node().type->inputs()[size_t(input)].name + "' is not connected");
    return eval_->hash(*memo_, *node().inputs[size_t(input)], frame);
}

Box2i Context::inputFormat(int input) const { return inputFormat(input, node().type->inputFrame(*this, input)); }

Box2i Context::inputFormat(int input, double frame) const
{
    if (!connected(input)) fail("input '" + node().type->inputs()[size_t(input)].name + "' is not connected");
    return eval_->format(*memo_, *node().inputs[size_t(input)], frame);
}

ImagePtr Context::inputImage(int input) const { return inputImage(input, node().type->inputFrame(*this, input)); }

ImagePtr Context::inputImage(int input, double frame) const { return inputImage(input, frame, node().type->inputRegion(*this, input)); }

ImagePtr Context::inputImage(int input, double frame, const Box2i& region) const
{
    if (!connected(input)) return nullptr;
    return std::static_pointer_cast<const Image>(eval_->pull(*memo_, *node().inputs[size_t(input)], frame, region).data);
}

ImagePtr Context::wholeInputImage(int input, double frame) const
{
    if (!connected(input)) return nullptr;
    return inputImage(input, frame, inputFormat(input, frame));
}

std::optional<Context> Context::upstream(int input) const
{
    if (!connected(input)) return std::nullopt;
    const Evaluator::Leaf at = eval_->passThroughSource(*memo_, *node().inputs[size_t(input)], node().type->inputFrame(*this, input), Box2i{});
    return Context(*eval_, *memo_, at.source.node, at.frame, Box2i{});
}

std::optional<FrameRange> Context::inputFrameRange(int input) const
{
    if (!connected(input)) return std::nullopt;
    return eval_->frameRange(*memo_, node().inputs[size_t(input)]->node);
}

std::string Context::outputPath(const std::string& file) const
{
    const std::filesystem::path p(file);
    if (p.is_absolute() || eval_->outputDirectory_.empty()) return file;
    return (std::filesystem::path(eval_->outputDirectory_) / p).string();
}

std::shared_ptr<const void> Context::memoImpl(const Hash& key, const std::function<Result()>& make) const
{
    // Claimed as pull claims a result: frames in flight that share a side result make it once.
    if (auto hit = eval_->cache_.findIfKept(key, Box2i::everything())) return hit;
    const Claimed claimed(eval_->cache_, key, Box2i::everything());
    if (auto hit = eval_->cache_.find(key)) return hit;
    Result r = make();
    eval_->cache_.insert(key, r.data, r.bytes);
    return r.data;
}

std::string Context::where() const
{
    if (forRange_) return "node '" + path() + "' (its frame range)";
    return "node '" + path() + "' at frame " + frameText(frame_);
}

void Context::fail(const std::string& message) const { throw Error(where() + ": " + message); }

int Context::frameNumber(double frame, const std::string& what) const
{
    try {
        return checkedFrame(frame, what);
    } catch (const Error& e) {
        fail(e.what());
    }
}

void Context::requireSameFrame(int input, const Image& image, int reference, const Box2i& frame) const
{
    if (image.frame() == frame) return;
    const auto size = [](const Box2i& b) { return std::to_string(b.width()) + " x " + std::to_string(b.height()); };
    const auto& ports = node().type->inputs();
    fail("input '" + ports[size_t(input)].name + "' is " + size(image.frame()) + " but input '" + ports[size_t(reference)].name + "' is " +
         size(frame) + ": both inputs must have the same frame size");
}

namespace {

// Runs f, giving any error that is not already a kage::Error the node and the frame.
template <class F>
auto naming(const std::string& path, double frame, F&& f)
{
    try {
        return f();
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw Error("node '" + path + "' at frame " + frameText(frame) + ": out of memory");
    } catch (const std::exception& e) {
        throw Error("node '" + path + "' at frame " + frameText(frame) + ": " + e.what());
    }
}

} // namespace

// ---- Evaluator -------------------------------------------------------------------------------

Evaluator::Evaluator(const ExecGraph& graph, Cache& cache)
    : graph_(graph), cache_(cache), counts_(graph.nodes.size(), 0), seconds_(graph.nodes.size(), 0.0)
{
}

void Evaluator::setProxy(int factor)
{
    if (factor != 1 && factor != 2 && factor != 4) throw Error("proxy factor " + std::to_string(factor) + ": expected 1, 2 or 4");
    proxy_ = factor;
}

Evaluator::Leaf Evaluator::passThroughSource(HashMemo& memo, Source s, double frame, const Box2i& region) const
{
    Leaf at{s, frame, region};
    for (;;) {
        const ExecNode& n = graph_.nodes[size_t(at.source.node)];
        Context ctx(*this, memo, at.source.node, at.frame, at.region);
        const auto p = n.type->passThrough(ctx);
        if (!p || !n.inputs[size_t(*p)]) return at;
        // Handed on unchanged, so over the same region (whatever the node would ask of that input
        // when it computes: a Crop covering the frame passes through, and its input's pixels
        // beyond the frame with it).
        at = {*n.inputs[size_t(*p)], n.type->inputFrame(ctx, *p), at.region};
    }
}

namespace {
// The time the inputs of the node computing on this thread took (Evaluator::pull).
thread_local double inputSecondsOnThisThread = 0;

// The parts of `region` outside `kept` (a box inside it): the bands above and below `kept`
// across the region, and those beside it over its rows. Disjoint, and with `kept` they tile it.
std::vector<Box2i> remainder(const Box2i& region, const Box2i& kept)
{
    std::vector<Box2i> parts;
    for (const Box2i& b : {Box2i{region.x0, region.y0, region.x1, kept.y0}, Box2i{region.x0, kept.y1, region.x1, region.y1},
                           Box2i{region.x0, kept.y0, kept.x0, kept.y1}, Box2i{kept.x1, kept.y0, region.x1, kept.y1}})
        if (!b.empty()) parts.push_back(b);
    return parts;
}

// One image over the union of the images' data windows, each image's pixels taken over its own
// box (the boxes disjoint): a result made of a cached one and the parts computed beside it.
Result stitch(const std::vector<std::pair<const Image*, Box2i>>& images)
{
    std::vector<std::pair<const Image*, Box2i>> parts;
    Box2i window;
    int64_t covered = 0;
    for (const auto& [img, box] : images) {
        const Box2i part = intersect(img->dataWindow(), box);
        if (part.empty()) continue;
        parts.push_back({img, part});
        window = unite(window, part);
        covered += part.area();
    }
    const Box2i frame = images.front().first->frame();
    // Where the parts fill the window (an opaque plate's do) every pixel is written below, and
    // zeroing the image first would be a pass over it for nothing.
    Image out = covered == window.area() ? Image::uninitialized(frame, window) : Image(frame, window);
    kage::parallelFor(window.y0, window.y1, [&](int y) {
        for (const auto& [img, part] : parts)
            if (y >= part.y0 && y < part.y1)
                std::memcpy(out.pixel(part.x0, y), img->pixel(part.x0, y), size_t(part.width()) * Image::channels * sizeof(float));
    });
    return Result::image(std::move(out));
}
} // namespace

Hash Evaluator::hash(Source s, double frame) const
{
    HashMemo memo;
    return hash(memo, s, frame);
}

// Neither the hash nor the frame depends on the region asked for: passing through is decided
// without one.
Hash Evaluator::hash(HashMemo& memo, Source s, double frame) const
{
    const HashMemo::Key key{s.node, s.output, frame};
    if (const auto known = memo.find(key)) return *known;
    const Leaf leaf = passThroughSource(memo, s, frame, Box2i{});
    Hasher h;
    if (proxy_ != 1) h.append("proxy").append(proxy_);  // full-resolution keys stay as they were
    const ExecNode& n = graph_.nodes[size_t(leaf.source.node)];
    n.type->hash(Context(*this, memo, leaf.source.node, leaf.frame, Box2i{}), leaf.source.output, h);
    const Hash out = h.finish();
    memo.insert(key, out);
    return out;
}

Box2i Evaluator::format(Source s, double frame) const
{
    HashMemo memo;
    return format(memo, s, frame);
}

Box2i Evaluator::format(HashMemo& memo, Source s, double frame) const
{
    const HashMemo::Key key{s.node, s.output, frame};
    if (const auto known = memo.findFormat(key)) return *known;
    const Leaf leaf = passThroughSource(memo, s, frame, Box2i{});
    const ExecNode& n = graph_.nodes[size_t(leaf.source.node)];
    const Box2i out = naming(n.path, leaf.frame, [&] { return n.type->format(Context(*this, memo, leaf.source.node, leaf.frame, Box2i{})); });
    memo.insertFormat(key, out);
    return out;
}

// After a pull, everything it hashed (what its result is made of) is made recent in the cache
// (Cache::refresh): a result served from the cache pull after pull would otherwise let its
// inputs age out under it.
Result Evaluator::pull(Source s, double frame, const Box2i& region) const
{
    HashMemo memo;
    Result out = pull(memo, s, frame, region);
    cache_.refresh(memo.hashes());
    return out;
}

Result Evaluator::pull(Source s, double frame, int overscan) const
{
    HashMemo memo;
    // Data that is not an image (a user type's port) has no frame: it is asked for whole.
    const ExecNode& n = graph_.nodes[size_t(s.node)];
    Result out = n.type->outputs()[size_t(s.output)].type != imagePort ? pull(memo, s, frame, Box2i::everything())
                                                                       : pull(memo, s, frame, format(memo, s, frame).grown(overscan));
    cache_.refresh(memo.hashes());
    return out;
}

Result Evaluator::pull(HashMemo& memo, Source s, double frame, const Box2i& region) const
{
    const Leaf at = passThroughSource(memo, s, frame, region);
    const Source leaf = at.source;
    const Hash key = hash(memo, leaf, at.frame);
    // A kept result is taken without a claim. Otherwise the result is claimed, which waits for a
    // pull on another thread computing it, and the cache asked again: a miss is counted only
    // then, so a pull that waited counts as one hit (and a result too large to keep is computed
    // again here).
    if (auto hit = cache_.findIfKept(key, at.region)) return {hit, 0, std::nullopt};
    const Claimed claimed(cache_, key, at.region);
    if (auto hit = cache_.find(key, at.region)) return {hit, 0, std::nullopt};
    if (cancel_ && cancel_->load(std::memory_order_relaxed)) throw Cancelled();
    const ExecNode& n = graph_.nodes[size_t(leaf.node)];
    // A pan moves the region a few pixels: the result kept for the region before covers most of
    // this one, and only the rest is computed, beside it. A node's result over a part of a region
    // is its result over the whole there, to the bit (tests/nodes/regions_test.cpp checks every
    // type), so the stitched image is what one compute would give. Only where the kept part is
    // at least half the region: each part costs a compute's fixed work (a filter's reach, the
    // inputs' pulls) again, and a copy of the kept pixels is not free either.
    Cache::Part kept;
    if (n.type->outputs()[size_t(leaf.output)].type == imagePort && at.region != Box2i::everything()) {
        kept = cache_.findOverlapping(key, at.region);
        kept.region = intersect(kept.region, at.region);
        if (!kept.value || 2 * kept.region.area() < at.region.area()) kept = {};
    }
    const auto computeOver = [&](const Box2i& region) { return n.type->compute(Context(*this, memo, leaf.node, at.frame, region), leaf.output); };
    const auto computeBeside = [&]() {
        std::vector<Result> parts;
        std::vector<std::pair<const Image*, Box2i>> images{{static_cast<const Image*>(kept.value.get()), kept.region}};
        for (const Box2i& part : remainder(at.region, kept.region)) {
            parts.push_back(computeOver(part));
            if (parts.back().valid && parts.back().valid->contains(at.region)) return parts.back();  // right everywhere: it alone
            images.push_back({static_cast<const Image*>(parts.back().data.get()), part});
        }
        return stitch(images);
    };
    Result out;
    // A node's own time: its inputs are pulled inside compute (on this thread), so what they took
    // is subtracted.
    const double outerInputs = std::exchange(inputSecondsOnThisThread, 0.0);
    const auto start = std::chrono::steady_clock::now();
    try {
        out = kept.value ? computeBeside() : computeOver(at.region);
    } catch (const Error&) {
        inputSecondsOnThisThread = outerInputs;
        throw;
    } catch (const std::bad_alloc&) {
        inputSecondsOnThisThread = outerInputs;
        // What was being done, and how much of it: the allocation that failed was the node's.
        throw Error("node '" + n.path + "' at frame " + frameText(at.frame) + ": out of memory computing its result over " +
                    std::to_string(at.region.width()) + " x " + std::to_string(at.region.height()) + " pixels");
    } catch (const std::exception& e) {
        inputSecondsOnThisThread = outerInputs;
        throw Error("node '" + n.path + "' at frame " + frameText(at.frame) + ": " + e.what());
    }
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double own = took - inputSecondsOnThisThread;
    inputSecondsOnThisThread = outerInputs + took;
    {
        std::lock_guard lock(countMutex_);
        ++counts_[size_t(leaf.node)];
        seconds_[size_t(leaf.node)] += own;
    }
    cache_.insert(key, out.valid ? *out.valid : at.region, out.data, out.bytes);
    // Checked again here, once the result is kept: a node computing when the cancel came (and
    // every node waiting on it) stops as soon as this returns to it.
    if (cancel_ && cancel_->load(std::memory_order_relaxed)) throw Cancelled();
    return out;
}

ImagePtr Evaluator::pullImage(Source s, double frame, const Box2i& region) const
{
    return std::static_pointer_cast<const Image>(pull(s, frame, region).data);
}

ImagePtr Evaluator::pullImage(Source s, double frame, int overscan) const
{
    return std::static_pointer_cast<const Image>(pull(s, frame, overscan).data);
}

void Evaluator::execute(int node, double frame) const
{
    if (auto finish = prepare(node, frame)) finish();
}


std::function<void()> Evaluator::prepare(int node, double frame) const
{
    const ExecNode& n = graph_.nodes[size_t(node)];
    // The memo goes when prepare returns: the closure it gives may not touch the Context.
    HashMemo memo;
    std::function<void()> finish = naming(n.path, frame, [&] { return n.type->prepare(Context(*this, memo, node, frame, Box2i{})); });
    {
        std::lock_guard lock(countMutex_);
        ++counts_[size_t(node)];
    }
    if (!finish) return {};
    return [finish = std::move(finish), path = n.path, frame] { naming(path, frame, finish); };
}

std::optional<FrameRange> Evaluator::frameRange(int node) const
{
    HashMemo memo;
    return frameRange(memo, node);
}

std::optional<FrameRange> Evaluator::frameRange(HashMemo& memo, int node) const
{
    Context ctx(*this, memo, node, 0, Box2i{});
    ctx.forRange_ = true;
    return graph_.nodes[size_t(node)].type->frameRange(ctx);
}

// As Nuke has it: a Write renders the project's range, which the first Read brought in sets, and
// the viewer's timeline shows that same range, so what is scrubbed is what renders. Here what the
// Write nodes write is the shot; a longer reference plate or a layer that feeds no Write does not
// lengthen it. A graph with no Write yet (a comp being sketched in the viewer) has no shot to
// render: then everything it holds can be scrubbed.
std::optional<FrameRange> Evaluator::graphFrameRange() const
{
    std::vector<int> nodes = graph_.outputs;
    if (nodes.empty())
        for (int i = 0; i < int(graph_.nodes.size()); ++i) nodes.push_back(i);
    std::optional<FrameRange> range;
    for (int n : nodes)
        if (const auto r = frameRange(n)) range = range ? FrameRange{std::min(range->first, r->first), std::max(range->last, r->last)} : *r;
    return range;
}

std::vector<std::string> Evaluator::inputFiles(int node, double frame) const
{
    HashMemo memo;
    return graph_.nodes[size_t(node)].type->inputFiles(Context(*this, memo, node, frame, Box2i{}));
}

std::vector<std::string> Evaluator::outputFiles(int node, double frame) const
{
    HashMemo memo;
    return graph_.nodes[size_t(node)].type->outputFiles(Context(*this, memo, node, frame, Box2i{}));
}

// What the memo of hashing the node's inputs holds is every key they need.
std::vector<Hash> Evaluator::hashesAt(int node, double frame) const
{
    HashMemo memo;
    const Context ctx(*this, memo, node, frame, Box2i{});
    for (int i = 0; i < int(graph_.nodes[size_t(node)].inputs.size()); ++i)
        if (ctx.connected(i)) (void)ctx.inputHash(i);
    return memo.hashes();
}

std::map<std::string, int> Evaluator::computeCounts() const
{
    std::lock_guard lock(countMutex_);
    std::map<std::string, int> out;
    for (size_t i = 0; i < counts_.size(); ++i) out[graph_.nodes[i].path] = counts_[i];
    return out;
}

std::map<std::string, double> Evaluator::computeSeconds() const
{
    std::lock_guard lock(countMutex_);
    std::map<std::string, double> out;
    for (size_t i = 0; i < seconds_.size(); ++i)
        if (counts_[i] > 0 && std::find(graph_.outputs.begin(), graph_.outputs.end(), int(i)) == graph_.outputs.end())
            out[graph_.nodes[i].path] += seconds_[i];
    return out;
}

void Evaluator::resetCounts() const
{
    std::lock_guard lock(countMutex_);
    std::fill(counts_.begin(), counts_.end(), 0);
    std::fill(seconds_.begin(), seconds_.end(), 0.0);
}

} // namespace kage
