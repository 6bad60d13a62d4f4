#!/usr/bin/env bash
# The home-stop check on a family vehicle (tuning vehicle 3, docs/touchpoint.md "Cam sensor
# drift"): calibrate-actuator learns home_stop_v from the bench run's end-stop learn; a drive
# that starts with the cam sensor 0.12 V high (cam-drift-keyon) is flagged in the health bits
# (status bit 15) within its first seconds, and the same drive without the drift never is.
# usage: cam_drift_flag.sh TCESTD TCSIM SRC
set -euo pipefail
tcestd=$1 tcsim=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
v=3
"$tcsim" --vehicle $v --write-vehicle "$work" >/dev/null 2>&1
cfg=$work/vehicle-$v.yaml
"$tcsim" --vehicle $v --config "$cfg" --scenario actuator-bench --seed 11 \
  --out "$work/bench.log" >/dev/null 2>&1
"$tcestd" calibrate-actuator "$work/bench.log" -c "$cfg" >"$work/frag.yaml" 2>"$work/err.txt" || true
home=$(sed -n 's/^    home_stop_v: \([-0-9.]*\) .*/\1/p' "$work/frag.yaml")
[ -n "$home" ] || fail "calibrate-actuator wrote no home_stop_v: $(cat "$work/frag.yaml" "$work/err.txt")"
printf 'base: vehicle-%s.yaml\nestimators:\n  cam_reference:\n    home_stop_v: %s\n' \
  "$v" "$home" >"$work/home.yaml"
sed 's/cam_drift_v: 0.12/cam_drift_v: 0.0/' "$src/tools/tcsim/scenarios/cam-drift-keyon.yaml" \
  >"$work/keyon-clean.yaml"
for case in drift clean; do
  scen=cam-drift-keyon
  [ $case = clean ] && scen=$work/keyon-clean.yaml
  "$tcsim" --vehicle $v --config "$cfg" --scenario "$scen" --seed 2 \
    --out "$work/$case.log" >/dev/null 2>&1
  "$tcestd" replay "$work/$case.log" -c "$work/home.yaml" --quiet --csv "$work/$case.csv"
done
/usr/bin/python3 - "$work/drift.csv" "$work/clean.csv" <<'PY'
import csv, sys
def flagged(path):
    rows = list(csv.DictReader(open(path)))
    t0 = float(rows[0]["t_s"])
    hits = [float(r["t_s"]) - t0 for r in rows if int(r["status_bits"]) & 0x8000]
    return len(rows), hits
n, hits = flagged(sys.argv[1])
if not hits: sys.exit("FAIL: the 0.12 V drift was never flagged (%d ticks)" % n)
if hits[0] > 5.0: sys.exit("FAIL: flagged only %.2f s after key-on" % hits[0])
if len(hits) < 0.9 * (n - hits[0] * 100): sys.exit("FAIL: the flag did not stay for the drive")
n2, hits2 = flagged(sys.argv[2])
if hits2: sys.exit("FAIL: %d ticks flagged on the drive without drift (first %.2f s)" % (len(hits2), hits2[0]))
print("flagged from %.2f s on the drift drive (%d of %d ticks); none of %d without" % (hits[0], len(hits), n, n2))
PY
echo "PASS"
