#!/bin/bash
# Interleaved before/after timing of bench_material rows on a shared machine: runs each build's
# bench_material in turn, REPS times, and prints per row and build the smallest and the median
# over the runs of one quantity: the CPU time per replay (ms) by default, or a counter of the
# rows (COUNTER=median_us: the median per-increment cost). Interleaving keeps other jobs' load out
# of the comparison as far as it can be; compare only the rows of one call.
#
#   bench/material/compare_builds.sh FILTER REPS BUILD_DIR...
#   COUNTER=median_us bench/material/compare_builds.sh '_Default$' 5 /tmp/main/build/release build/release
set -euo pipefail
filter=$1
reps=$2
shift 2
counter=${COUNTER:-cpu_time}
for _ in $(seq 1 "$reps"); do
  for build in "$@"; do
    "$build/bench/material/bench_material" --benchmark_filter="$filter" --benchmark_format=csv \
      2>/dev/null | awk -F, -v build="$build" -v counter="$counter" '
        NR == 1 { for (i = 1; i <= NF; ++i) { gsub(/"/, "", $i); if ($i == counter) column = i }; next }
        { gsub(/"/, "", $1); print build, $1, $column }'
  done
done | sort -k2,2 -k1,1 -k3,3g | awk '
  { key = $1 " " $2; values[key, ++count[key]] = $3 }
  END {
    for (key in count) {
      n = count[key]
      median = n % 2 ? values[key, (n + 1) / 2] : 0.5 * (values[key, n / 2] + values[key, n / 2 + 1])
      printf "%s min %s median %s (%d runs)\n", key, values[key, 1], median, n
    }
  }' | sort -k2,2 -k1,1
