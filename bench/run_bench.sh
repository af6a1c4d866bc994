#!/usr/bin/env bash
# agglofit throughput figures beside LAMMPS on the same dense packings, medians over REPS runs.
#
#   bash bench/run_bench.sh            # REPS=3; about 15 minutes on 2 cores
#
# The packings are the peers' dense states (../shared/bench/peers, LAMMPS write_data files in
# $PEERS_WORK/lammps/dense{10000,40000}.rst.data). When they are missing and LAMMPS is installed,
# the peers' LAMMPS script makes them; LAMMPS rows are timed when `lmp` exists. Runs alternate
# between the engines so that both see the same machine load. Scaling and memory rows use
# agglofit's own packings (built the same way, seed 12345).
set -uo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/.." && pwd)
PEERS=${PEERS:-$ROOT/../shared/bench/peers}
WORK=${PEERS_WORK:-${TMPDIR:-/tmp}/agglofit-peers}
REPS=${REPS:-3}
STEPS=${STEPS:-5000}
AGG=$ROOT/build/app/agglofit
[ -x "$AGG" ] || bash "$ROOT/scripts/build.sh" >&2

have_lmp=0; command -v lmp >/dev/null && command -v mpirun >/dev/null && have_lmp=1
for n in 10000 40000; do
  if [ ! -f "$WORK/lammps/dense$n.rst.data" ] && [ $have_lmp = 1 ]; then
    echo "making the peers' dense packing N=$n with LAMMPS" >&2
    N=$n NSTEPS=10 REPS=1 RANKS=1 bash "$PEERS/lammps/run.sh" >/dev/null 2>&1
  fi
done

median() { sort -g | awk '{a[NR]=$1} END {if (NR==0) print "nan"; else if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
ours() {  # args passed to agglofit bench; prints particle-steps/s
  "$AGG" bench "$@" 2>/dev/null | awk '/particle-steps\/s$/ {print $1}'
}
lammps() {  # N RANKS INPUT(in.time|in.time_rebuild)
  local log; log=$(mktemp)
  OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe -np "$2" lmp -in "$PEERS/lammps/$3" \
    -var here "$PEERS/lammps" -var rst "$WORK/lammps/dense$1.rst" -var skin 4e-6 -var nwarm 200 \
    -var nsteps "$STEPS" -var nevery 10 -log "$log" -screen none >/dev/null 2>&1
  grep '^Loop time' "$log" | sed -n 2p | awk -v n="$1" -v s="$STEPS" '{printf "%.4g\n", n*s/$4}'
  rm -f "$log"
}

# The contact kernel's width in this build (8 contacts per vector with AVX-512, else 1).
"$AGG" bench --particles 1000 --steps 10 --warmup 10 --threads 1 2>/dev/null | grep '^contact kernel' || true
row() { printf '| %s | %s | %s | %s | %s |\n' "$@"; }
echo "| case | N | threads / ranks | agglofit particle-steps/s | LAMMPS particle-steps/s |"
echo "|---|---|---|---|---|"
for spec in "static 10000" "static 40000" "rebuild-every-10 10000" "paper-law 10000"; do
  set -- $spec; kind=$1; n=$2
  data="$WORK/lammps/dense$n.rst.data"
  [ -f "$data" ] || { row "$kind" "$n" "-" "packing missing" "-"; continue; }
  for t in 1 2; do
    extra=(); input=in.time
    [ "$kind" = rebuild-every-10 ] && { extra=(--rebuild-every 10); input=in.time_rebuild; }
    [ "$kind" = paper-law ] && extra=(--law paper)
    a=(); l=()
    for r in $(seq "$REPS"); do
      a+=("$(ours --packing "$data" --steps "$STEPS" --threads "$t" "${extra[@]}")")
      [ $have_lmp = 1 ] && [ "$kind" != paper-law ] && l+=("$(lammps "$n" "$t" "$input")")
    done
    am=$(printf '%s\n' "${a[@]}" | median)
    lm="-"; [ ${#l[@]} -gt 0 ] && lm=$(printf '%s\n' "${l[@]}" | median)
    [ "$kind" = paper-law ] && lm="(gran/hooke/history above)"
    row "$kind" "$n" "$t" "$am" "$lm"
  done
done

echo
echo "| scaling (linear law, 1 thread, built packing) | N | particle-steps/s | s per step | per particle-step [ns] |"
echo "|---|---|---|---|---|"
for n in 5000 20000 80000; do
  out=$("$AGG" bench --particles "$n" --steps 1000 --threads 1 2>/dev/null)
  ps=$(echo "$out" | awk '/particle-steps\/s$/ {print $1}')
  sps=$(echo "$out" | awk '/^loop/ {print $4}')
  echo "| linear | $n | $ps | $sps | $(awk -v p="$ps" 'BEGIN{printf "%.1f", 1e9/p}') |"
done

echo
out=$("$AGG" bench --particles 100000 --steps 200 --threads 2 2>/dev/null)
echo "memory at N = 100,000 (peak resident set of the whole bench process, packing build included):"
echo "$out" | grep '^peak memory'
