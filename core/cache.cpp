#include "core/cache.h"

#include <algorithm>

namespace kage {

std::shared_ptr<const void> Cache::find(const Hash& key)
{
    std::lock_guard lock(mutex_);
    auto it = index_.find(key);
    if (it == index_.end()) {
        ++stats_.misses;
        return nullptr;
    }
    ++stats_.hits;
    it->second->used = generation_;
    lru_.splice(lru_.begin(), lru_, it->second);
    return it->second->value;
}

void Cache::insert(const Hash& key, std::shared_ptr<const void> value, size_t bytes)
{
    std::lock_guard lock(mutex_);
    if (bytes > budget_) return;
    if (auto it = index_.find(key); it != index_.end()) {
        bytes_ -= it->second->bytes;
        lru_.erase(it->second);
        index_.erase(it);
    }
    evictTo(budget_ - bytes);
    lru_.push_front({key, std::move(value), bytes, generation_});
    index_[key] = lru_.begin();
    bytes_ += bytes;
    stats_.peakBytes = std::max(stats_.peakBytes, bytes_);
}

void Cache::evictTo(size_t limit)
{
    while (bytes_ > limit && !lru_.empty()) {
        bytes_ -= lru_.back().bytes;
        index_.erase(lru_.back().key);
        lru_.pop_back();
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
        bytes_ -= it->bytes;
        index_.erase(it->key);
        it = lru_.erase(it);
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
