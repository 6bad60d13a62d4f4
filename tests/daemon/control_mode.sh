#!/usr/bin/env bash
# Control mode (docs/touchpoint.md "Control mode"): with the backstepping scheme's `control:
# true` and a clutch position request on the bus, tcestd publishes TCESTD_COMMAND every tick
# at outputs.command_id: the law's voltage, or the not-available value with a reason when it
# refuses. tcsim's launches drive carries its 4WD logic's position request; tcsim's own PID
# drives the plant, so the command is computed open loop here (the closed loop is the unit
# test "control mode: the stage's command tracks ..."). Bad control configurations stop with
# file:line.
set -euo pipefail
tcestd=$1 tcsim=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed -e "s|^dbc: *\(.*\)|dbc: $src/config/examples/\1|" -f "$src/tests/data/control-mode.sed" \
    "$src/config/examples/example_4wd.yaml" >"$work/bench.yaml"
grep -q '^      control: true' "$work/bench.yaml"
grep -q '^    scheme: backstepping' "$work/bench.yaml"
"$tcestd" check-config "$work/bench.yaml" >/dev/null

# The DBC of the outputs lists the command frame at base_id + 6 (0x6A6) by default.
"$tcestd" dbc -c "$work/bench.yaml" >"$work/out.dbc"
grep -q '^BO_ 1702 TCESTD_COMMAND: 8 TCESTD' "$work/out.dbc"
grep -q 'SG_ TcCmdVoltage' "$work/out.dbc"

"$tcsim" --scenario launches-8 --seed 1 --config "$work/bench.yaml" --out "$work/drive.log" >/dev/null
grep -q ' 0C8#' "$work/drive.log"
# Cut the position request out for 2 s in the middle of the drive: the law must refuse there.
awk '{ t = substr($1, 2, length($1) - 2) + 0 } NR == 1 { t0 = t }
     !(index($3, "0C8#") == 1 && t - t0 > 40 && t - t0 < 42) { print }' \
  "$work/drive.log" >"$work/cut.log"
"$tcestd" replay "$work/cut.log" -c "$work/bench.yaml" --quiet --csv "$work/est.csv" --out "$work/est.log"

rows=$(($(wc -l <"$work/est.csv") - 1))
frames=$(wc -l <"$work/est.log")
[ "$frames" -eq $((7 * rows)) ]
cmds=$(grep -c ' 6A6#' "$work/est.log")
[ "$cmds" -eq "$rows" ]

# CSV: issued on most ticks, refused with "no fresh request" (8) inside the cut, never a
# command value on a refused tick, and |u| within the supply voltage.
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { t = $1 + 0; if (NR == 2) t0 = t; v = $(c["command_v"]); f = $(c["command_flags"]) + 0
    issued = f % 2 == 1; stale_req = int(f / 8) % 2 == 1
    if (issued) { n_issued++; if (v == "nan" || v > 12 || v < -12) bad++ }
    else if (v != "nan") bad++
    if (t - t0 > 40.8 && t - t0 < 41.8) { n_cut++; if (issued || !stale_req) bad++ } }
  END { printf "control mode: %d of %d ticks commanded, %d ticks in the cut refused, %d bad\n",
               n_issued, NR - 1, n_cut, bad
        exit (bad == 0 && n_cut >= 90 && n_issued > 0.8 * (NR - 1)) ? 0 : 1 }' "$work/est.csv"

# On the bus the refused ticks carry the not-available raw value 0x8000 in TcCmdVoltage.
awk '{ t = substr($1, 2, length($1) - 2) + 0 } NR == 1 { t0 = t }
  index($3, "6A6#") == 1 && t - t0 > 40.8 && t - t0 < 41.8 { n++; if (substr($3, 5, 4) != "0080") bad++ }
  END { exit (n >= 90 && bad == 0) ? 0 : 1 }' "$work/est.log"

# Configuration errors stop before anything starts, with file:line.
expect_error() {  # $1: config, $2: message fragment
  if "$tcestd" check-config "$1" >"$work/err.txt" 2>&1; then
    echo "expected an error: $2"; exit 1
  fi
  grep -q "$2" "$work/err.txt" || { cat "$work/err.txt"; exit 1; }
  grep -Eq '\.yaml:[0-9]+' "$work/err.txt" || { cat "$work/err.txt"; exit 1; }
}
sed 's/^    scheme: backstepping /    scheme: adaptive /' "$work/bench.yaml" >"$work/e1.yaml"
expect_error "$work/e1.yaml" "needs 'estimators.touchpoint.scheme: backstepping'"
grep -v '^  clutch_position_request:' "$work/bench.yaml" >"$work/e2.yaml"
expect_error "$work/e2.yaml" "needs input 'clutch_position_request'"
sed 's/^\(outputs:\)$/\1\n  command_id: 0x6A2/' "$work/bench.yaml" >"$work/e3.yaml"
grep -q 'command_id: 0x6A2' "$work/e3.yaml"
expect_error "$work/e3.yaml" "lies inside the estimate frames"
sed 's/^\(outputs:\)$/\1\n  command_id: 0x0C8/' "$work/bench.yaml" >"$work/e4.yaml"
expect_error "$work/e4.yaml" "collides with the frame of input 'clutch_position_request'"
echo "control mode: TCESTD_COMMAND on every tick, refused without a request, bad configurations stopped"
