#!/usr/bin/env bash
# Installs what is missing, builds kage with its tests and runs every test: once optimised, then
# again built with AddressSanitizer and UndefinedBehaviorSanitizer; then the engine's tests under
# ThreadSanitizer, and every libFuzzer target for a bounded time (FUZZ_SECONDS, 30 s here; see
# scripts/fuzz.sh to fuzz longer).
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

echo "== ThreadSanitizer build (the engine's tests)"
cmake --preset tsan -DKAGE_BUILD_TESTS=ON > /dev/null
cmake --build --preset tsan -j "$jobs"
ctest --preset tsan -j "$jobs"

echo "== fuzzing"
FUZZ_SECONDS="${FUZZ_SECONDS:-30}" BUILD_JOBS="$jobs" scripts/fuzz.sh
