#!/bin/sh
# Stable regression figure: instructions per particle-step of the reference workload, from
# `valgrind --tool=callgrind` (difference between 1000 and 0 timed steps after the same 2000-step
# equilibration, 1 thread). Usage: bench/callgrind.sh [build-dir]  (needs dem_bench built there;
# on an AVX2 CPU the portable build runs its AVX2 clones under valgrind too).
B=${1:-build}
T=$(mktemp -d)
count() {
  valgrind --tool=callgrind --callgrind-out-file="$T/cg.out" "$B/bench/dem_bench" 0 "$1" 1 uniform 2000 2>&1 |
    sed -n 's/.*refs: *//p' | tr -d ,
}
a=$(count 0)
b=$(count 1000)
awk -v a="$a" -v b="$b" 'BEGIN {printf "instructions per particle-step: %.1f  (%s - %s over 1000 x 5085)\n", (b - a) / (1000 * 5085), b, a}'
rm -rf "$T"
