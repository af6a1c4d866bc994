#!/usr/bin/env bash
# Times the tablet protocol at the default N: the whole protocol, then the diametral stage alone from
# the relaxation checkpoint (what a calibration evaluation costs). Prints wall seconds per stage.
# Usage: bash bench/protocol_bench.sh [THREADS]   (targets: whole <= 300 s, diametral <= 60 s on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
threads=${1:-2}
out=${OUT:-/tmp/agglofit-protocol-bench}
rm -rf "$out"
stage_times() {
  python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(' '.join(f\"{x['stage']} {x['wall_seconds']:.1f} s ({x['steps']} steps);\" for x in s['stages']))" "$1"
}
t0=$(date +%s.%N)
./build/app/agglofit simulate --out "$out/full" --threads "$threads" --quiet --no-vtk >/dev/null
t1=$(date +%s.%N)
./build/app/agglofit simulate --from "$out/full/checkpoints/4_relaxation.ckpt" --out "$out/diametral" \
  --threads "$threads" --quiet --no-vtk >/dev/null
t2=$(date +%s.%N)
echo "whole protocol: $(awk "BEGIN{print $t1 - $t0}") s wall on $threads threads"
echo "  $(stage_times "$out/full/summary.json")"
echo "diametral compression from the relaxation checkpoint: $(awk "BEGIN{print $t2 - $t1}") s wall"
