#include "apps/kage-view/model/render_worker.h"

#include "apps/kage-view/model/view_region.h"

#include "core/cache.h"
#include "core/error.h"
#include "graph/evaluator.h"
#include "graph/exec.h"

#include <chrono>

namespace kage::view {

RenderWorker::RenderWorker(const Registry& registry, size_t cacheBytes, double patience)
    : registry_(registry), cache_(std::make_unique<Cache>(cacheBytes)), patience_(patience),
      lastFinished_(std::chrono::steady_clock::now()), thread_([this] { run(); })
{
}

RenderWorker::~RenderWorker()
{
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
}

uint64_t RenderWorker::request(RenderRequest r)
{
    uint64_t id;
    {
        std::lock_guard lock(mutex_);
        id = nextId_++;
        if (pending_) ++counts_.dropped;
        pending_.emplace(id, std::move(r));
        const double sinceShown = std::chrono::duration<double>(std::chrono::steady_clock::now() - lastFinished_).count();
        if (rendering_ && sinceShown < patience_) cancel_ = true;
        ++counts_.requested;
    }
    wake_.notify_all();
    return id;
}

std::optional<RenderResult> RenderWorker::take()
{
    std::lock_guard lock(mutex_);
    if (!finished_ || finished_->id <= takenId_) return std::nullopt;
    takenId_ = finished_->id;
    std::optional<RenderResult> out = std::move(finished_);
    finished_.reset();
    return out;
}

bool RenderWorker::busy() const
{
    std::lock_guard lock(mutex_);
    return pending_.has_value() || rendering_;
}

bool RenderWorker::waitIdle(double seconds) const
{
    std::unique_lock lock(mutex_);
    return idle_.wait_for(lock, std::chrono::duration<double>(seconds), [&] { return !pending_ && !rendering_; });
}

RenderWorker::Counts RenderWorker::counts() const
{
    std::lock_guard lock(mutex_);
    return counts_;
}

void RenderWorker::run()
{
    for (;;) {
        std::pair<uint64_t, RenderRequest> job;
        {
            std::unique_lock lock(mutex_);
            wake_.wait(lock, [&] { return stop_ || pending_; });
            if (stop_) return;
            job = std::move(*pending_);
            pending_.reset();
            rendering_ = true;
            cancel_ = false;
        }
        bool cancelled = false;
        RenderResult result = render(job.first, job.second, cancelled);
        {
            std::lock_guard lock(mutex_);
            rendering_ = false;
            if (cancelled) {
                ++counts_.cancelled;
            } else {
                ++counts_.rendered;
                lastFinished_ = std::chrono::steady_clock::now();
                if (!finished_ || finished_->id < result.id) finished_ = std::move(result);
            }
        }
        idle_.notify_all();
    }
}

RenderResult RenderWorker::render(uint64_t id, const RenderRequest& r, bool& cancelled)
{
    const auto t0 = std::chrono::steady_clock::now();
    RenderResult out;
    out.id = id;
    out.request = r;
    try {
        if (!r.graph) throw Error("nothing to render");
        const ExecGraph exec = compile(*r.graph, registry_);
        Evaluator eval(exec, *cache_);
        eval.setProxy(r.proxy);
        eval.setCancel(&cancel_);
        const auto resolve = [&](const std::string& link) {
            const size_t dot = link.find('.');
            const std::string node = link.substr(0, dot), output = dot == std::string::npos ? "" : link.substr(dot + 1);
            if (!r.graph->find(node)) throw Error("no node '" + node + "' to view");
            const auto src = exec.resolve(node, output);
            if (!src) throw Error("node '" + node + "' has nothing connected to show");
            return *src;
        };
        out.image = r.region ? eval.pullImage(resolve(r.node), r.frame, atProxy(*r.region, r.proxy)) : eval.pullImage(resolve(r.node), r.frame, 0);
        if (!r.bound.empty()) {
            // Through the same evaluator, at the proxy: the shadow's cast is cached from the
            // picture (or costs what the picture did); its bound scaled back to the frame's pixels.
            if (const int i = exec.find(r.bound); i >= 0) {
                const Box2i b = eval.pullImage(Source{i, 0}, r.frame, 0)->nonZeroBounds();
                if (!b.empty()) out.bound = Box2i{b.x0 * r.proxy, b.y0 * r.proxy, b.x1 * r.proxy, b.y1 * r.proxy};
            }
        }
        if (!r.measure.empty()) {
            const Source s = resolve(r.measure);
            int ref = 1;
            if (r.referenceFrame) ref = *r.referenceFrame;
            else if (const auto range = eval.frameRange(s.node)) ref = range->first;
            Evaluator full(exec, *cache_);  // the controls work in the frame's own pixels
            full.setCancel(&cancel_);
            const ImagePtr img = full.pullImage(s, ref, 0);
            out.stats = measureAlpha(*img);
            out.statsFrame = img->frame();
            // The frame shown, for a tracking light and the drawn foot and tip. A source with nothing
            // at this frame (a gap in its sequence) leaves them as at the reference: the picture
            // asked for may not need it.
            if (r.frame == ref) {
                out.nowStats = out.stats;
            } else {
                try {
                    out.nowStats = measureAlpha(*full.pullImage(s, r.frame, 0));
                } catch (const Error&) {
                }
            }
        }
    } catch (const Cancelled&) {
        cancelled = true;
        out.image.reset();
    } catch (const std::exception& e) {
        out.image.reset();
        out.error = e.what();
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

} // namespace kage::view
