#!/bin/bash
# Interleaved before/after timing of bench_material rows on a shared machine: runs each build's
# bench_material in turn, REPS times, and prints per row and build the smallest CPU time per
# replay (ms). Interleaving and the minimum keep other jobs' load out of the comparison as far as
# it can be; compare only the rows of one call.
#
#   bench/material/compare_builds.sh FILTER REPS BUILD_DIR...
#   bench/material/compare_builds.sh '^CyclicDSS_OttawaReference(_Default)?$' 4 /tmp/main/build/rel build/rel
set -euo pipefail
filter=$1
reps=$2
shift 2
for _ in $(seq 1 "$reps"); do
  for build in "$@"; do
    "$build/bench/material/bench_material" --benchmark_filter="$filter" --benchmark_format=csv \
      2>/dev/null | grep -v '^name' | awk -F, -v build="$build" '{print build, $1, $4 / 1}'
  done
done | awk '{key = $1 " " $2; if (!(key in best) || $3 < best[key]) best[key] = $3}
            END {for (key in best) print key, best[key]}' | sort -k2,2 -k1,1
