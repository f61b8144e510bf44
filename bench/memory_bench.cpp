// first_write: what one 1920 x 1080 float RGBA layer costs to write (a memcpy, as Composite copies
// its background) into memory of each kind: fresh 4 KiB pages from the kernel (what glibc hands
// over for a block this size), fresh transparent huge pages, and a block the pixel pool kept from
// the last layer (core/pixel_memory.h). The gap between the three is why the pool exists.
//
//   build/release/bench/kage_bench --benchmark_filter=first_write
// layer_copy: the same copy into a kept block, a row at a time on kage::parallelFor (as
// Composite copies the rows of its background that its foreground does not touch), on one thread
// and on two: whether a second core copies any faster, or one core already takes what the memory
// gives.
//   build/release/bench/kage_bench --benchmark_filter=layer_copy
#include "core/image.h"
#include "core/parallel.h"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include <sys/mman.h>

namespace {

constexpr size_t layerBytes = size_t(1920) * 1080 * 4 * sizeof(float);

const std::vector<char>& source()
{
    static const std::vector<char> s(layerBytes, 1);
    return s;
}

void fresh(benchmark::State& state, bool huge)
{
    const size_t page = size_t(2) << 20, size = layerBytes + page;
    for (auto _ : state) {
        char* raw = static_cast<char*>(::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
        if (raw == MAP_FAILED) return state.SkipWithError("mmap failed");
        char* p = reinterpret_cast<char*>((reinterpret_cast<uintptr_t>(raw) + page - 1) & ~uintptr_t(page - 1));
        ::madvise(p, layerBytes, huge ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
        std::memcpy(p, source().data(), layerBytes);
        benchmark::DoNotOptimize(p);
        ::munmap(raw, size);
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(layerBytes));
}

void pooled(benchmark::State& state)
{
    const kage::Box2i frame{0, 0, 1920, 1080};
    kage::pixel_memory::Stats before = kage::pixel_memory::stats();
    for (auto _ : state) {
        kage::Image img = kage::Image::uninitialized(frame, frame);
        std::memcpy(img.data(), source().data(), layerBytes);
        benchmark::DoNotOptimize(img.data());
    }
    const kage::pixel_memory::Stats after = kage::pixel_memory::stats();
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(layerBytes));
    state.counters["fresh_blocks"] = double(after.mapped - before.mapped);
    state.counters["reused_blocks"] = double(after.reused - before.reused);
}

void layerCopy(benchmark::State& state)
{
    const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(0)));
    const kage::Box2i frame{0, 0, 1920, 1080};
    kage::Image img = kage::Image::uninitialized(frame, frame);
    std::memset(img.data(), 0, layerBytes);  // touched: no first-write cost in the figure
    const size_t rowBytes = layerBytes / 1080;
    for (auto _ : state) {
        kage::parallelFor(0, 1080, [&](int y) { std::memcpy(img.row(y), source().data() + size_t(y) * rowBytes, rowBytes); });
        benchmark::DoNotOptimize(img.data());
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(layerBytes));
}

} // namespace

BENCHMARK(layerCopy)->Name("layer_copy")->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(fresh, fresh_4k_pages, false)->Name("first_write/fresh_4k_pages")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(fresh, fresh_huge_pages, true)->Name("first_write/fresh_huge_pages")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(pooled)->Name("first_write/pixel_pool")->Unit(benchmark::kMillisecond)->UseRealTime();
