#!/usr/bin/env bash
# Runs a small study (tests/continuum/data/study_figures.toml: the LEAP sequence on a 4 × 4 box,
# both models) and renders its figures: `liquefy plot` must draw every figure of a study
# without an error.
set -euo pipefail
liquefy=$1
out=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
"$liquefy" continuum "$here/data/study_figures.toml" --out "$out" --quiet
LIQUEFY_PYTHON_DIR="$here/../../python" "$liquefy" plot "$out" > "$out.plot.log" 2>&1 || {
  cat "$out.plot.log"
  exit 1
}
for figure in input_motion accelerations response_spectra excess_pore_pressures \
  pore_pressure_ratio lateral_displacement effective_stress_before_shaking \
  displacement_end_of_shaking zone_bottom zone_middle zone_top liquefaction_factor_fields \
  pore_pressure_ratio_fields; do
  [ -s "$out/figures/$figure.png" ] || { echo "missing figure $figure"; exit 1; }
done
echo "every study figure rendered"
