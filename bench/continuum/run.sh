#!/usr/bin/env bash
# Timed full-size LEAP-UCD-2017 runs (examples/continuum/07-leap-ucd-2017.toml: all static
# stages, 16 s of shaking, 10 s of dissipation), wall and CPU seconds per run:
#   study      both models from one command (`liquefy continuum`: side by side, one thread each
#              on 2 cores); the study's log gives each model's own wall (study_reference_s,
#              study_sf_s in the table's notes column)
#   reference  the reference model alone on OMP_NUM_THREADS (default 2) threads
#   sf         SANISAND-Sf alone, the same
#   sf_10s     SANISAND-Sf over the first 10 s of shaking without dissipation
# LIQUEFY_LEAP_RUNS chooses and orders them (default "reference sf_10s sf study").
# With LIQUEFY_BASELINE=<an older liquefy binary> and LIQUEFY_BASELINE_CASE=<its LEAP case
# file> each run is made by the baseline too, just before the current build's, in the same
# session, and the ratios baseline/current are printed. A baseline case without [[variant]]s
# (main before the study, e.g. 7c4c8f8) runs its reference with material.2.sf=false and has no
# study; that baseline stops at t = 10.16 s of shaking with Sf, hence sf_10s.
#
#   bench/continuum/run.sh build/release runs/bench-leap
#   LIQUEFY_BASELINE=build/baseline-5cc1912/liquefy \
#   LIQUEFY_BASELINE_CASE=build/baseline-5cc1912/07-leap-ucd-2017.toml \
#   LIQUEFY_LEAP_RUNS=study bench/continuum/run.sh build/release runs/bench-leap
#
# A one-model run (reference, sf, sf_10s) exits 3: the case's checks of the other model are
# unreached; its timing stands. scripts/bench calls it as `run.sh BUILD OUT`. Timings on a shared machine are noisy: compare
# only the ratios of one session, and read the load averages printed before and after.
set -uo pipefail
build=${1:-build/release}
out=${2:-runs/bench-leap-$(date -u +%Y%m%d-%H%M%S)}
here=$(cd "$(dirname "$0")" && pwd)
case_file="$here/../../examples/continuum/07-leap-ucd-2017.toml"
liquefy="$build/src/app/liquefy"
threads=${OMP_NUM_THREADS:-2}
runs=${LIQUEFY_LEAP_RUNS:-reference sf_10s sf study}
mkdir -p "$out"
table="$out/leap_timing.csv"
echo "run,binary,threads,wall_s,cpu_s,exit_code,notes" > "$table"

timed() {  # name binary threads folder args...: appends one row, prints it
  local name=$1 binary=$2 nthreads=$3 folder=$4
  shift 4
  local start end code
  start=$(date +%s.%N)
  OMP_NUM_THREADS=$nthreads /usr/bin/time -f '%U %S' -o "$out/$folder.time" \
    "$binary" continuum "$@" --out "$out/$folder" --force > "$out/$folder.log" 2>&1
  code=$?
  end=$(date +%s.%N)
  local wall cpu notes
  wall=$(/usr/bin/python3 -c "print($end - $start)")
  # (time writes "Command exited with non-zero status N" first when the run fails a check.)
  cpu=$(tail -n 1 "$out/$folder.time" | awk '{print $1 + $2}')
  # A study's log ends each variant with "[name] done in N s wall".
  notes=$(sed -n 's/^\[\([a-z_0-9]*\)\] done in \([0-9.]*\) s wall$/study_\1_s=\2/p' \
    "$out/$folder.log" | tr '\n' ' ' | sed 's/ $//')
  printf '%s,%s,%s,%.2f,%.2f,%s,%s\n' "$name" "$folder" "$nthreads" "$wall" "$cpu" "$code" \
    "$notes" | tee -a "$table"
}

echo "LEAP timing: $(uptime | sed 's/.*load/load/') ($(nproc --all) cores)"
baseline=${LIQUEFY_BASELINE:-}
baseline_case=${LIQUEFY_BASELINE_CASE:-}
baseline_study=0
[ -n "$baseline" ] && grep -q '^\[\[variant\]\]' "$baseline_case" && baseline_study=1
short=(--set stage.6.duration_s=10.0 --set stage.7.duration_s=0.001)
for run in $runs; do
  case $run in
    reference)
      if [ -n "$baseline" ]; then
        if [ "$baseline_study" = 1 ]; then
          timed reference "$baseline" "$threads" baseline-reference "$baseline_case" \
            --set 'study.variants=["reference"]'
        else
          timed reference "$baseline" "$threads" baseline-reference "$baseline_case" \
            --set material.2.sf=false
        fi
      fi
      timed reference "$liquefy" "$threads" current-reference "$case_file" \
        --set 'study.variants=["reference"]' ;;
    sf_10s)
      if [ -n "$baseline" ]; then
        if [ "$baseline_study" = 1 ]; then
          timed sf_10s "$baseline" "$threads" baseline-sf-10s "$baseline_case" \
            --set 'study.variants=["sf"]' "${short[@]}"
        else
          timed sf_10s "$baseline" "$threads" baseline-sf-10s "$baseline_case" "${short[@]}"
        fi
      fi
      timed sf_10s "$liquefy" "$threads" current-sf-10s "$case_file" \
        --set 'study.variants=["sf"]' "${short[@]}" ;;
    sf)
      if [ "$baseline_study" = 1 ]; then
        timed sf "$baseline" "$threads" baseline-sf "$baseline_case" --set 'study.variants=["sf"]'
      fi
      timed sf "$liquefy" "$threads" current-sf "$case_file" --set 'study.variants=["sf"]' ;;
    study)
      if [ "$baseline_study" = 1 ]; then
        timed study "$baseline" 2 baseline-study "$baseline_case"
      fi
      timed study "$liquefy" 2 current-study "$case_file" ;;
    *) echo "unknown run '$run' in LIQUEFY_LEAP_RUNS" >&2; exit 2 ;;
  esac
done
echo "after: $(uptime | sed 's/.*load/load/')"

if [ -n "$baseline" ]; then
  /usr/bin/python3 - "$table" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def row(run, who):
    for r in rows:
        if r["run"] == run and r["binary"].startswith(who):
            return r
    return None
for run in ("reference", "sf_10s", "sf", "study"):
    b, c = row(run, "baseline"), row(run, "current")
    if not (b and c):
        continue
    bw, cw, bc, cc = (float(b["wall_s"]), float(c["wall_s"]), float(b["cpu_s"]), float(c["cpu_s"]))
    print(f"{run}: wall baseline {bw:.1f} s, current {cw:.1f} s, ratio {bw / cw:.2f}; "
          f"CPU baseline {bc:.1f} s, current {cc:.1f} s, ratio {bc / cc:.2f}")
    if run == "study":
        notes = lambda r: dict(kv.split("=") for kv in r["notes"].split() if "=" in kv)
        bn, cn = notes(b), notes(c)
        for key in sorted(set(bn) & set(cn)):
            print(f"  {key}: baseline {float(bn[key]):.1f} s, current {float(cn[key]):.1f} s, "
                  f"ratio {float(bn[key]) / float(cn[key]):.2f}")
PY
fi
echo "timings: $table"
