#!/usr/bin/env bash
# Does an effect of the library (README "Effects") make the semi-brittle variants fail gradually while
# the brittle one stays brittle? The variants at the middle of the paper's ranges (the table's forward
# points; gluten shares sugar's parameters, and the ductile "gluten, steamed" is left out) and the
# semi-brittle exemplar, on packings 1-3 of the default tablet, with each effect setting below;
# each set classified with the shipped rule. experiments/mode_effects.py prints the table.
# Usage: [OUT=out/mode_effects] [BIN=build/app/agglofit] experiments/mode_effects.sh [synth options...]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-./build/app/agglofit}
out=${OUT:-out/mode_effects}
# name and its scenario overrides (none: the paper's model)
settings=(
  "none|"
  "bond_softening_3|effects.bond_softening.softening_ratio=3"
  "bond_softening_10|effects.bond_softening.softening_ratio=10"
  "contact_adhesion_1|effects.contact_adhesion.kc_factor=1"
  "contact_adhesion_4|effects.contact_adhesion.kc_factor=4"
)
variants=("PS|250|11" "PS_steamed|250|7.5" "sugar_or_gluten|500|8" "sugar_steamed|400|18" "semi_exemplar|200|7.5")
for s in "${settings[@]}"; do
  name=${s%%|*}; set_arg=${s#*|}
  extra=(); [ -n "$set_arg" ] && extra=(--set "$set_arg")
  for v in "${variants[@]}"; do
    IFS='|' read -r label eb sc <<< "$v"
    dir="$out/$name/$label"
    if [ ! -f "$dir/classification.json" ]; then
      $bin synth --Eb "$eb" --sigma-c "$sc" --replicates 3 --seed 1 --out "$dir" "${extra[@]}" "$@"
      $bin classify "$dir"/replicate_*.csv --json > "$dir/classification.json"
    fi
  done
done
python3 experiments/mode_effects.py "$out"
