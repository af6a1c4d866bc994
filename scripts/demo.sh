#!/usr/bin/env bash
# Builds agglofit and runs the main job on the embedded defaults; outputs go to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/app/agglofit demo --out out/demo "$@"
