#!/usr/bin/env bash
# Installs what is missing, builds kage with its tests and runs every test: once optimised, then
# again built with AddressSanitizer and UndefinedBehaviorSanitizer; then the engine's tests (core,
# graph, nodes) built with ThreadSanitizer; then every libFuzzer target for a bounded time
# (FUZZ_SECONDS, 30 s here; see scripts/fuzz.sh to fuzz longer).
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
cmake --preset tsan > /dev/null
# Only what the tsan test preset runs: the engine's test executables and the race canary.
tsan_targets=$(ninja -C build/tsan -t targets all | grep -oE '^((core|graph|nodes)_[a-z0-9_]*_test|tsan_race_canary)' | sort -u)
cmake --build --preset tsan -j "$jobs" --target $tsan_targets
ctest --preset tsan -j "$jobs"

echo "== fuzzing"
FUZZ_SECONDS="${FUZZ_SECONDS:-30}" BUILD_JOBS="$jobs" scripts/fuzz.sh
