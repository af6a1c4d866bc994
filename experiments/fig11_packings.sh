#!/usr/bin/env bash
# The three Fig. 11 bond parameter sets (brittle E_b 400 / sigma_c 18, semi-brittle 200 / 7.5, ductile
# 25 / 10 MPa) on several packings of the default scenario (5,000 particles, 153 MPa), each curve
# classified, and each set over its packings: does the breakage-mode rule give the paper's label, with
# what margin?
# Usage: [OUT=DIR] [SETS="brittle semi_brittle ductile"] [BIN=build/app/agglofit] experiments/fig11_packings.sh [PACKINGS] [synth options...]
#        (default 3 packings into out/fig11_packings; e.g. --set sample.particles=10000 for larger tablets)
set -euo pipefail
cd "$(dirname "$0")/.."
K=${1:-3}; shift || true
bin=${BIN:-./build/app/agglofit}
out=${OUT:-out/fig11_packings}
declare -A Eb=([brittle]=400 [semi_brittle]=200 [ductile]=25) sc=([brittle]=18 [semi_brittle]=7.5 [ductile]=10)
for set in ${SETS:-brittle semi_brittle ductile}; do
  $bin synth --Eb "${Eb[$set]}" --sigma-c "${sc[$set]}" --replicates "$K" --seed 1 --out "$out/$set" "$@"
  # each packing's curve, and the set over its packings (the mean of their probabilities)
  $bin classify "$out/$set"/replicate_*.csv --json > "$out/$set/classification.json"
done
python3 - "$out" <<'PY'
import glob, json, re, sys
print(f"{'set':13s} {'seed':>4s} {'mode':13s} {'P(b)':>5s} {'P(s)':>5s} {'P(d)':>5s} {'drop':>5s} {'fall':>5s} "
      f"{'round':>5s} {'KEjump':>6s} {'plateau':>7s}")
for label in ("brittle", "semi_brittle", "ductile"):
    for path in glob.glob(f"{sys.argv[1]}/{label}/classification.json"):
        j = json.load(open(path))
        for c in j["curves"]:
            x, p = c["features"], c["probability"]
            seed = re.search(r"packing seed (\d+)", open(c["source"]).read()).group(1)
            g = lambda k: x[k] if x.get(k) is not None else float("nan")
            print(f"{label:13s} {seed:>4s} {c['mode']:13s} {p['brittle']:5.2f} {p['semi_brittle']:5.2f} "
                  f"{p['ductile']:5.2f} {g('steepest_drop'):5.2f} {g('fall_rate'):5.2f} {g('peak_roundness'):5.2f} "
                  f"{g('kinetic_energy_jump'):6.2f} {g('plateau_length'):7.4f}")
        m, p = j["combined"]["mode"], j["combined"]["probability"]
        print(f"{label:13s} {'all':>4s} {m:13s} {p['brittle']:5.2f} {p['semi_brittle']:5.2f} {p['ductile']:5.2f}")
PY
