#!/usr/bin/env bash
# Threads on a shared machine: the continuum's OpenMP loop with 1 thread, liquefy's default
# (nothing set: passive waiting, and one thread when the load average fills the cores),
# 2 threads waiting passively and 2 threads spinning (libgomp's own default,
# OMP_WAIT_POLICY=active), interleaved round by round in this one script so that the load
# other processes put on the machine hits every configuration alike. Prints each run's wall
# time, the medians, and each median over the 1-thread median (> 1: slower than one thread).
#   bench/app/omp_wait_policy.sh [BUILD_DIR] [ROUNDS]     (default build/release, 3)
# Case: examples/continuum/07-leap-ucd-2017.toml --reduced (the LEAP slope, 2 s of shaking
# cut to its reduced size), which runs its zone loop in parallel (more than 256 zones).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/release}
rounds=${2:-3}
liquefy=$build/src/app/liquefy
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores; $(git rev-parse --short HEAD)"
declare -A times
configs=("1 thread:OMP_NUM_THREADS=1" "default:"
         "2 threads, passive:OMP_NUM_THREADS=2 OMP_WAIT_POLICY=passive"
         "2 threads, active:OMP_NUM_THREADS=2 OMP_WAIT_POLICY=active")
for ((round = 1; round <= rounds; round++)); do
  for config in "${configs[@]}"; do
    name=${config%%:*}
    env_vars=${config#*:}
    start=$(date +%s.%N)
    env -u OMP_NUM_THREADS -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT $env_vars "$liquefy" continuum examples/continuum/07-leap-ucd-2017.toml --reduced \
      --out "$work/run" --force --quiet
    threads=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['summary'].get('threads', '?'))" "$work/run/run.json")
    seconds=$(echo "$(date +%s.%N) - $start" | bc)
    times[$name]="${times[$name]:-} $seconds"
    printf 'round %d  %-20s %7.2f s  (threads used: %s; load %s)\n' "$round" "$name" "$seconds" \
      "$threads" "$(cut -d' ' -f1 /proc/loadavg)"
  done
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
base=$(echo "${times[1 thread]}" | median)
for config in "${configs[@]}"; do
  name=${config%%:*}
  m=$(echo "${times[$name]}" | median)
  printf 'median %-20s %7.2f s   ratio to 1 thread %5.2f\n' "$name" "$m" "$(echo "$m / $base" | bc -l)"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
