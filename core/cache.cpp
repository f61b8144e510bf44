#include "core/cache.h"

#include <algorithm>
#include <atomic>

namespace kage {

namespace {
// The order entries were found or inserted in, counted across every cache in the process: a
// counter in the Cache would change its size, which the SDK keeps within a plugin API version.
std::atomic<uint64_t> stamps{0};
uint64_t nextStamp() { return stamps.fetch_add(1, std::memory_order_relaxed) + 1; }
} // namespace

std::shared_ptr<const void> Cache::find(const Hash& key, const Box2i& region)
{
    std::lock_guard lock(mutex_);
    if (auto hit = findLocked(key, region)) return hit;
    ++stats_.misses;
    return nullptr;
}

std::shared_ptr<const void> Cache::findIfKept(const Hash& key, const Box2i& region)
{
    std::lock_guard lock(mutex_);
    return findLocked(key, region);
}

std::shared_ptr<const void> Cache::findLocked(const Hash& key, const Box2i& region)
{
    const auto it = index_.find(key);
    if (it != index_.end())
        for (const Iterator& e : it->second)
            if (e->region.contains(region)) {
                ++stats_.hits;
                e->used = generation_;
                e->stamp = nextStamp();
                lru_.splice(lru_.begin(), lru_, e);
                return e->value;
            }
    return nullptr;
}

Cache::Part Cache::findOverlapping(const Hash& key, const Box2i& region)
{
    std::lock_guard lock(mutex_);
    const auto it = index_.find(key);
    if (it == index_.end()) return {};
    Iterator best = lru_.end();
    long long bestArea = 0;
    for (const Iterator& e : it->second)
        if (const long long a = intersect(e->region, region).area(); a > bestArea) bestArea = a, best = e;
    if (best == lru_.end()) return {};
    best->used = generation_;
    best->stamp = nextStamp();
    lru_.splice(lru_.begin(), lru_, best);
    return {best->value, best->region};
}

void Cache::refresh(const std::vector<Hash>& keys)
{
    std::lock_guard lock(mutex_);
    for (const Hash& key : keys) {
        const auto it = index_.find(key);
        if (it == index_.end()) continue;
        const Iterator last = *std::max_element(it->second.begin(), it->second.end(), [](const Iterator& a, const Iterator& b) { return a->stamp < b->stamp; });
        lru_.splice(lru_.begin(), lru_, last);
    }
}

void Cache::insert(const Hash& key, const Box2i& region, std::shared_ptr<const void> value, size_t bytes)
{
    std::lock_guard lock(mutex_);
    if (bytes > budget_) return;
    if (const auto it = index_.find(key); it != index_.end()) {
        std::vector<Iterator> covered;
        for (const Iterator& e : it->second)
            if (region.contains(e->region)) covered.push_back(e);
        for (const Iterator& e : covered) erase(e);
    }
    evictTo(budget_ - bytes);
    lru_.push_front({key, region, std::move(value), bytes, generation_, nextStamp()});
    index_[key].push_back(lru_.begin());
    bytes_ += bytes;
    stats_.peakBytes = std::max(stats_.peakBytes, bytes_);
}

void Cache::erase(Iterator e)
{
    bytes_ -= e->bytes;
    const auto it = index_.find(e->key);
    auto& list = it->second;
    list.erase(std::find(list.begin(), list.end(), e));
    if (list.empty()) index_.erase(it);
    lru_.erase(e);
}

void Cache::evictTo(size_t limit)
{
    while (bytes_ > limit && !lru_.empty()) {
        erase(std::prev(lru_.end()));
        ++stats_.evictions;
    }
}

uint64_t Cache::nextGeneration()
{
    std::lock_guard lock(mutex_);
    return ++generation_;
}

uint64_t Cache::generation() const
{
    std::lock_guard lock(mutex_);
    return generation_;
}

void Cache::evictIf(const std::function<bool(const Hash&, uint64_t)>& drop)
{
    std::lock_guard lock(mutex_);
    for (auto it = lru_.begin(); it != lru_.end();) {
        if (!drop(it->key, it->used)) {
            ++it;
            continue;
        }
        erase(it++);
        ++stats_.evictions;
    }
}

void Cache::clear()
{
    std::lock_guard lock(mutex_);
    lru_.clear();
    index_.clear();
    bytes_ = 0;
}

void Cache::setBudget(size_t bytes)
{
    std::lock_guard lock(mutex_);
    budget_ = bytes;
    evictTo(budget_);
}

size_t Cache::bytes() const
{
    std::lock_guard lock(mutex_);
    return bytes_;
}

size_t Cache::entries() const
{
    std::lock_guard lock(mutex_);
    return lru_.size();
}

Cache::Stats Cache::stats() const
{
    std::lock_guard lock(mutex_);
    return stats_;
}

} // namespace kage
