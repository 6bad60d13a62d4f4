#!/usr/bin/env bash
# tcsim end to end: a drive read back frame for frame by the project's reader and by python-can
# (Debian's python3-can), determinism per seed, bad scenario input (file:line:col, exit 2), and
# the drive replayed by tcestd and scored by tools/compare-truth against its truth file.
# usage: readback.sh TCSIM LOGDUMP TCESTD SOURCE_DIR
set -euo pipefail
tcsim=$1 dump=$2 tcestd=$3 src=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cfg=$src/config/examples/example_4wd.yaml

"$tcsim" --scenario launch-slip --seed 7 --config "$cfg" --out "$tmp/a.log" --truth "$tmp/a.csv" 2>/dev/null
"$dump" "$tmp/a.log" > "$tmp/ours.txt"
/usr/bin/python3 "$src/tests/tcsim/readback.py" "$tmp/a.log" > "$tmp/theirs.txt"
frames=$(wc -l < "$tmp/a.log")
[ "$(wc -l < "$tmp/ours.txt")" -eq "$frames" ] || { echo "project reader: frame count differs"; exit 1; }
[ "$frames" -gt 5000 ] || { echo "too few frames: $frames"; exit 1; }
cmp "$tmp/ours.txt" "$tmp/theirs.txt" || { diff "$tmp/ours.txt" "$tmp/theirs.txt" | head; exit 1; }
echo "readback: $frames frames identical in both readers"

"$tcsim" --scenario launch-slip --seed 7 --config "$cfg" --out "$tmp/b.log" --truth "$tmp/b.csv" 2>/dev/null
cmp "$tmp/a.log" "$tmp/b.log" && cmp "$tmp/a.csv" "$tmp/b.csv"
"$tcsim" --scenario launch-slip --seed 8 --config "$cfg" --out "$tmp/c.log" 2>/dev/null
! cmp -s "$tmp/a.log" "$tmp/c.log" || { echo "seed does not change the log"; exit 1; }

printf 'name: bad\nsegments:\n  - {duration_s: 2, clutch: sometimes}\n' > "$tmp/bad.yaml"
set +e
"$tcsim" --scenario "$tmp/bad.yaml" --config "$cfg" --out "$tmp/x.log" 2> "$tmp/err.txt"
rc=$?
set -e
[ $rc -eq 2 ] || { echo "bad scenario: exit $rc, expected 2"; exit 1; }
grep -q "bad.yaml:3:29: expected 'open', 'lock' or a torque request" "$tmp/err.txt" || { cat "$tmp/err.txt"; exit 1; }
set +e
"$tcsim" --scenario no-such-scenario --config "$cfg" --out "$tmp/x.log" 2>/dev/null; rc=$?
set -e
[ $rc -eq 2 ] || { echo "unknown scenario: exit $rc, expected 2"; exit 1; }

"$tcestd" replay "$tmp/a.log" -c "$cfg" --quiet --csv "$tmp/est.csv"
/usr/bin/python3 "$src/tools/compare-truth" "$tmp/est.csv" "$tmp/a.csv" > "$tmp/score.txt"
cat "$tmp/score.txt"
joined=$(sed -n 's/.*(\([0-9]*\) ticks joined.*/\1/p' "$tmp/score.txt")
[ "${joined:-0}" -gt 1500 ] || { echo "compare-truth joined only ${joined:-0} ticks"; exit 1; }
grep -q "T_f slip" "$tmp/score.txt"
