#include "core/pixel_memory.h"

#include <tbb/scalable_allocator.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <mutex>
#include <unordered_map>
#include <new>

#include <sys/mman.h>

namespace kage::pixel_memory {

namespace {

constexpr size_t hugePage = size_t(2) << 20;
constexpr size_t largeBlock = size_t(1) << 20;  // from here on a block is mapped and pooled

#if defined(KAGE_SANITIZE) || defined(KAGE_SANITIZE_THREAD)
constexpr bool pooled = false;
#else
constexpr bool pooled = true;
#endif

size_t roundUp(size_t bytes) { return (bytes + hugePage - 1) / hugePage * hugePage; }

// What is in use, counted apart from the pool's statistics (which see only large blocks, and
// nothing under the sanitizers): an atomic add a block, beside an allocation's own cost.
std::atomic<size_t> inUseTotal{0}, inUsePeak{0};

void countIn(size_t bytes)
{
    const size_t now = inUseTotal.fetch_add(bytes, std::memory_order_relaxed) + bytes;
    size_t peak = inUsePeak.load(std::memory_order_relaxed);
    while (now > peak && !inUsePeak.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
    }
}
void countOut(size_t bytes) { inUseTotal.fetch_sub(bytes, std::memory_order_relaxed); }

void* allocateBlock(size_t bytes);
void deallocateBlock(void* p, size_t bytes) noexcept;

struct Pool {
    struct Block {
        void* p;
        uint64_t released;  // when it came back, in release order
    };
    std::mutex mutex;
    std::multimap<size_t, Block> free;  // mapped size -> block
    // Every large block in use, with the size of its mapping: a pooled block handed out for a
    // smaller request (up to a quarter smaller) comes back as that request's size.
    std::unordered_map<void*, size_t> inUse;
    uint64_t releases = 0;
    size_t limit = size_t(512) << 20;
    Stats stats;

    // With mutex held: gives pooled blocks back, the longest pooled first, until at most `bytes`
    // are kept. (Oldest first, not largest: a drag at a new size must not see its blocks dropped
    // for the older, smaller ones of the last.) The pool holds a few hundred blocks at most, so
    // a scan is cheap beside an munmap.
    void shrinkTo(size_t bytes)
    {
        while (stats.pooledBytes > bytes && !free.empty()) {
            auto oldest = free.begin();
            for (auto it = free.begin(); it != free.end(); ++it)
                if (it->second.released < oldest->second.released) oldest = it;
            ::munmap(oldest->second.p, oldest->first);
            stats.pooledBytes -= oldest->first;
            stats.mappedBytes -= oldest->first;
            free.erase(oldest);
        }
    }
};

Pool& pool()
{
    static Pool* p = new Pool;  // never destroyed: images in static storage may outlive it
    return *p;
}

// A fresh 2 MiB-aligned mapping of `size` bytes (a multiple of 2 MiB), marked for huge pages.
void* mapFresh(size_t size)
{
    void* raw = ::mmap(nullptr, size + hugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const uintptr_t start = reinterpret_cast<uintptr_t>(raw);
    const uintptr_t aligned = (start + hugePage - 1) & ~uintptr_t(hugePage - 1);
    if (aligned > start) ::munmap(raw, aligned - start);
    const uintptr_t end = start + size + hugePage;
    if (end > aligned + size) ::munmap(reinterpret_cast<void*>(aligned + size), end - (aligned + size));
    void* p = reinterpret_cast<void*>(aligned);
    ::madvise(p, size, MADV_HUGEPAGE);  // advice only: without THP the block still works
    return p;
}

} // namespace

void* allocate(size_t bytes)
{
    void* p = allocateBlock(bytes);
    countIn(bytes);
    return p;
}

void deallocate(void* p, size_t bytes) noexcept
{
    if (!p) return;
    countOut(bytes);
    deallocateBlock(p, bytes);
}

size_t inUseBytes() { return inUseTotal.load(std::memory_order_relaxed); }
size_t peakInUseBytes() { return inUsePeak.load(std::memory_order_relaxed); }
void resetPeakInUse() { inUsePeak.store(inUseTotal.load(std::memory_order_relaxed), std::memory_order_relaxed); }

namespace {

void* allocateBlock(size_t bytes)
{
    if (!pooled) {
        void* p = std::malloc(bytes ? bytes : 1);
        if (!p) throw std::bad_alloc();
        return p;
    }
    if (bytes < largeBlock) {
        void* p = scalable_malloc(bytes ? bytes : 1);
        if (!p) throw std::bad_alloc();
        return p;
    }
    const size_t size = roundUp(bytes);
    Pool& pl = pool();
    {
        std::lock_guard lock(pl.mutex);
        // The smallest pooled block that fits, if it wastes at most a quarter of itself.
        auto it = pl.free.lower_bound(size);
        if (it != pl.free.end() && it->first - size <= it->first / 4) {
            void* p = it->second.p;
            pl.stats.pooledBytes -= it->first;
            pl.inUse.emplace(p, it->first);
            pl.free.erase(it);
            ++pl.stats.reused;
            return p;
        }
    }
    void* p = mapFresh(size);
    std::lock_guard lock(pl.mutex);
    pl.inUse.emplace(p, size);
    pl.stats.mappedBytes += size;
    ++pl.stats.mapped;
    return p;
}

void deallocateBlock(void* p, size_t bytes) noexcept
{
    if (!pooled) return std::free(p);
    if (bytes < largeBlock) return scalable_free(p);
    Pool& pl = pool();
    std::lock_guard lock(pl.mutex);
    const auto it = pl.inUse.find(p);
    const size_t size = it != pl.inUse.end() ? it->second : roundUp(bytes);
    if (it != pl.inUse.end()) pl.inUse.erase(it);
    if (size > pl.limit) {
        ::munmap(p, size);
        pl.stats.mappedBytes -= size;
        return;
    }
    pl.free.emplace(size, Pool::Block{p, ++pl.releases});
    pl.stats.pooledBytes += size;
    pl.shrinkTo(pl.limit);
}

} // namespace

Stats stats()
{
    Pool& pl = pool();
    std::lock_guard lock(pl.mutex);
    return pl.stats;
}

void setPoolLimit(size_t bytes)
{
    Pool& pl = pool();
    std::lock_guard lock(pl.mutex);
    pl.limit = bytes;
    pl.shrinkTo(bytes);
}

size_t poolLimit()
{
    Pool& pl = pool();
    std::lock_guard lock(pl.mutex);
    return pl.limit;
}

void trim()
{
    Pool& pl = pool();
    std::lock_guard lock(pl.mutex);
    pl.shrinkTo(0);
}

} // namespace kage::pixel_memory
