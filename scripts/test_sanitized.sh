#!/usr/bin/env bash
# The unit tests (tests/CMakeLists.txt: agglofit_unit_tests, 190-odd tests of the laws, the engine, the
# readers, the measures, the classifier and the command line on bad input) under AddressSanitizer and
# UndefinedBehaviorSanitizer, in the fuzz build (build-fuzz/: clang, the whole tree instrumented, any
# UBSan finding aborts), so that CI builds the instrumented tree once for both. Run after or instead
# of scripts/fuzz.sh; CI runs both. The whole suite under ASan is scripts/test_asan.sh (its DEM tests
# take too long for CI).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${JOBS:-$(nproc)}"
if [ ! -f build-fuzz/CMakeCache.txt ]; then
  cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DAGGLOFIT_FUZZ=ON \
        -DAGGLOFIT_PYTHON=OFF -DAGGLOFIT_MPI=OFF > /dev/null
fi
cmake --build build-fuzz -j"$jobs" --target agglofit agglofit_unit_tests
# The unit tests run the instrumented command line too (tests/app/bad_input_test.cpp): its findings
# abort it, and the test that ran it fails.
# Left out: the determinism test's check that the engine's loops get the team asked for. This binary
# loads two OpenMP runtimes (clang's libomp for the tree, GNU libgomp through Debian's Ceres), and the
# test's own probe region then reads a team of 1 whatever is asked; the Release suite runs it.
ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1" \
UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" OMP_WAIT_POLICY=passive \
  build-fuzz/tests/agglofit_unit_tests --gtest_brief=1 \
  --gtest_filter='-Determinism.DieTrajectoryHashIsTheSameWithOneTwoAndThreeThreads'
