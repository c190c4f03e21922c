#!/usr/bin/env bash
# Prepares the source's four DEM samples (examples/dem/10..13-prepare-mu*.toml, 4913
# spheres, sigma_w = 100 kPa, mu_s = 0.15 / 0.2 / 0.25 / 0.3) one after another, one thread,
# and ships each as examples/dem/samples/muXXX.txt.gz with its run.json summary
# (e0, z0, z0_walls, a_c0, prepared.wall_seconds, ...). Resumable: a run that was stopped
# continues from the newest checkpoint.ckpt under OUT/prepare-muXXX/, or, when OUT holds
# none, from examples/dem/samples/in-progress/muXXX.ckpt.gz (a checkpoint committed by an
# earlier session; DEM checkpoint format version 2, see docs/dem.md). Each run writes
# OUT/prepare-muXXX/part-N/ (and part-N.log next to it); a resume starts from the newest
# part-N folder that holds a checkpoint and writes the next part.
# It runs at nice 0 by default: the preparation is the longest serial job of the project.
#   bash bench/dem/prepare_samples.sh [BUILD_DIR] [OUT]      (FORCE=1 re-prepares shipped samples)
#   TAGS="015 020" bash bench/dem/prepare_samples.sh ...     (a subset)
#   NICE=15 bash bench/dem/prepare_samples.sh ...            (lower priority on a busy machine)
#   SAMPLES=DIR ...   (where shipped samples and in-progress/ live; default examples/dem/samples)
set -euo pipefail
source "$(dirname "$0")/parts.sh"
parts_init runs/dem-samples "$@"
names=(015:10 020:11 025:12 030:13)
mkdir -p "$samples"
for entry in "${names[@]}"; do
  tag=${entry%%:*}; nn=${entry##*:}
  case " ${TAGS:-015 020 025 030} " in *" $tag "*) ;; *) continue ;; esac
  shipped=$samples/mu$tag.txt.gz
  if [ -f "$shipped" ] && [ -z "${FORCE:-}" ]; then echo "mu$tag: shipped ($shipped), skipped"; continue; fi
  case_file=$here/examples/dem/$nn-prepare-mu$tag.toml
  dir=$out/prepare-mu$tag
  parts_next "$dir" "$samples/in-progress/mu$tag.ckpt.gz"
  parts_run "mu$tag" preparing "$case_file"
  cp "$run/prepared_sample.txt.gz" "$shipped"
  cp "$run/run.json" "$samples/mu$tag.run.json"
  rm -f "$samples/in-progress/mu$tag.ckpt.gz"
  echo "mu$tag: shipped $shipped ($(date -u +%H:%M:%S) UTC)"
done
