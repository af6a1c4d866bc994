#!/usr/bin/env bash
# The six-variant table on tablets of 10,000 particles, three packings (seeds 1-3), classified with
# a rule whose brittleness thresholds are set on the paper's exemplars at that size: the brittle
# (E_b 400 / sigma_c 18 MPa) and semi-brittle (200 / 7.5 MPa) Fig. 11 sets on eight other packings
# (seeds 4-11), made by experiments/mode_separation.sh. The rule is written to RULE (shipped as
# data/rules/N10000.json); the table to OUT.
# Usage: [OUT=out/table_N10000] [EXEMPLARS=out/mode_separation_N10000] [RULE=data/rules/N10000.json]
#        [BIN=build/app/agglofit] [RANKS=2] experiments/table_N10000.sh
#   RANKS > 1 runs the table's points one per rank and thread (mpirun), the faster use of the cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-./build/app/agglofit}
out=${OUT:-out/table_N10000}
exemplars=${EXEMPLARS:-out/mode_separation_N10000}
rule=${RULE:-data/rules/N10000.json}
ranks=${RANKS:-2}
if [ ! -f "$exemplars/train_semi_brittle/replicate_8.csv" ]; then
  OUT="$exemplars" BIN="$bin" bash experiments/mode_separation.sh --set sample.particles=10000
fi
mkdir -p "$(dirname "$rule")"
$bin train-rule --brittle "$exemplars"/train_brittle/replicate_*.csv \
  --semi-brittle "$exemplars"/train_semi_brittle/replicate_*.csv --out "$rule"
config=$(mktemp --suffix .json)
trap 'rm -f "$config"' EXIT
cat > "$config" <<JSON
{"facts": "data/paper_facts.json", "tablet_seeds": [1, 2, 3], "rule": "$rule",
 "grid": {"E_b_MPa": [25, 50, 100, 200, 400, 800], "sigma_c_MPa": [5, 7.5, 11.25, 16.9, 25.3, 38]}}
JSON
if [ "$ranks" -gt 1 ]; then
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n "$ranks" --oversubscribe \
    "$bin" table "$config" --set sample.particles=10000 --out "$out" --threads 1
else
  $bin table "$config" --set sample.particles=10000 --out "$out"
fi
