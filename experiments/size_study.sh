#!/usr/bin/env bash
# What the tablet size costs: the default scenario (PS, 153 MPa, E_b 220, sigma_c 12 MPa) at several
# particle counts on K packing seeds (1..K), through `agglofit synth` (its synth.json holds each tablet's
# summary): in-die porosity (sum of spheres and occupied volume), BCN of the whole tablet and of its
# interior, r_b, sigma_f, and the seating checks (top/bottom platen force difference before the peak,
# largest fall of sigma_1 before the peak). Tablets are cached in out/tablets and reused, e.g. by
# fig11_packings.sh at the same N.
# Usage: [OUT=DIR] [K=3] [THREADS=n] bash experiments/size_study.sh [N...]   (default N: 2000 5000 10000)
set -euo pipefail
cd "$(dirname "$0")/.."
[ -n "${NO_BUILD:-}" ] || bash scripts/build.sh >/dev/null
out=${OUT:-out/size_study}
sizes=("$@")
[ ${#sizes[@]} -eq 0 ] && sizes=(2000 5000 10000)
for n in "${sizes[@]}"; do
  [ -f "$out/N$n/synth.json" ] && [ "$(grep -c packing_seed "$out/N$n/synth.json")" -ge "${K:-3}" ] && continue
  ./build/app/agglofit synth --Eb 220 --sigma-c 12 --replicates "${K:-3}" --seed 1 --set sample.particles="$n" \
    ${THREADS:+--threads "$THREADS"} --out "$out/N$n"
done
python3 experiments/size_study_table.py "$out" "${sizes[@]}"
