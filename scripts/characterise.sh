#!/usr/bin/env bash
# Builds agglofit and runs the main job: the calibration chain on the embedded default data. It fits
# E_b and sigma_c (Ceres) to the shipped synthetic twin curves of plain potato starch
# (data/twins/ps_153MPa/, made by agglofit at E_b = 220, sigma_c = 12 MPa: simulations, not
# measurements), classifies the breakage mode, places the material on the paper's mode map and prints
# its table row. Outputs: out/characterise/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/app/agglofit characterise data/twins/ps_153MPa/replicate_*.csv --name "PS (synthetic twins)" \
  --out out/characterise "$@"
