#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer, in the instrumented tree that
# scripts/fuzz.sh also uses (preset "sanitize" of CMakePresets.json: clang, build-fuzz/, the whole tree
# instrumented, any UBSan finding aborts, the failing test then fails): the fast label by default (CI;
# README "Sanitizers and fuzzing" for its time), LABEL=all for everything. The unit tests run the
# instrumented command line too (tests/app/bad_input_test.cpp).
#   bash scripts/test_sanitized.sh            # ctest --preset sanitize-fast
#   LABEL=all bash scripts/test_sanitized.sh  # ctest --preset sanitize
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${JOBS:-$(nproc)}"
if [ ! -f build-fuzz/CMakeCache.txt ]; then
  launcher=()
  command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake --preset sanitize "${launcher[@]}" > /dev/null
fi
# What the suite runs (the fuzz targets are scripts/fuzz.sh's).
cmake --build --preset sanitize -j"$jobs" --target agglofit agglofit_unit_tests agglofit_protocol_tests \
      agglofit_calibration_tests agglofit_test_tablets
if [ "${LABEL:-fast}" = all ]; then
  ctest --preset sanitize -j"$jobs"
else
  ctest --preset sanitize-fast -j"$jobs"
fi
