#pragma once
// Public (SDK), installed as <kage/core/pixel_memory.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// Where pixel blocks come from.
//
// Large blocks (a layer's pixels, a shadow map, a blur's intermediate rows) are taken from the
// kernel in 2 MiB-aligned mappings marked for transparent huge pages, and when freed they are kept
// for the next block of about the same size instead of going back. On this workload the first
// write to fresh memory is what costs: the kernel zeroes and maps it a page at a time, about 12 us
// per 4 KiB page on this virtual machine, so a 1080p float RGBA layer copied into fresh 4 KiB pages
// costs some 99 ms, into fresh huge pages 9.5 ms, into reused memory 2.4 ms (`kage_bench
// --benchmark_filter=first_write`). glibc returns blocks over its mmap threshold to the kernel on every free and oneTBB's
// allocator keeps only a few, so the engine would pay the fresh cost for most results: after a
// light edit, all of them are new while the cache still holds the old ones until it evicts them.
//
// The pool is bounded (poolLimit, 512 MiB by default) and thread-safe; small blocks go to oneTBB's
// scalable allocator. Under the sanitizers every block comes from the ordinary allocator instead,
// so AddressSanitizer sees every access and ThreadSanitizer every hand-over between threads.
#include <cstddef>

namespace kage::pixel_memory {

void* allocate(size_t bytes);
void deallocate(void* p, size_t bytes) noexcept;

struct Stats {
    size_t pooledBytes = 0;  // freed blocks kept for reuse
    size_t mappedBytes = 0;  // large blocks taken from the kernel and not yet returned (in use or pooled)
    size_t reused = 0;       // large allocations served from the pool
    size_t mapped = 0;       // large allocations that took fresh memory from the kernel
};
Stats stats();

// The bytes of pixel blocks allocated and not yet freed, as asked for (every block, large or
// small, pooled or not: under the sanitizers too), and the most there have been at once since
// resetPeakInUse (or the start). A batch render measures a frame's pixels with them.
size_t inUseBytes();
size_t peakInUseBytes();
void resetPeakInUse();  // the peak starts again from what is in use now

// At most this many bytes of freed blocks are kept; a smaller limit returns the excess now.
void setPoolLimit(size_t bytes);
size_t poolLimit();
// Gives every pooled block back to the kernel.
void trim();

} // namespace kage::pixel_memory
