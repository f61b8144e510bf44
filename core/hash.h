#pragma once
// Public (SDK), installed as <kage/core/hash.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// Content hashes for cache keys. A Hasher accumulates the bytes of everything a result depends on
// and finishes them into a 128-bit fingerprint (OpenImageIO's farmhash), so that two results
// computed from the same inputs and parameters share one key wherever and whenever they occur.
#include <cstdint>
#include <string>
#include <string_view>

namespace kage {

struct Hash {
    uint64_t lo = 0, hi = 0;
    bool operator==(const Hash&) const = default;
    auto operator<=>(const Hash&) const = default;
    std::string hex() const;
};

struct HashHasher {
    size_t operator()(const Hash& h) const { return size_t(h.lo ^ (h.hi * 0x9e3779b97f4a7c15ull)); }
};

class Hasher {
public:
    Hasher& append(std::string_view s)
    {
        append(uint64_t(s.size()));
        bytes_.append(s);
        return *this;
    }
    Hasher& append(const char* s) { return append(std::string_view(s)); }
    Hasher& append(const std::string& s) { return append(std::string_view(s)); }
    Hasher& append(double v) { return raw(&v, sizeof v); }
    Hasher& append(int64_t v) { return raw(&v, sizeof v); }
    Hasher& append(uint64_t v) { return raw(&v, sizeof v); }
    Hasher& append(int v) { return append(int64_t(v)); }
    Hasher& append(bool v) { return append(int64_t(v ? 1 : 0)); }
    Hasher& append(const Hash& h) { return append(h.lo).append(h.hi); }

    Hash finish() const;

private:
    Hasher& raw(const void* p, size_t n)
    {
        bytes_.append(static_cast<const char*>(p), n);
        return *this;
    }
    std::string bytes_;
};

} // namespace kage
