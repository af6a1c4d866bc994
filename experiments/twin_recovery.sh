#!/usr/bin/env bash
# Twin recovery on small tablets (1,000 particles; the default 153 MPa protocol with the piston and
# platens at 4e-3 m/s, as in tests/calibration/fit_test.cpp). Curves made at E_b = 220, sigma_c = 12 MPa
# are fitted back by both fitters:
#   same:  one curve of packing seed 1, fitted on the tablet of seed 1;
#   other: REPLICATES curves of packing seeds 17.. (the "lab"), fitted on TABLETS tablets of seeds 1..
#          (a seed whose compaction fails is replaced by the next one, on both sides)
# Usage: experiments/twin_recovery.sh [REPLICATES] [TABLETS]   (default 16 16, as the test suite)
set -euo pipefail
cd "$(dirname "$0")/.."
R=${1:-16}; T=${2:-16}
bin=./build/app/agglofit
out=out/twin_recovery
sets=(--set sample.particles=1000 --set compaction.piston_speed_m_s=4e-3 --set relaxation.kinetic_energy_ratio=0.05
      --set relaxation.min_steps=500 --set diametral.platen_speed_m_s=4e-3 --set diametral.max_dLD=0.06
      --set diametral.output_every_dLD=2e-4)
$bin synth --Eb 220 --sigma-c 12 --replicates 1 --seed 1 --out $out/same_lab "${sets[@]}"
$bin synth --Eb 220 --sigma-c 12 --replicates "$R" --seed 17 --out $out/other_lab "${sets[@]}"
for m in ceres nlopt; do
  $bin fit --curves $out/same_lab/replicate_1.csv --method $m --tablet-seeds 1 --out $out/same_$m "${sets[@]}"
  $bin fit --curves $out/other_lab/replicate_*.csv --method $m --tablets "$T" \
    --out $out/other_$m "${sets[@]}"
done
python3 - "$out" <<'PY'
import json, sys
for case in ("same", "other"):
    for m in ("ceres", "nlopt"):
        f = json.load(open(f"{sys.argv[1]}/{case}_{m}/fit.json"))
        e, s = f["E_b_MPa"], f["sigma_c_MPa"]
        print(f"{case:5s} {m:5s}: E_b {e:6.1f} +- {f['E_b_MPa_sigma']:5.1f} MPa ({100 * (e / 220 - 1):+5.1f} %), "
              f"sigma_c {s:5.2f} +- {f['sigma_c_MPa_sigma']:4.2f} MPa ({100 * (s / 12 - 1):+5.1f} %), "
              f"{f['evaluations']} evaluations, {f['simulations']} DEM runs, {f['wall_seconds']:.0f} s")
PY
