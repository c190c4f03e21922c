#!/usr/bin/env bash
# The reduced LEAP-UCD-2017 study (examples/continuum/07-leap-ucd-2017.toml --reduced: all static
# stages, 0.5 s of shaking, both models) against its recorded results, bit for bit: history.csv of
# each model and summary.csv, by SHA-256 (tests/continuum/data/leap_reduced.sha256). It guards the
# speed work on the stepping loop, recorders, output, study threads and the material update's hot
# path, none of which may change a result. A change meant to change the physics (or the outputs'
# columns) records the new sums with
#   tests/continuum/leap_bitwise.sh build/ci/src/app/liquefy /tmp/leap-bitwise --write
# and says so in its commit message.
set -euo pipefail
liquefy=$1
out=$2
mode=${3:-check}
here=$(cd "$(dirname "$0")" && pwd)
sums="$here/data/leap_reduced.sha256"
rm -rf "$out"
"$liquefy" continuum "$here/../../examples/continuum/07-leap-ucd-2017.toml" --reduced --quiet \
  --out "$out" > "$out.log" 2>&1 || { cat "$out.log"; exit 1; }
cd "$out"
files=(reference/history.csv sf/history.csv summary.csv)
if [ "$mode" = "--write" ]; then
  sha256sum "${files[@]}" > "$sums"
  echo "wrote $sums"
  exit 0
fi
if ! sha256sum --check --quiet "$sums"; then
  echo "the reduced LEAP study's results changed (see $out). If the change is meant to change the"
  echo "physics, record the new results: tests/continuum/leap_bitwise.sh <liquefy> <dir> --write"
  exit 1
fi
echo "reduced LEAP study bitwise equal to the recorded results (${files[*]})"
