#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace kage::detail {

// Only the ThreadSanitizer build calls this (see parallel.h). The rows are dealt out one at a time
// from a shared counter, as a work-stealing scheduler would, so neighbouring rows run on different
// threads and a body that wrongly touches another row's data is seen. At least two threads, so
// that a one-core machine still runs the bodies concurrently.
void parallelForOnThreads(int begin, int end, const std::function<void(int)>& body)
{
    if (begin >= end) return;
    const int n = end - begin;
    const int threads = std::min(n, std::max(2, int(std::thread::hardware_concurrency())));
    std::atomic<int> next{begin};
    std::exception_ptr error;
    std::mutex errorMutex;
    auto work = [&] {
        for (int i = next++; i < end; i = next++) {
            try {
                body(i);
            } catch (...) {
                std::lock_guard lock(errorMutex);
                if (!error) error = std::current_exception();
            }
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(size_t(threads - 1));
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

} // namespace kage::detail
