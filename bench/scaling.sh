#!/bin/sh
# Cost per particle-step and memory per particle against N (longer trays at the reference density),
# one thread, median of REPS runs (default 3). Usage: bench/scaling.sh [build-dir] [reps]
# (needs the dem_bench target built in that folder). Every N is warmed up by the same 2000 steps,
# so the states compare: the segregated start's overlaps relax over the first ≈ 10³ steps. Timed
# after 100 warm-up steps, the 2e6 tray averaged 0.25 touching pairs per grain and step, against
# 0.095 for 5e3 after 2000 (the contacts column gives each final state's).
# The timed steps shrink with N (the cost is per particle-step); the large points time ≥ 1000
# steps, since from 5e4 grains one thread runs time-skewed blocks, whose length adapts over the
# first few hundred.
B=${1:-build}
REPS=${2:-3}
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
printf "%10s %8s %8s %16s %12s %10s %14s %18s\n" N warmup steps "particle-steps/s" "ns/p-step" "vs 5e3" "bytes/particle" "contacts/particle"
base=""
for spec in "5000 2000 20000" "50000 2000 4000" "500000 2000 1500" "2000000 2000 1000"; do
  set -- $spec
  out=$(for r in $(seq "$REPS"); do "$B/bench/dem_bench" "$1" "$3" 1 uniform "$2"; done)
  rate=$(echo "$out" | sed -n 's/.*threads=1  *\([0-9.e+]*\) particle-steps.*/\1/p' | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
  bytes=$(echo "$out" | sed -n 's/.*bytes\/particle \([0-9]*\).*/\1/p' | head -1)
  contacts=$(echo "$out" | sed -n 's/.*contacts\/particle \([0-9.]*\).*/\1/p' | head -1)
  n=$(echo "$out" | sed -n 's/^N=\([0-9]*\) .*/\1/p' | head -1)
  ns=$(awk -v r="$rate" 'BEGIN {printf "%.2f", 1e9 / r}')
  [ -z "$base" ] && base=$ns
  rel=$(awk -v a="$ns" -v b="$base" 'BEGIN {printf "%.2f", a / b}')
  printf "%10s %8s %8s %16s %12s %10s %14s %18s\n" "$n" "$2" "$3" "$rate" "$ns" "$rel" "$bytes" "$contacts"
done
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
