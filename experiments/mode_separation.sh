#!/usr/bin/env bash
# Can the breakage-mode rule tell the paper's brittle exemplar (E_b 400 / sigma_c 18 MPa) from its
# semi-brittle one (200 / 7.5 MPa) on the default compacts, and what do the six variants' parameters
# give over three packings? The exemplars on training packings (seeds 4-11), the variants at the
# middle of the paper's ranges on packings 1-3 (the table's seed and two more), each classified;
# experiments/mode_separation.py prints the features' separation and the sets' P(brittle | failed)
# under the shipped rule and under the rule re-centred on the training packings.
# Usage: [OUT=out/mode_separation] [BIN=build/app/agglofit] experiments/mode_separation.sh [synth options...]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-./build/app/agglofit}
out=${OUT:-out/mode_separation}
run() {  # NAME EB SIGMA_C FIRST_SEED COUNT [synth options]
  local name=$1 eb=$2 sc=$3 seed=$4 count=$5; shift 5
  $bin synth --Eb "$eb" --sigma-c "$sc" --replicates "$count" --seed "$seed" --out "$out/$name" "$@"
  $bin classify "$out/$name"/replicate_*.csv --json > "$out/$name/classification.json"
}
run train_brittle 400 18 4 8 "$@"
run train_semi_brittle 200 7.5 4 8 "$@"
run PS 250 11 1 3 "$@"
run PS_steamed 250 7.5 1 3 "$@"
run sugar_or_gluten 500 8 1 3 "$@"
run sugar_steamed 400 18 1 3 "$@"
run gluten_steamed 25 8 1 3 "$@"
python3 experiments/mode_separation.py "$out/train_brittle" "$out/train_semi_brittle" \
  "PS (semi-brittle)=$out/PS" "PS steamed (semi-brittle)=$out/PS_steamed" \
  "sugar, gluten (semi-brittle)=$out/sugar_or_gluten" "sugar steamed (brittle)=$out/sugar_steamed" \
  "gluten steamed (ductile)=$out/gluten_steamed"
