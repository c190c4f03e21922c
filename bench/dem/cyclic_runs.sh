#!/usr/bin/env bash
# The source's constant-volume cyclic triaxial tests (examples/dem/01..04-thesis-mu*.toml:
# q_amp = 30 kPa, v_z = 1 mm/s, mu_s = 0.5, to the first liquefaction) from the shipped
# samples, one thread each, in pieces: a run that was stopped (Ctrl-C, the end of a
# session) continues from the newest checkpoint.ckpt under OUT/cyclic-muXXX/, or, when OUT
# holds none, from examples/dem/samples/in-progress/cyclic-muXXX.ckpt.gz (a checkpoint
# committed by an earlier session). Each piece writes OUT/cyclic-muXXX/part-N/ (dem.csv and
# half_cycles.csv of that piece; `liquefy plot` reads each). When a run ends by its own stop
# rule, its summary is copied to examples/dem/samples/cyclic-muXXX.run.json.
#   bash bench/dem/cyclic_runs.sh [BUILD_DIR] [OUT]
#   TAGS="015" bash bench/dem/cyclic_runs.sh ...   (a subset; the default is every shipped sample)
#   NICE=15 ...                                     (lower priority on a busy machine)
set -euo pipefail
source "$(dirname "$0")/parts.sh"
parts_init runs/dem-cyclic "$@"
names=(015:01 020:02 025:03 030:04)
for entry in "${names[@]}"; do
  tag=${entry%%:*}; nn=${entry##*:}
  case " ${TAGS:-015 020 025 030} " in *" $tag "*) ;; *) continue ;; esac
  [ -f "$samples/mu$tag.txt.gz" ] || { echo "mu$tag: no shipped sample, skipped"; continue; }
  [ -f "$samples/cyclic-mu$tag.run.json" ] && { echo "mu$tag: finished ($samples/cyclic-mu$tag.run.json)"; continue; }
  case_file=$here/examples/dem/$nn-thesis-mu$tag.toml
  dir=$out/cyclic-mu$tag
  parts_next "$dir" "$samples/in-progress/cyclic-mu$tag.ckpt.gz"
  args=(--set "sample.file=\"$samples/mu$tag.txt.gz\"")
  if [ -n "$last" ]; then
    args=(--set 'sample.source="checkpoint"' --set "sample.file=\"$last/checkpoint.ckpt\"")
    echo "mu$tag: resuming from $last/checkpoint.ckpt"
  fi
  echo "mu$tag: shearing into $run ($(date -u +%H:%M:%S) UTC)"
  code=0
  OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE nice -n "$nice_level" "$liquefy" dem "$case_file" "${args[@]}" --out "$run" > "$run.log" 2>&1 || code=$?
  status=$(parts_status "$run")
  if [ "$status" = "interrupted" ]; then echo "mu$tag: interrupted, resumable ($(date -u +%H:%M:%S) UTC)"; exit "$code"; fi
  [ "$code" -eq 0 ] || { echo "mu$tag: failed (exit $code), see $run.log"; exit 1; }
  cp "$run/run.json" "$samples/cyclic-mu$tag.run.json"
  echo "mu$tag: finished ($(date -u +%H:%M:%S) UTC)"
done
