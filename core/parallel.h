#pragma once
// Public (SDK), installed as <kage/core/parallel.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// Row loops run in parallel: kage::parallelFor(y0, y1, [&](int y) { ... }) runs the body once for
// every y in [y0, y1), on oneTBB's threads, and returns when all are done. Every kernel goes
// through it, so that one place decides how the engine runs in parallel.
//
// Under ThreadSanitizer (the tsan preset) the same bodies run on plain std::threads instead.
// Debian's oneTBB is not built with ThreadSanitizer, so TSan cannot see the hand-offs its
// scheduler makes inside the library and reports every pixel a parallel_for passes between
// threads as a race; no suppression can tell those from real ones. Threads it can see let it
// check what matters here: that the kernels' own bodies and the engine around them (cache,
// evaluator) share data correctly.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <functional>

namespace kage {

namespace detail {
void parallelForOnThreads(int begin, int end, const std::function<void(int)>& body);
}

template <class Body>
void parallelFor(int begin, int end, const Body& body)
{
#ifdef KAGE_SANITIZE_THREAD
    detail::parallelForOnThreads(begin, end, std::function<void(int)>(std::cref(body)));
#else
    // Isolated: a thread waiting for its loop runs only the loop's own work, never another
    // frame's kernel that might wait for what this thread is computing (graph/evaluator.cpp).
    tbb::this_task_arena::isolate([&] { tbb::parallel_for(begin, end, body); });
#endif
}

} // namespace kage
