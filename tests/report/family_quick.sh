#!/usr/bin/env bash
# tools/family-report's smoke run (CI runs this, the whole family is the tool's own run): one
# drawn vehicle through the whole workflow, maker data to scored evaluation drive, with no
# hand step. It must run to the end (exit 0: no vehicle failed), keep each layer's files, and
# print a table with the torque scored for both configurations.
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 "$src/tools/family-report" --build "$build" --vehicles 3 --quick --jobs 1 \
  --work "$work" >"$work/out.md"
cat "$work/out.md"
d=$work/vehicle-3
for f in vehicle-3.yaml vehicle-3.dbc bench.log cal.log drive.yaml; do
  [ -s "$d/$f" ] || { echo "FAIL: no $f"; exit 1; }
done
# The drive's calibration lies over the bench's (or over the design file when the bench fitted
# nothing), never rewriting the design file.
grep -q '^base: "\(bench\|vehicle-3\).yaml"' "$d/drive.yaml" || { echo "FAIL: drive.yaml base"; exit 1; }
row=$(grep '^| T_f RMSE, overtaken' "$work/out.md")
echo "$row" | awk -F'|' '{ d = $3 + 0; c = $6 + 0; exit !(d > 0 && c > 0) }' ||
  { echo "FAIL: T_f not scored: $row"; exit 1; }
grep -q '^| parameter | fitted on | refused on |' "$work/out.md" || { echo "FAIL: no refusal table"; exit 1; }
echo "family-report quick: ok"
