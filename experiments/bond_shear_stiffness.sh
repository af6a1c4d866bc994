#!/usr/bin/env bash
# The bonds' shear stiffness kt_b / kn_b, which the paper does not give (SPEC.md: 1/(2(1+nu)) = 0.4 at
# nu = 0.25), against what the paper reports that depends on it:
#  - Sec. 4.1.2: the mean bond shear force at the peak is 0.35 (ductile) to 0.47 (brittle) of the mean
#    bond tension, at tau_c = sigma_c;
#  - Fig. 5 (E_b 200, sigma_c 10 MPa): sigma_f rises with tau_c / sigma_c up to "slightly higher than 1";
#  - the six variants' sigma_f and modes at their published E_b and sigma_c (Sec. 4.1.6).
# The default scenario (5,000 particles, 153 MPa); the variants on packing seeds 1..K through
# `agglofit synth` (tablets cached in out/tablets), Fig. 5 and the Fig. 11 sets on seed 1.
# Usage: [OUT=DIR] [K=3] [THREADS=n] [RATIOS="0.2 0.4 1.0"] bash experiments/bond_shear_stiffness.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ -n "${NO_BUILD:-}" ] || bash scripts/build.sh >/dev/null
out=${OUT:-out/bond_shear_stiffness}
K=${K:-3}
ratios=(${RATIOS:-0.2 0.4 1.0})
agglofit=./build/app/agglofit
threads=${THREADS:+--threads "$THREADS"}
mkdir -p "$out"
shear() { echo --set engine.bond.poisson_ratio=null --set engine.bond.shear_ratio="$1"; }

# The six variants (sugar and gluten share E_b 500, sigma_c 8 MPa), at the middle of the paper's range.
variants=("ps 250 11" "steamed 250 7.5" "sugar_gluten 500 8" "sugar_steamed 400 18" "gluten_steamed 25 8")
for r in "${ratios[@]}"; do
  mkdir -p "$out/kt_$r"
  for v in "${variants[@]}"; do
    read -r name eb sc <<< "$v"
    dir="$out/kt_$r/$name"
    [ -f "$dir/synth.json" ] && [ "$(grep -c packing_seed "$dir/synth.json")" -ge "$K" ] && continue
    $agglofit synth --Eb "$eb" --sigma-c "$sc" --replicates "$K" --seed 1 $(shear "$r") $threads --out "$dir" > "$dir.log" 2>&1 ||
      { echo "synth failed: $dir.log" >&2; exit 1; }
  done
done

# Fig. 5 and the Fig. 11 sets on packing seed 1, from its relaxed tablet.
tablet="$out/tablet_seed1"
[ -f "$tablet/checkpoints/4_relaxation.ckpt" ] || $agglofit simulate --out "$tablet" --no-vtk $threads > "$tablet.log" 2>&1
from="$tablet/checkpoints/4_relaxation.ckpt"
run() {  # DIR, then --set overrides
  local dir=$1; shift
  [ -f "$dir/summary.json" ] && return
  $agglofit simulate --from "$from" --out "$dir" --no-vtk $threads "$@" > "$dir.log" 2>&1 || { echo "failed: $dir.log" >&2; exit 1; }
}
for r in "${ratios[@]}"; do
  for q in 0.5 0.75 1.0 1.5 2.0; do
    run "$out/kt_$r/fig5_tau_over_sigma_$q" $(shear "$r") --set engine.bond.E_b_Pa=200e6 \
      --set engine.bond.sigma_c_Pa=10e6 --set engine.bond.tau_c_Pa="$(python3 -c "print($q * 10e6)")"
  done
  run "$out/kt_$r/fig11_brittle" $(shear "$r") --set engine.bond.E_b_Pa=400e6 --set engine.bond.sigma_c_Pa=18e6 --set engine.bond.tau_c_Pa=18e6
  run "$out/kt_$r/fig11_ductile" $(shear "$r") --set engine.bond.E_b_Pa=25e6 --set engine.bond.sigma_c_Pa=10e6 --set engine.bond.tau_c_Pa=10e6
done
python3 experiments/bond_shear_stiffness_table.py "$out" data/paper_facts.json "${ratios[@]}"
