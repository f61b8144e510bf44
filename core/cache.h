#pragma once
// Public (SDK), installed as <kage/core/cache.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// A least-recently-used cache of computed results, keyed by content hash, bounded by bytes.
// Values are type-erased shared pointers: the key says what was computed, so the caller knows the
// type it stored. A result larger than the whole budget is handed back but not kept. Thread-safe.
//
// An image is kept with the region it is valid over (the region of interest it was computed
// for): a request for a region inside it is served by it, so a smaller view of what was computed
// costs nothing, and inserting a result makes the ones it covers redundant (they are dropped).
// A result without a region (a side result) is valid everywhere. A request that no result
// contains can still find the one that overlaps it most (findOverlapping): a pan moves the
// region by a few pixels, and the caller computes only what is new.
#include "core/box.h"
#include "core/hash.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

namespace kage {

class Cache {
public:
    static constexpr size_t defaultBudget = size_t(2) << 30;  // 2 GiB: a few hundred 1080p layers.

    explicit Cache(size_t budgetBytes = defaultBudget) : budget_(budgetBytes) {}

    std::shared_ptr<const void> find(const Hash& key) { return find(key, Box2i::everything()); }
    void insert(const Hash& key, std::shared_ptr<const void> value, size_t bytes) { insert(key, Box2i::everything(), std::move(value), bytes); }
    // The result of `key` valid over a region that contains `region`, or null.
    std::shared_ptr<const void> find(const Hash& key, const Box2i& region);
    // As find, but a result not found is not counted as a miss (a hit is counted): for a caller
    // that looks first without waiting and then, having waited for another thread computing the
    // result, looks again with find, so that each request counts once.
    std::shared_ptr<const void> findIfKept(const Hash& key, const Box2i& region);
    // The result of `key` whose region overlaps `region` most (over the largest area), with that
    // region; null when none overlaps. It is used as a hit is (it becomes the most recent), but
    // counted in no statistic: the caller has counted its find.
    struct Part {
        std::shared_ptr<const void> value;
        Box2i region;
    };
    Part findOverlapping(const Hash& key, const Box2i& region);
    // Makes each key's entry used last (found or inserted) the most recent again, counted in no
    // statistic: what a result just used is made of. The evaluator calls it with every key a pull
    // hashed, so that a result that keeps being served from the cache (a plate's Crop a pan asks
    // for again) does not let what it was computed from (the plate, decoded whole) age out under
    // it and be decoded again when the Crop next needs a new region. A key's other regions age
    // as they did.
    void refresh(const std::vector<Hash>& keys);
    // Keeps a result valid over `region`; results of the same key over regions inside it go.
    void insert(const Hash& key, const Box2i& region, std::shared_ptr<const void> value, size_t bytes);
    void clear();
    void setBudget(size_t bytes);

    size_t budget() const { return budget_; }
    size_t bytes() const;
    size_t entries() const;

    // Generations (a batch render counts its frames with them): every entry remembers the
    // generation it was last found or inserted in.
    uint64_t nextGeneration();
    uint64_t generation() const;
    // Drops every entry for which drop(key, generation last used) is true.
    void evictIf(const std::function<bool(const Hash&, uint64_t)>& drop);

    struct Stats {
        size_t hits = 0, misses = 0, evictions = 0, peakBytes = 0;
    };
    Stats stats() const;

private:
    void evictTo(size_t limit);  // with mutex_ held
    std::shared_ptr<const void> findLocked(const Hash& key, const Box2i& region);  // a hit counted; with mutex_ held

    struct Entry {
        Hash key;
        Box2i region;
        std::shared_ptr<const void> value;
        size_t bytes;
        uint64_t used;
        uint64_t stamp;  // when last found or inserted, in the order of those events (cache.cpp)
    };
    using Iterator = std::list<Entry>::iterator;
    void erase(Iterator it);  // with mutex_ held
    mutable std::mutex mutex_;
    size_t budget_;
    size_t bytes_ = 0;
    uint64_t generation_ = 0;
    Stats stats_;
    std::list<Entry> lru_;  // most recently used first
    // Each key's entries, one a region (most keys have one).
    std::unordered_map<Hash, std::vector<Iterator>, HashHasher> index_;
};

} // namespace kage
