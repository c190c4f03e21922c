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
  parts_run "mu$tag" shearing "$case_file" --set "sample.file=\"$samples/mu$tag.txt.gz\""
  cp "$run/run.json" "$samples/cyclic-mu$tag.run.json"
  echo "mu$tag: finished ($(date -u +%H:%M:%S) UTC)"
done
