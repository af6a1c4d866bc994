#!/usr/bin/env bash
# The paper's own gap as a worked case of `agglofit gap` (README "The paper's pressure gap"; issue
# item: Sec. 4.2.2, Fig. 13, data/paper_facts.json "pressure_fit"). The paper's DEM fits the lab curves
# of PS over 76-153 MPa with constant bonds (E_b 220, sigma_c 12 MPa) but at 38 MPa needs sigma_c 3.6:
# with constant bonds its sigma_f rises faster than linearly with sigma_z where the lab's is linear.
# The lab curves themselves are not published, so the targets are built from what the paper reports:
# at each compaction pressure, R curves made by `agglofit synth` at the bonds the paper fitted there
# (38 MPa: 220 / 3.6 MPa; 76, 116, 153 MPa: 220 / 12 MPa), on packings 101.. that the diagnosis does
# not use; a tablet that slid or rolled between the platens is replaced, as a lab discards it.
# `agglofit gap` then fits one pair of constant bonds to 38, 76 and 153 MPa, holds out 116 MPa, and
# says which effect of the library, if any, explains what the constant bonds miss.
# Tablets: experiments/pressure_gap.json (the gap-check harness's 1,000-particle tablets).
# Usage: [OUT=DIR] [R=4] [THREADS=n] bash experiments/pressure_gap.sh   (finished steps are reused)
set -euo pipefail
cd "$(dirname "$0")/.."
[ -n "${NO_BUILD:-}" ] || bash scripts/build.sh >/dev/null
bin=./build/app/agglofit
out=${OUT:-out/pressure_gap}
R=${R:-4}
scenario=experiments/pressure_gap.json
threads=(${THREADS:+--threads "$THREADS"})
mkdir -p "$out"
pressures=(38 76 116 153)
declare -A sigma_c=([38]=3.6 [76]=12 [116]=12 [153]=12)
for p in "${pressures[@]}"; do
  [ -f "$out/lab/${p}MPa/complete.json" ] && continue
  $bin synth --config "$scenario" --Eb 220 --sigma-c "${sigma_c[$p]}" --replicates "$R" --seed 101 --discard-unseated \
    --set compaction.sigma_z_Pa="${p}e6" --cache "$out/tablets" --out "$out/lab/${p}MPa" "${threads[@]}"
done
python3 - "$out" "$R" "${pressures[@]}" <<'PY'
import json, sys
out, R, pressures = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
conditions = [{"name": f"{p}MPa", "set": {"compaction.sigma_z_Pa": float(p) * 1e6},
               "curves": [f"lab/{p}MPa/replicate_{k}.csv" for k in range(1, R + 1)]} for p in pressures]
json.dump({"conditions": conditions, "held_out": "116MPa"}, open(f"{out}/conditions.json", "w"), indent=1)
PY
curves=()
for p in "${pressures[@]}"; do for k in $(seq 1 "$R"); do curves+=("$out/lab/${p}MPa/replicate_$k.csv"); done; done
$bin gap "$scenario" --curves "${curves[@]}" --conditions "$out/conditions.json" --out "$out/gap" \
  --cache "$out/tablets" --tablet-seeds $(seq 1 "$R") "${threads[@]}"
python3 experiments/pressure_gap_table.py "$out" | tee "$out/pressure_gap.md"
