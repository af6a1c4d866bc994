#!/usr/bin/env bash
# Blind twins at bond parameters that no test or README names. For each pair E_b:sigma_c [MPa],
# `agglofit synth` makes three replicate curves on the default scenario (5,000 particles, 153 MPa,
# packing seeds from 201 on) and `agglofit fit` recovers them with its defaults (Ceres, as many tablets
# as curves: packing seeds 1-3, a budget of 20). A lab packing that loses its seat between the platens
# is replaced by the next seed (`--discard-unseated`, as a lab discards such a test; seed 201 does, at
# every pair). The speed issue's target: E_b within 20 %, sigma_c within 10 %. The table is printed
# by experiments/blind_twins_table.py.
# Usage: experiments/blind_twins.sh [EB:SIGMA_C ...]   (default: 140:9.5 330:14.5 620:6.5)
#   OUT=out/blind_twins   CACHE=out/tablets   ARGS="--threads 1" (passed to synth and fit)
# Pairs given one per process run side by side; they share the tablet cache (a tablet another
# process is preparing is waited for, then reused).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-out/blind_twins}
CACHE=${CACHE:-out/tablets}
read -r -a args <<< "${ARGS:-}"
pairs=("$@")
[ ${#pairs[@]} -gt 0 ] || pairs=(140:9.5 330:14.5 620:6.5)
bin=./build/app/agglofit
for pair in "${pairs[@]}"; do
  eb=${pair%%:*}; sc=${pair##*:}
  dir="$OUT/Eb${eb}_sc${sc}"
  $bin synth --Eb "$eb" --sigma-c "$sc" --replicates 3 --seed 201 --discard-unseated --cache "$CACHE" --out "$dir/lab" "${args[@]}"
  $bin fit --curves "$dir"/lab/replicate_*.csv --cache "$CACHE" --out "$dir/fit" "${args[@]}"
done
python3 experiments/blind_twins_table.py "$OUT"
