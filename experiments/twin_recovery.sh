#!/usr/bin/env bash
# Twin recovery across packings: replicate curves made at E_b = 220, sigma_c = 12 MPa on packing seeds
# 11.. (the "lab"), fitted by both fitters on tablets of other seeds (1..). Small tablets (1,000
# particles) so that it runs in minutes. Usage: experiments/twin_recovery.sh [REPLICATES] [TABLETS]
set -euo pipefail
cd "$(dirname "$0")/.."
R=${1:-4}; T=${2:-3}
bin=./build/app/agglofit
out=out/twin_recovery
sets=(--set sample.particles=1000 --set compaction.piston_speed_m_s=2e-3 --set relaxation.kinetic_energy_ratio=0.05
      --set relaxation.min_steps=500 --set diametral.platen_speed_m_s=4e-3 --set diametral.max_dLD=0.06
      --set diametral.output_every_dLD=2e-4)
$bin synth --Eb 220 --sigma-c 12 --replicates "$R" --seed 11 --out $out/lab "${sets[@]}"
seeds=$(seq -s, 1 "$T")
for m in ceres nlopt; do
  $bin fit --curves $out/lab/replicate_*.csv --method $m --tablet-seeds "$seeds" --out $out/fit_$m "${sets[@]}"
done
python3 - "$out" <<'PY'
import json, sys
for m in ("ceres", "nlopt"):
    f = json.load(open(f"{sys.argv[1]}/fit_{m}/fit.json"))
    e, s = f["E_b_MPa"], f["sigma_c_MPa"]
    print(f"{m}: E_b {e:.1f} +- {f['E_b_MPa_sigma']:.1f} MPa ({100 * (e / 220 - 1):+.1f} %), "
          f"sigma_c {s:.2f} +- {f['sigma_c_MPa_sigma']:.2f} MPa ({100 * (s / 12 - 1):+.1f} %), "
          f"{f['evaluations']} evaluations, {f['wall_seconds']:.0f} s")
PY
