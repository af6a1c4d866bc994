#!/usr/bin/env bash
# Builds agglofit and its test suite with AddressSanitizer and UndefinedBehaviorSanitizer (the `asan`
# preset of CMakePresets.json: gcc, -O1 -g, asserts on, any UBSan finding aborts) into build-asan/ and
# runs the suite under them: the fast label by default (not in CI: with its own build it does not fit in
# CI's time beside the fuzz run, README); LABEL=all runs everything.
#   bash scripts/test_asan.sh            # the fast label
#   LABEL=all bash scripts/test_asan.sh  # the whole suite
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake --preset asan "${launcher[@]}" > /dev/null
cmake --build --preset asan -j"$(nproc)"
if [ "${LABEL:-fast}" = all ]; then
  ctest --preset asan -j"$(nproc)"
else
  ctest --preset asan-fast -j"$(nproc)"
fi
