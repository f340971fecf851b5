#!/bin/sh
# Cost per particle-step against N (longer trays at the reference density), one thread.
# Usage: bench/scaling.sh [build-dir]   (needs the dem_bench target built in that folder)
B=${1:-build}
for spec in "5000 20000" "50000 2000" "500000 200" "2000000 50"; do
  set -- $spec
  "$B/bench/dem_bench" "$1" "$2" 1 uniform
done
