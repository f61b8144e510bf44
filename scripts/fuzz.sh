#!/usr/bin/env bash
# Builds kage's libFuzzer targets (tests/fuzz) with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer in build/fuzz, and runs each for a bounded time from its seed corpus
# (tests/fuzz/corpus/<target>/). Fails on any crash, leak, hang (an input taking over 10 s), out of
# memory (over 2 GiB) or sanitizer report; the input that did it is kept as
# build/fuzz/artifacts/<target>-crash-... to reproduce with build/fuzz/tests/fuzz/fuzz_<target> FILE.
#
#   scripts/fuzz.sh                      # every target, FUZZ_SECONDS (default 60) each
#   FUZZ_SECONDS=3600 scripts/fuzz.sh graph read_image   # longer, chosen targets
#   FUZZ_JOBS=2 scripts/fuzz.sh          # that many fuzzing processes a target
#
# New inputs that reach new code go to build/fuzz/corpus/<target>/ (not the repository) and are
# reused by the next run; the executions each target ran are in build/fuzz/stats.txt.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh

seconds=${FUZZ_SECONDS:-60}
jobs=${FUZZ_JOBS:-1}
build=build/fuzz
all_targets=(graph graph_shape groups set frames keys read_image)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")

echo "== fuzz build (clang, ASan + UBSan, libFuzzer) in $build"
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DKAGE_BUILD_TESTS=OFF -DKAGE_FUZZ=ON > /dev/null
cmake --build "$build" -j "${BUILD_JOBS:-2}" --target $(printf 'fuzz_%s ' "${targets[@]}")

mkdir -p "$build/artifacts"
: > "$build/stats.txt"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:allocator_may_return_null=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
failed=()
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  log="$build/fuzz_$t.log"
  echo "== fuzz_$t for ${seconds} s"
  # The working corpus first (new inputs are added to it), then the seeds in the repository.
  parallel=()
  [ "$jobs" -le 1 ] || parallel=(-jobs="$jobs" -workers="$jobs")
  if "$build/tests/fuzz/fuzz_$t" "$corpus" "tests/fuzz/corpus/$t" \
      -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
      "${parallel[@]}" -print_final_stats=1 \
      -artifact_prefix="$build/artifacts/$t-" > "$log" 2>&1; then
    status=ok
  else
    status=FAILED
    failed+=("$t")
  fi
  # With -jobs each worker logs to fuzz-N.log in the current folder: count those instead.
  shopt -s nullglob
  workers=(fuzz-*.log)
  shopt -u nullglob
  if [ ${#workers[@]} -gt 0 ]; then
    cat "${workers[@]}" > "$log.workers"
    rm -f "${workers[@]}"
    counted="$log.workers"
  else
    counted="$log"
  fi
  runs=$( (grep -h "stat::number_of_executed_units" "$counted" || true) | awk '{s += $2} END {print s + 0}')
  echo "fuzz_$t: $status, $runs executions in ${seconds} s" | tee -a "$build/stats.txt"
  if [ "$status" != ok ]; then
    grep -h -E 'ERROR|SUMMARY|runtime error|Test unit written|what\(\)|a saved graph|not stable|leaves|refuses|changed' "$log" ${workers:+"$log.workers"} | head -20 || true
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzzing found a problem in: ${failed[*]} (logs in $build/fuzz_<target>.log, inputs in $build/artifacts/)"
  exit 1
fi
echo "fuzzing: no crash, leak, hang or sanitizer report"
