#!/usr/bin/env bash
# The engine on a busy machine: throughput with another process busy on one core, beside the same
# runs on a quiet machine, medians over REPS alternating runs.
#
#   bash bench/busy_machine.sh           # REPS=3, N=10000, STEPS=2000; about 5 minutes
#
# Rows: 1 thread; 2 threads with the engine's thread governor (the default: it drops to fewer threads
# when that is faster, engine/thread_governor.h); 2 threads fixed (--fixed-threads); each with the
# OpenMP wait policy unset (libgomp's default: spin briefly, then sleep) and with
# OMP_WAIT_POLICY=passive. The load is one shell busy loop per BUSY core (default 1), at the same
# priority as the benchmark. Run it with nothing else on the machine (`uptime` first).
set -uo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/.." && pwd)
REPS=${REPS:-3}
N=${N:-10000}
STEPS=${STEPS:-2000}
BUSY=${BUSY:-1}
AGG=$ROOT/build/app/agglofit
[ -x "$AGG" ] || bash "$ROOT/scripts/build.sh" >&2

median() { sort -g | awk '{a[NR]=$1} END {if (NR==0) print "nan"; else if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
pids=()
start_load() { for _ in $(seq "$BUSY"); do sh -c 'while :; do :; done' & pids+=($!); done; sleep 0.5; }
stop_load() { [ ${#pids[@]} -gt 0 ] && kill "${pids[@]}" 2>/dev/null; wait "${pids[@]}" 2>/dev/null; pids=(); }
trap stop_load EXIT

modes=("1|--threads 1|" "2 governed|--threads 2|" "2 fixed|--threads 2 --fixed-threads|"
       "2 governed, passive|--threads 2|OMP_WAIT_POLICY=passive" "2 fixed, passive|--threads 2 --fixed-threads|OMP_WAIT_POLICY=passive")
echo "load before: $(uptime | sed 's/.*load average/load average/')"
echo "agglofit bench --particles $N --steps $STEPS (linear law), particle-steps/s, median of $REPS"
echo
echo "| threads | quiet | busy ($BUSY core(s) looping) | busy / quiet | share of steps on 2 threads, busy |"
echo "|---|---|---|---|---|"
declare -A q b share
for m in "${modes[@]}"; do q[$m]=""; b[$m]=""; share[$m]=""; done
for r in $(seq "$REPS"); do
  for load in quiet busy; do
    [ $load = busy ] && start_load
    for m in "${modes[@]}"; do
      IFS='|' read -r name args env <<<"$m"
      out=$(env $env "$AGG" bench --particles "$N" --steps "$STEPS" $args 2>/dev/null)
      rate=$(echo "$out" | awk '/particle-steps\/s$/ {print $1}')
      if [ $load = quiet ]; then q[$m]+="$rate "; else
        b[$m]+="$rate "
        share[$m]+="$(echo "$out" | sed -n 's/.* 2: \([0-9.]*\) %.*/\1/p') "
      fi
    done
    [ $load = busy ] && stop_load
  done
done
for m in "${modes[@]}"; do
  IFS='|' read -r name args env <<<"$m"
  qm=$(printf '%s\n' ${q[$m]} | median); bm=$(printf '%s\n' ${b[$m]} | median)
  sm=$(printf '%s\n' ${share[$m]} | median)
  [ "$name" = 1 ] && sm="-"
  printf '| %s | %.3g | %.3g | %.2f | %s |\n' "$name" "$qm" "$bm" "$(awk -v a="$bm" -v b="$qm" 'BEGIN{print a/b}')" "${sm:+$sm %}"
done
