#!/usr/bin/env bash
# Builds agglofit and runs the main job: the five-stage tablet protocol on the default scenario (plain
# potato starch compacted at 153 MPa, E_b = 220 MPa, sigma_c = tau_c = 12 MPa). Outputs: out/simulate/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/app/agglofit simulate --out out/simulate "$@"
