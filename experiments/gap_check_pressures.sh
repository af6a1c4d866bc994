#!/usr/bin/env bash
# The withheld-effect harness across compaction pressures (README "Gap diagnosis", issue item 7):
# the default cases (six effects x two hidden strengths, four effect-free), each with 3 lab curves at
# 76, 116 and 153 MPa (experiments/gap_check_pressures.json) on the harness's 1,000-particle tablets.
# The diagnosis fits 76 and 153 MPa with one pair of bonds (3 tablets each) and scores on the held-out
# 116 MPa: where E_b and sigma_c follow an effect at one pressure, they may not follow it across three.
# Usage: [OUT=DIR] [RANKS=2] [R=3] bash experiments/gap_check_pressures.sh   (rerunning resumes)
set -euo pipefail
cd "$(dirname "$0")/.."
[ -n "${NO_BUILD:-}" ] || bash scripts/build.sh >/dev/null
out=${OUT:-out/gap_check_pressures}
ranks=${RANKS:-2}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
run=(./build/app/agglofit)
[ "$ranks" -gt 1 ] && run=(mpirun -n "$ranks" "${run[@]}")
"${run[@]}" gap-check --conditions experiments/gap_check_pressures.json --replicates "${R:-3}" \
  --out "$out" --cache "$out/tablets" --threads 1
