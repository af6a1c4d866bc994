#!/usr/bin/env bash
# Fuzzes the readers of outside input (fuzz/: curve CSV, scenario JSON, checkpoint) with libFuzzer,
# ASan and UBSan: builds them with clang in build-fuzz/ (preset "sanitize" of CMakePresets.json, the
# tree scripts/test_sanitized.sh runs the suite in) and runs each for SECONDS (default 60) from
# its seed corpus fuzz/corpus/<target>/, one after the other. New inputs that reach new code go to
# build-fuzz/corpus/<target>/ (kept between runs), a crashing input to build-fuzz/crashes/<target>/.
# Exits non-zero on the first target that crashes, leaks, hangs (10 s on one input) or runs out of
# memory (2 GB).
#   bash scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
jobs="${JOBS:-1}"
if [ ! -f build-fuzz/CMakeCache.txt ]; then
  launcher=()
  command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake --preset sanitize "${launcher[@]}" > /dev/null
fi
targets=(curve_reader scenario_reader checkpoint_reader)
nice -n 19 cmake --build build-fuzz -j"$jobs" --target "${targets[@]/#/fuzz_}"
# The checkpoint seeds are payloads of a real run's checkpoints (fuzz/make_checkpoint_seeds.cpp).
if ! ls fuzz/corpus/checkpoint_reader/*_30 > /dev/null 2>&1; then
  nice -n 19 cmake --build build-fuzz -j"$jobs" --target make_checkpoint_seeds
  OMP_NUM_THREADS=1 build-fuzz/fuzz/make_checkpoint_seeds fuzz/corpus/checkpoint_reader
fi
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus/$t" "build-fuzz/crashes/$t"
  echo "== fuzz_$t: ${seconds} s"
  # The readers' own leak-free exits are checked; OpenMP's runtime keeps its threads to the end.
  ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    nice -n 19 "build-fuzz/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="build-fuzz/crashes/$t/" \
    "build-fuzz/corpus/$t" "fuzz/corpus/$t"
done
