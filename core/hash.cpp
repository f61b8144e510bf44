#include "core/hash.h"

#include <OpenImageIO/hash.h>

#include <cstdio>

namespace kage {

std::string Hash::hex() const
{
    char buf[33];
    std::snprintf(buf, sizeof buf, "%016llx%016llx", (unsigned long long)hi, (unsigned long long)lo);
    return buf;
}

Hash Hasher::finish() const
{
    const auto h = OIIO::farmhash::Fingerprint128(bytes_.data(), bytes_.size());
    return {OIIO::farmhash::Uint128Low64(h), OIIO::farmhash::Uint128High64(h)};
}

} // namespace kage
