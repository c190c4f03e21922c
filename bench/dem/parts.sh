# Sourced by prepare_samples.sh and cyclic_runs.sh, whose long jobs run in pieces: one
# part-N folder (and part-N.log next to it) per piece under the job's folder.
#   parts_init DEFAULT_OUT "$@"   sets here, build, out, liquefy, samples, nice_level
#   parts_next DIR CARRIED       seeds DIR/part-0 from the committed checkpoint CARRIED (.gz)
#                                when DIR has no part yet; sets last (the newest part holding a
#                                checkpoint, empty when none) and run (the next part's folder)
parts_init() {
  here=$(cd "$(dirname "${BASH_SOURCE[1]}")/../.." && pwd)
  build=${2:-$here/build/release}
  out=${3:-$here/$1}
  liquefy=$build/src/app/liquefy
  samples=${SAMPLES:-$here/examples/dem/samples}
  nice_level=${NICE:-0}
  [ -x "$liquefy" ] || { echo "no liquefy binary at $liquefy" >&2; exit 1; }
}

parts_next() {
  local dir=$1 carried=$2 highest
  mkdir -p "$dir"
  if [ -z "$(find "$dir" -maxdepth 1 -type d -name 'part-*')" ] && [ -f "$carried" ]; then
    mkdir -p "$dir/part-0"
    gunzip -c "$carried" > "$dir/part-0/checkpoint.ckpt"
  fi
  # Only the part-N folders count (their part-N.log files sit next to them), and the
  # newest one holding a checkpoint is resumed (one stopped before its first checkpoint is
  # skipped). The next part is numbered after the highest existing one (not the count of
  # parts: a removed part-1 next to part-2 would otherwise make the next part part-2 again).
  highest=$(find "$dir" -maxdepth 1 -type d -name 'part-*' -printf '%f\n' | sed 's/^part-//' |
            { grep -E '^[0-9]+$' || true; } | sort -n | tail -1)
  last=$(for d in $(find "$dir" -maxdepth 1 -type d -name 'part-*' | sort -V); do
           if [ -f "$d/checkpoint.ckpt" ]; then echo "$d"; fi; done | tail -1)
  run=$dir/part-$(( ${highest:--1} + 1 ))
}

# parts_status RUN: the status run.json gives a finished piece (ok, interrupted, failed, ...).
parts_status() {
  sed -n 's/.*"status": *"\([a-z]*\)".*/\1/p' "$1/run.json" 2>/dev/null | head -1
}

# parts_run LABEL VERB CASE_FILE [ARGS...]: runs the next piece ($run, after parts_next) of
# CASE_FILE on one thread, from $last's checkpoint when there is one (else with ARGS), its log
# in $run.log. Returns when the piece finished by its own stop rule; exits the script when it
# was interrupted (resumable) or failed.
parts_run() {
  local label=$1 verb=$2 case_file=$3 code=0
  shift 3
  local args=("$@")
  if [ -n "$last" ]; then
    args=(--set 'sample.source="checkpoint"' --set "sample.file=\"$last/checkpoint.ckpt\"")
    echo "$label: resuming from $last/checkpoint.ckpt"
  fi
  echo "$label: $verb into $run ($(date -u +%H:%M:%S) UTC)"
  OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE nice -n "$nice_level" "$liquefy" dem "$case_file" \
    "${args[@]}" --out "$run" > "$run.log" 2>&1 || code=$?
  if [ "$(parts_status "$run")" = "interrupted" ]; then
    echo "$label: interrupted, resumable ($(date -u +%H:%M:%S) UTC)"
    exit "$code"
  fi
  [ "$code" -eq 0 ] || { echo "$label: failed (exit $code), see $run.log"; exit 1; }
}
