#!/usr/bin/env bash
# One diametral evaluation of the default tablet (the speed issue's "at most 5 s on the 2 cores"):
# from a relaxation checkpoint, REPS rounds of one run on one thread, one run on two threads, and two
# runs side by side on one thread each (how a fit runs its tablets), in turn so that all three see
# the same machine. Prints each round, then the medians; the side-by-side figure is per evaluation
# (the pair's wall time over two). Note `uptime` first: another job on the cores distorts all three.
# Usage: [REPS=3] [BIN=build/app/agglofit] [OUT=/tmp/agglofit-diametral-bench] bash bench/diametral_bench.sh [CHECKPOINT]
#        (default CHECKPOINT: the default tablet's, made once under OUT by a whole protocol run)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-./build/app/agglofit}
[ -x "$bin" ] || bash scripts/build.sh >/dev/null
reps=${REPS:-3}
out=${OUT:-/tmp/agglofit-diametral-bench}
ckpt=${1:-$out/tablet/checkpoints/4_relaxation.ckpt}
if [ ! -f "$ckpt" ]; then
  echo "making the default tablet once (whole protocol, about 2 min on 2 cores)" >&2
  "$bin" simulate --out "$out/tablet" --quiet --no-vtk >/dev/null
fi
wall() {  # command...: prints its wall seconds
  local t0 t1
  t0=$(date +%s.%N); "$@"; t1=$(date +%s.%N)
  awk "BEGIN{printf \"%.2f\n\", $t1 - $t0}"
}
run() { "$bin" simulate --from "$ckpt" --out "$out/run_$1" --threads "$2" --quiet --no-vtk >/dev/null; }
pair() { run a 1 & run b 1 & wait; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
echo "uptime: $(uptime)"
one=(); two=(); side=()
for r in $(seq "$reps"); do
  one+=("$(wall run 1 1)"); two+=("$(wall run 2 2)")
  p=$(wall pair); side+=("$(awk "BEGIN{printf \"%.2f\n\", $p / 2}")")
  echo "round $r: one thread ${one[-1]} s, two threads ${two[-1]} s, two side by side $p s (${side[-1]} s per evaluation)"
done
echo "median: one thread $(printf '%s\n' "${one[@]}" | median) s, two threads $(printf '%s\n' "${two[@]}" | median) s," \
  "one per core $(printf '%s\n' "${side[@]}" | median) s per evaluation (target: 5 s)"
