#pragma once
// A least-recently-used cache of computed results, keyed by content hash, bounded by bytes.
// Values are type-erased shared pointers: the key says what was computed, so the caller knows the
// type it stored. A result larger than the whole budget is handed back but not kept. Thread-safe.
#include "core/hash.h"

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>

namespace kage {

class Cache {
public:
    static constexpr size_t defaultBudget = size_t(2) << 30;  // 2 GiB: a few hundred 1080p layers.

    explicit Cache(size_t budgetBytes = defaultBudget) : budget_(budgetBytes) {}

    std::shared_ptr<const void> find(const Hash& key);
    void insert(const Hash& key, std::shared_ptr<const void> value, size_t bytes);
    void clear();
    void setBudget(size_t bytes);

    size_t budget() const { return budget_; }
    size_t bytes() const;
    size_t entries() const;

    struct Stats {
        size_t hits = 0, misses = 0, evictions = 0, peakBytes = 0;
    };
    Stats stats() const;

private:
    void evictTo(size_t limit);  // with mutex_ held

    struct Entry {
        Hash key;
        std::shared_ptr<const void> value;
        size_t bytes;
    };
    mutable std::mutex mutex_;
    size_t budget_;
    size_t bytes_ = 0;
    Stats stats_;
    std::list<Entry> lru_;  // most recently used first
    std::unordered_map<Hash, std::list<Entry>::iterator, HashHasher> index_;
};

} // namespace kage
