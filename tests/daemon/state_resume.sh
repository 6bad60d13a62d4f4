#!/usr/bin/env bash
# Stop and resume: a replay of a drive stopped between two launches (the vehicle at rest, the
# clutch open, the table already taught) and resumed from its learned-state file ends with the same table
# as one uninterrupted replay. Also: a corrupt state file is moved aside and reported, and
# tcestd run refuses a state directory others may write.
set -euo pipefail
tcestd=$1 tcsim=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The example configuration (its Table 2.1 trigger fires on tcsim's engagements, see
# docs/touchpoint.md), with the DBC path made absolute for the copy.
cfg=$work/vehicle.yaml
sed -e "s|^dbc: *\(.*\)|dbc: $src/config/examples/\1|" "$src/config/examples/example_4wd.yaml" >"$cfg"
sed 's/^repeat: 60/repeat: 6/; s/^name: wear-50/name: wear-6/' \
  "$src/tools/tcsim/scenarios/wear-50.yaml" >"$work/wear-6.yaml"
"$tcsim" --scenario "$work/wear-6.yaml" --seed 1 --config "$src/config/examples/example_4wd.yaml" --out "$work/drive.log" >/dev/null
# Split at the middle of the third launch's rest (the 10 s stop segment ends each launch):
# the launch cycle is 1.5 + 6 + 3 + 3 s and a stop of a few seconds.
first=$(head -1 "$work/drive.log" | sed 's/^(\([0-9.]*\)).*/\1/')
"$tcestd" replay "$work/drive.log" -c "$cfg" --quiet --csv "$work/full.csv" --state "$work/full.state"
# The split: the first tick, after the table has first learned (column 29, table_flags bit 0)
# and a second has passed, where the clutch is open and the car stands still.
split_t=$(awk -F, -v t0="$first" 'NR > 1 && !learned && $29 % 2 == 1 { learned = $1 }
  NR > 1 && learned && $1 - learned > 1 && $12 == 1 && ($9 == "nan" || $9 < 0.05) { print $1 - t0; exit }' "$work/full.csv")
[ -n "$split_t" ]
awk -v t="$(echo "$first + $split_t" | bc -l)" '{ s = substr($1, 2, length($1) - 2); if (s + 0 < t + 0) print > "'"$work/a.log"'"; else print > "'"$work/b.log"'" }' "$work/drive.log"
"$tcestd" replay "$work/a.log" -c "$cfg" --state "$work/resumed.state" --csv "$work/a.csv" >"$work/a.txt"
# The table has learned before the stop, so the file carries something to resume from.
grep '^  table' "$work/a.txt" | grep -qv '; 0 updates'
echo "stopped:       $(grep '^  table' "$work/a.txt")"
"$tcestd" replay "$work/b.log" -c "$cfg" --state "$work/resumed.state" --csv "$work/b.csv" >"$work/b.txt"
grep -q "learned state restored" "$work/b.txt"
# The table must have learned something, or the equality says nothing.
grep '^  table' "$work/b.txt" | grep -qv '; 0 updates' 
"$tcestd" replay "$work/drive.log" -c "$cfg" >"$work/full.txt"
full=$(grep '^  table' "$work/full.txt")
resumed=$(grep '^  table' "$work/b.txt")
echo "uninterrupted: $full"
echo "resumed:       $resumed"
[ "$full" = "$resumed" ]
# Row for row, as the CSV prints them: the stopped part equals the uninterrupted replay's
# first rows entirely, and the resumed part its last rows in every touchpoint estimate
# (x_ct, x_0, x_ct in volts, its SD: columns 2, 3, 17, 18) and every table output (mu_table,
# its SD, the table and fused torques and their SDs: 22-27), from the first row on.
rows_a=$(($(wc -l <"$work/a.csv") - 1))
cmp <(head -n $((rows_a + 1)) "$work/full.csv") "$work/a.csv"
rows_b=$(($(wc -l <"$work/b.csv") - 1))
# One tick falls between the two: the first replay ends at its last frame, and the tick due
# after it comes before the second replay's first tick (its time column shows the alignment).
[ $((rows_a + 1 + rows_b + 1)) -eq "$(wc -l <"$work/full.csv")" ]
cols=1,2,3,17,18,22,23,24,25,26,27
cmp <(tail -n "$rows_b" "$work/full.csv" | cut -d, -f$cols) <(tail -n +2 "$work/b.csv" | cut -d, -f$cols)
# Not bit for bit, and not every column: a resumed replay starts with an empty input table
# (its first tick has no actuator sample yet, so the touchpoint stage restarts its filters
# G_u, G_d of (2.21) as after any gap, whatever the file held), and the tire-radius, vehicle
# speed and direct-mu estimators restart too: for the first 500 rows (5 s) the radii, the held
# mu_c, the status bits and the touchpoint flags differ; after that every column is equal as
# printed, while theta and the table's nodes differ in their last bits (docs/friction.md).
diff <(tail -n "$rows_b" "$work/full.csv" | tail -n +501) <(tail -n +2 "$work/b.csv" | tail -n +501) >/dev/null
# A corrupt file: moved aside, reported, defaults used, the bad copy kept.
printf 'garbage' >"$work/bad.state"
"$tcestd" replay "$work/a.log" -c "$cfg" --quiet --state "$work/bad.state" 2>"$work/err.txt"
grep -q "moved aside" "$work/err.txt"
ls "$work"/bad.state.bad-* >/dev/null
# tcestd run refuses a state directory others may write (--state-dir or $STATE_DIRECTORY),
# with exit code 2, before it opens a socket (a refusal missed would wait for can0 instead).
mkdir -m 1777 "$work/open"
rc=0 rc_env=0
timeout 20 "$tcestd" run -c "$cfg" --state-dir "$work/open" 2>"$work/run.err" || rc=$?
STATE_DIRECTORY="$work/open" timeout 20 "$tcestd" run -c "$cfg" 2>"$work/run-env.err" || rc_env=$?
[ "$rc" -eq 2 ] && [ "$rc_env" -eq 2 ]
why="$work/open: group- or world-writable (mode 1777): a learned-state folder must be writable by its owner only; chmod go-w $work/open or choose another folder"
grep -qF "$why" "$work/run.err"
grep -qF "$why" "$work/run-env.err"
echo "state resume: the same table, touchpoint and table outputs after stop and resume at t = $split_t s"
