#!/usr/bin/env bash
# Timed full-size LEAP-UCD-2017 runs (examples/continuum/07-leap-ucd-2017.toml: all static
# stages, 16 s of shaking, 10 s of dissipation), wall seconds per run:
#   study      both models at once, one thread each (what `liquefy continuum` does on 2 cores)
#   reference  the reference model alone on OMP_NUM_THREADS (default 2) threads
#   sf         SANISAND-Sf alone, the same
# With LIQUEFY_BASELINE=<an older liquefy binary> and LIQUEFY_BASELINE_CASE=<its LEAP case
# file> the baseline runs too, interleaved with the current build in the same session, and the
# ratios baseline/current are printed. The baseline of the issue (main at 7c4c8f8) runs the
# Sf model only and stops at t = 10.16 s of shaking, so both Sf runs are also timed over the
# first 10 s of shaking without dissipation (sf_10s).
#
#   bench/continuum/run.sh build/release runs/bench-leap
#   LIQUEFY_BASELINE=/work/wt/leap-base/build/release/src/app/liquefy \
#   LIQUEFY_BASELINE_CASE=/work/wt/leap-base/examples/continuum/07-leap-ucd-2017.toml \
#     bench/continuum/run.sh build/release runs/bench-leap
#
# scripts/bench calls it as `run.sh BUILD OUT`. Timings on a shared machine are noisy: compare
# only the ratios of one session, and read the load averages printed before and after.
set -uo pipefail
build=${1:-build/release}
out=${2:-runs/bench-leap-$(date -u +%Y%m%d-%H%M%S)}
here=$(cd "$(dirname "$0")" && pwd)
case_file="$here/../../examples/continuum/07-leap-ucd-2017.toml"
liquefy="$build/src/app/liquefy"
threads=${OMP_NUM_THREADS:-2}
mkdir -p "$out"
table="$out/leap_timing.csv"
echo "run,binary,threads,wall_s,exit_code" > "$table"

timed() {  # name binary threads folder args...: appends one row, prints it
  local name=$1 binary=$2 nthreads=$3 folder=$4
  shift 4
  local start end code
  start=$(date +%s.%N)
  OMP_NUM_THREADS=$nthreads "$binary" continuum "$@" --out "$out/$folder" --quiet \
    > "$out/$folder.log" 2>&1
  code=$?
  end=$(date +%s.%N)
  local wall
  wall=$(/usr/bin/python3 -c "print($end - $start)")
  printf '%s,%s,%s,%.2f,%s\n' "$name" "$folder" "$nthreads" "$wall" "$code" | tee -a "$table"
}

echo "LEAP timing: $(uptime | sed 's/.*load/load/') ($(nproc) cores)"
baseline=${LIQUEFY_BASELINE:-}
baseline_case=${LIQUEFY_BASELINE_CASE:-}
short=(--set stage.6.duration_s=10.0 --set stage.7.duration_s=0.001)
if [ -n "$baseline" ]; then
  timed reference "$baseline" "$threads" baseline-reference "$baseline_case" \
    --set material.2.sf=false
fi
timed reference "$liquefy" "$threads" current-reference "$case_file" \
  --set 'study.variants=["reference"]'
if [ -n "$baseline" ]; then
  timed sf_10s "$baseline" "$threads" baseline-sf-10s "$baseline_case" "${short[@]}"
fi
timed sf_10s "$liquefy" "$threads" current-sf-10s "$case_file" \
  --set 'study.variants=["sf"]' "${short[@]}"
timed sf "$liquefy" "$threads" current-sf "$case_file" --set 'study.variants=["sf"]'
timed study "$liquefy" 2 current-study "$case_file"
echo "after: $(uptime | sed 's/.*load/load/')"

if [ -n "$baseline" ]; then
  /usr/bin/python3 - "$table" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def wall(run, who):
    for r in rows:
        if r["run"] == run and r["binary"].startswith(who):
            return float(r["wall_s"])
    return None
for run in ("reference", "sf_10s"):
    b, c = wall(run, "baseline"), wall(run, "current")
    if b and c:
        print(f"{run}: baseline {b:.1f} s, current {c:.1f} s, ratio baseline/current {b / c:.2f}")
EOF
fi
echo "timings: $table"
