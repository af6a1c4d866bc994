#!/usr/bin/env bash
# Builds agglofit and runs the fast subset of the test suite (label `fast`, a few minutes): what to run
# after every change. scripts/test.sh runs everything (CI).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd build && ctest --output-on-failure -j"$(nproc)" -L fast
