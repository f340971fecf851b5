#!/bin/sh
# Cost per particle-step and memory per particle against N (longer trays at the reference density),
# one thread, median of REPS runs (default 3). Usage: bench/scaling.sh [build-dir] [reps]
# (needs the dem_bench target built in that folder). Warm-up and timed steps shrink with N so the
# 2e6 point stays under a minute; the cost is per particle-step, so it is comparable. The large
# points time ≥ 1000 steps: from 1.5e5 grains one thread runs time-skewed blocks, whose length
# adapts to the interval between list updates over the first few hundred steps (300 timed steps
# at 2e6 gave 4.5 ns, 1500 gave 4.0; thirteenth session).
B=${1:-build}
REPS=${2:-3}
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
printf "%10s %8s %8s %16s %12s %10s %14s\n" N warmup steps "particle-steps/s" "ns/p-step" "vs 5e3" "bytes/particle"
base=""
for spec in "5000 2000 20000" "50000 500 4000" "500000 200 1500" "2000000 100 1000"; do
  set -- $spec
  out=$(for r in $(seq "$REPS"); do "$B/bench/dem_bench" "$1" "$3" 1 uniform "$2"; done)
  rate=$(echo "$out" | sed -n 's/.*threads=1  *\([0-9.e+]*\) particle-steps.*/\1/p' | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
  bytes=$(echo "$out" | sed -n 's/.*bytes\/particle \([0-9]*\).*/\1/p' | head -1)
  n=$(echo "$out" | sed -n 's/^N=\([0-9]*\) .*/\1/p' | head -1)
  ns=$(awk -v r="$rate" 'BEGIN {printf "%.2f", 1e9 / r}')
  [ -z "$base" ] && base=$ns
  rel=$(awk -v a="$ns" -v b="$base" 'BEGIN {printf "%.2f", a / b}')
  printf "%10s %8s %8s %16s %12s %10s %14s\n" "$n" "$2" "$3" "$rate" "$ns" "$rel" "$bytes"
done
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
