#!/usr/bin/env bash
# The command line as a user meets it: exit codes and one-line `file:line:col:` errors.
set -euo pipefail
tcestd=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cfg=$src/config/examples/example_4wd.yaml
fail() { echo "FAIL: $*" >&2; exit 1; }

# A valid configuration passes check-config with exit 0.
"$tcestd" check-config "$cfg" >/dev/null || fail "example config rejected"

# A bad one exits 2, one line per error, naming file:line:col; nothing else runs.
sed 's/  mass_kg: 2949/  mass_kg: -5/; s/  rolling_a: 0.0136/  rolling_aa: 0.0136/' "$cfg" >"$work/bad.yaml"
cp "$src/config/examples/example_4wd.dbc" "$work/"
set +e
"$tcestd" check-config "$work/bad.yaml" 2>"$work/err.txt"
rc=$?
set -e
[ $rc -eq 2 ] || fail "check-config exit $rc, expected 2"
[ "$(wc -l <"$work/err.txt")" -eq 2 ] || fail "expected 2 error lines: $(cat "$work/err.txt")"
grep -qE "^$work/bad.yaml:[0-9]+:[0-9]+: expected a positive number for 'vehicle.mass_kg'" "$work/err.txt" || fail "mass error: $(cat "$work/err.txt")"
grep -qE "^$work/bad.yaml:[0-9]+:3: unknown key 'rolling_aa' in 'vehicle'" "$work/err.txt" || fail "unknown key error"

# replay refuses to start with a bad configuration, and writes nothing.
set +e
"$tcestd" replay "$src/tests/data/golden/short.log" -c "$work/bad.yaml" --csv "$work/never.csv" 2>/dev/null
rc=$?
set -e
[ $rc -eq 2 ] || fail "replay with bad config exit $rc"
[ ! -e "$work/never.csv" ] || fail "replay wrote output with a bad configuration"

# A malformed log line stops the replay with file:line:col: reason ...
head -100 "$src/tests/data/golden/short.log" >"$work/bad.log"
echo "(1765000000.500000) can0 0B0#00112" >>"$work/bad.log"
echo "DROPCOUNT: 3" >>"$work/bad.log"
sed -n '101,200p' "$src/tests/data/golden/short.log" >>"$work/bad.log"
echo "(1765000000.900000) can0 0B0 00" >>"$work/bad.log"
set +e
"$tcestd" replay "$work/bad.log" -c "$cfg" --quiet --csv "$work/stop.csv" 2>"$work/err.txt"
rc=$?
set -e
[ $rc -eq 1 ] || fail "bad line: exit $rc, expected 1"
grep -qE "^$work/bad.log:101:[0-9]+: expected an even number of hex data digits" "$work/err.txt" || fail "bad line message: $(cat "$work/err.txt")"

# ... or, with --skip-bad-lines, is counted and reported at the end.
"$tcestd" replay "$work/bad.log" -c "$cfg" --skip-bad-lines --csv "$work/skip.csv" >"$work/out.txt" 2>"$work/err.txt"
grep -q "2 BAD LINES skipped" "$work/out.txt" || fail "skip summary: $(cat "$work/out.txt")"
grep -q "bad.log:203:26: expected .#. after the CAN identifier" "$work/out.txt" || fail "second bad line not named"
grep -q "1 lines without a frame" "$work/out.txt" || fail "DROPCOUNT line not counted as skipped"
grep -q "2 bad log lines skipped" "$work/err.txt" || fail "stderr count"

# dbc prints a DBC that names the output frames with the configured identifiers.
"$tcestd" dbc -c "$cfg" >"$work/out.dbc"
grep -q "^BO_ 1696 TCESTD_TORQUE: 8 TCESTD" "$work/out.dbc" || fail "dbc output: $(head -20 "$work/out.dbc")"
grep -q "SG_ TcTorqueFront : 0|16@1- (0.25,0)" "$work/out.dbc" || fail "dbc signal"
grep -q "^BO_ 1700 TCESTD_BUS: 8 TCESTD" "$work/out.dbc" || fail "dbc: no BUS frame at base_id + 4"
grep -q "SG_ TcBusState : 0|4@1+ (1,0)" "$work/out.dbc" || fail "dbc: TcBusState"

# Unknown commands and options are usage errors.
set +e
"$tcestd" frobnicate 2>/dev/null; [ $? -eq 2 ] || fail "unknown command"
"$tcestd" replay x.log -c "$cfg" --bogus 2>/dev/null; [ $? -eq 2 ] || fail "unknown option"
"$tcestd" replay /nonexistent.log -c "$cfg" --quiet 2>"$work/err.txt"; [ $? -eq 1 ] || fail "missing log"
set -e
grep -q "/nonexistent.log: cannot read" "$work/err.txt" || fail "missing log message"
# calibrate-actuator refuses, exit 3 and the reason, on a drive that does not step the clutch
# at rest (the bench fit itself is tested in test_touchpoint); no -c is a usage error.
set +e
"$tcestd" calibrate-actuator "$src/tests/data/golden/short.log" -c "$cfg" >"$work/act.yaml"
rc=$?
"$tcestd" calibrate-actuator "$src/tests/data/golden/short.log" 2>/dev/null
rc2=$?
set -e
[ $rc -eq 3 ] || fail "calibrate-actuator on a drive without steps: exit $rc (3: nothing fitted)"
grep -q "^# actuator.load_stiffness_nm_per_rad refused: .* cam spread" "$work/act.yaml" || fail "calibrate-actuator refusal: $(cat "$work/act.yaml")"
[ $rc2 -eq 2 ] || fail "calibrate-actuator without -c: exit $rc2"

# calibrate on a steady-speed run: radii fitted, the acceleration terms refused with a reason.
ford=$src/../shared/data/real/ford_fusion_2017/acc_on_going_at_60km_per_hour.candump
"$tcestd" calibrate "$ford" -c "$src/config/vehicles/ford_fusion_2017.yaml" \
  --speed-ref BrakeSysFeatures.Veh_V_ActlBrk >"$work/frag.yaml"
grep -qE "^  undeformed_radius_rear_m: 0\.32" "$work/frag.yaml" || fail "calibrate radius: $(cat "$work/frag.yaml")"
grep -q "not fitted: estimators.radius_compensation.n_r1..3: the data do not excite them" "$work/frag.yaml" || fail "calibrate refusal"
set +e
"$tcestd" calibrate "$ford" -c "$src/config/vehicles/ford_fusion_2017.yaml" --speed-ref NoSuch.Signal 2>"$work/err.txt"
rc=$?
set -e
[ $rc -eq 2 ] || fail "calibrate with an unknown reference: exit $rc"
grep -q "message 'NoSuch' not found" "$work/err.txt" || fail "calibrate reference error: $(cat "$work/err.txt")"
# Message integrity: check-config names what each checked message carries, `tcestd dbc`
# declares TCESTD_INTEGRITY only for a configuration that checks messages, and a bad entry
# stops at file:line:col with exit 2.
rav4=$src/config/vehicles/toyota_rav4_2017.yaml
"$tcestd" check-config "$rav4" >"$work/check.txt" 2>/dev/null
grep -q "integrity of SPEED (0xB4): sum$" "$work/check.txt" || fail "check-config integrity: $(cat "$work/check.txt")"
"$tcestd" dbc -c "$rav4" >"$work/rav4.dbc"
grep -q "^BO_ 1703 TCESTD_INTEGRITY: 8 TCESTD" "$work/rav4.dbc" || fail "dbc without TCESTD_INTEGRITY"
"$tcestd" dbc -c "$src/config/examples/example_4wd.yaml" >"$work/example.dbc"
! grep -q TCESTD_INTEGRITY "$work/example.dbc" || fail "TCESTD_INTEGRITY without integrity"
sed 's/algorithm: sum, signal: CHECKSUM/algorithm: crc99, signal: CHECKSUM/' "$rav4" >"$work/bad-integrity.yaml"
sed -i "s|\.\./\.\./\.\./shared|$src/../shared|g" "$work/bad-integrity.yaml"
set +e
"$tcestd" check-config "$work/bad-integrity.yaml" 2>"$work/err.txt"
rc=$?
set -e
[ $rc -eq 2 ] || fail "check-config with an unknown algorithm: exit $rc"
grep -q "bad-integrity.yaml:[0-9]*:[0-9]*: expected one of sum | xor | crc8_sae_j1850 | crc8_h2f | crc16_ccitt for 'integrity\[2\].checksum.algorithm', got 'crc99'" "$work/err.txt" || fail "unknown algorithm: $(cat "$work/err.txt")"
echo "cli: all checks passed"
