#!/usr/bin/env bash
# Regenerates the golden curves of examples/lab from full-size runs:
#   bash examples/lab/reference/regenerate.sh [BUILD_DIR]
# Each reference keeps a few columns of one sweep member, every 50th row plus the last, so
# a change of the model or of the driver shows up as a curve check failure in `make validate`.
set -euo pipefail
build=${1:-build/release}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
extract() {  # results.csv columns... > reference.csv
  python3 - "$@" <<'PY'
import csv, sys
source, target, *columns = sys.argv[1:]
rows = list(csv.DictReader(open(source)))
keep = rows[::50] + ([rows[-1]] if (len(rows) - 1) % 50 else [])
with open(target, "w", newline="") as out:
    writer = csv.writer(out)
    writer.writerow(columns)
    for row in keep:
        writer.writerow([row[c] for c in columns])
PY
}
"$build/src/app/liquefy" lab "$here/../01-ottawa-drained-triaxial.toml" --out "$work/01" --quiet
extract "$work/01/member-04/results.csv" "$here/01-member-04.csv" eps_a q_kpa p_kpa eps_v
"$build/src/app/liquefy" lab "$here/../02-ottawa-undrained-triaxial.toml" --out "$work/02" --quiet
extract "$work/02/member-04/results.csv" "$here/02-member-04.csv" eps_a q_kpa p_kpa
echo "references written to $here"
