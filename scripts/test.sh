#!/usr/bin/env bash
# Installs what is missing, builds kage with its tests and runs every test: once optimised, then
# again built with AddressSanitizer and UndefinedBehaviorSanitizer; then every libFuzzer target for
# a bounded time (FUZZ_SECONDS, 30 s here; see scripts/fuzz.sh to fuzz longer).
# The ThreadSanitizer preset (cmake --preset tsan) is not run here yet: Debian's oneTBB and
# OpenImageIO are not built with TSan, so it reports their internal synchronisation as races
# until suppressions for them are written and checked.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh

jobs=$(nproc)
echo "== optimised build"
cmake --preset release -DKAGE_BUILD_TESTS=ON > /dev/null
cmake --build --preset release -j "$jobs"
ctest --preset release -j "$jobs"

echo "== AddressSanitizer + UndefinedBehaviorSanitizer build"
cmake --preset asan > /dev/null
cmake --build --preset asan -j "$jobs"
ctest --preset asan -j "$jobs"

echo "== fuzzing"
FUZZ_SECONDS="${FUZZ_SECONDS:-30}" BUILD_JOBS="$jobs" scripts/fuzz.sh
