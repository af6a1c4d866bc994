#!/usr/bin/env bash
# Builds agglofit and runs the whole test suite (GoogleTest through CTest): the tests labelled `fast`
# and `slow`, and the setup tests that prepare their shared tablets once (tests/CMakeLists.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd build && ctest --output-on-failure -j"$(nproc)"
