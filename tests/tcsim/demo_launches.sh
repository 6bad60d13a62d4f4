#!/usr/bin/env bash
# The demo's second part (scripts/demo): tcsim's launches-8 replayed with a state file and
# scored by tools/compare-truth. The touchpoint must be estimated and the table must learn, or
# the demo shows a person nothing of them; the scores must be finite and plausible.
# usage: demo_launches.sh TCESTD TCSIM SOURCE_DIR
set -euo pipefail
tcestd=$1 tcsim=$2 src=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$tcsim" --scenario "$src/tools/tcsim/scenarios/launches-8.yaml" --seed 1 \
  --config "$src/config/examples/example_4wd.yaml" --out "$tmp/d.log" --truth "$tmp/t.csv" >/dev/null
"$tcestd" replay "$tmp/d.log" -c "$src/config/examples/example_4wd_calibrated.yaml" \
  --state "$tmp/s.state" --quiet --csv "$tmp/e.csv"
[ -s "$tmp/s.state" ] || { echo "no state file written"; exit 1; }
/usr/bin/python3 "$src/tools/compare-truth" "$tmp/e.csv" "$tmp/t.csv" | tee "$tmp/score.txt"
# x_ct within 10 % of the truth on average, mu within 25 %: wide bounds, a broken stage fails.
xct=$(sed -n 's/^  x_ct  *: mean error [-+0-9.]* um (\([-+0-9.]*\) % of.*/\1/p' "$tmp/score.txt")
mu=$(sed -n 's/^  mu table  *: mean error \([-+0-9.]*\) %.*/\1/p' "$tmp/score.txt")
echo "x_ct mean error ${xct:-none} %, mu mean error ${mu:-none} %"
awk -v x="${xct:-nan}" -v m="${mu:-nan}" 'BEGIN { exit (x != "nan" && m != "nan" && x + 0 > -10 &&
  x + 0 < 10 && m + 0 > -25 && m + 0 < 25) ? 0 : 1 }' ||
  { echo "x_ct or the mu table not estimated, or off by more than 10 % / 25 %"; exit 1; }
