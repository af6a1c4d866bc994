#!/usr/bin/env bash
# Validation of the tablet protocol against the paper (issue: protocol): runs `agglofit simulate` at
# the default N for
#   - the Fig. 14 compaction pressures (in-die porosity, BCN, rb; the Eq. 14-15 exponents),
#   - the three Fig. 11 bond parameter sets on the 153 MPa tablet (curve shapes, sigma_x profile),
#   - platen speeds 1e-4 and 1e-3 m/s (sigma_f within about 5 %, Sec. 4.1.1),
# and writes out/validation/validation.md and .json. Usage: bash experiments/protocol_validation.sh
# [PRESSURES_MPA...]   (needs python3 for the table; finished runs are reused)
set -euo pipefail
cd "$(dirname "$0")/.."
[ -n "${NO_BUILD:-}" ] || bash scripts/build.sh >/dev/null
bin=./build/app/agglofit
out=out/validation
mkdir -p "$out"
pressures=("$@")
[ ${#pressures[@]} -eq 0 ] && pressures=(1 21 38 76 114 153)
for p in "${pressures[@]}"; do
  [ -f "$out/p$p/summary.json" ] || [ -f "$out/p$p/failed.txt" ] && continue
  echo "== sigma_z = $p MPa" >&2
  # Only the bond formation is needed here: the diametral stage stops early and skips the seating (a
  # 1 MPa compact cannot carry the 5 kPa preload), except at 153 MPa,
  # which is the default scenario and the base of the runs below.
  cut=(--set diametral.max_dLD=0.01 --set diametral.seating_sigma1_Pa=0)
  [ "$p" = 153 ] && cut=()
  $bin simulate --out "$out/p$p" --quiet --no-vtk --set compaction.sigma_z_Pa="${p}e6" "${cut[@]}" >/dev/null \
    2>"$out/p$p.log" || cp "$out/p$p.log" "$out/p$p/failed.txt"
done
base="$out/p153"
[ -f "$base/summary.json" ] || $bin simulate --out "$base" --quiet >/dev/null
ckpt="$base/checkpoints/4_relaxation.ckpt"
run_from() {  # name, then --set arguments
  local name=$1; shift
  [ -f "$out/$name/summary.json" ] || $bin simulate --from "$ckpt" --out "$out/$name" --quiet --no-vtk "$@" >/dev/null
}
run_from brittle --set engine.bond.E_b_Pa=400e6 --set engine.bond.sigma_c_Pa=18e6 --set engine.bond.tau_c_Pa=18e6
run_from semi_brittle --set engine.bond.E_b_Pa=200e6 --set engine.bond.sigma_c_Pa=7.5e6 --set engine.bond.tau_c_Pa=7.5e6
run_from ductile --set engine.bond.E_b_Pa=25e6 --set engine.bond.sigma_c_Pa=10e6 --set engine.bond.tau_c_Pa=10e6
run_from v1e-3 --set engine.bond.E_b_Pa=200e6 --set engine.bond.sigma_c_Pa=10e6 --set engine.bond.tau_c_Pa=10e6
run_from v1e-4 --set engine.bond.E_b_Pa=200e6 --set engine.bond.sigma_c_Pa=10e6 --set engine.bond.tau_c_Pa=10e6 \
  --set diametral.platen_speed_m_s=1e-4
python3 experiments/protocol_validation_table.py "$out" "${pressures[@]}"
