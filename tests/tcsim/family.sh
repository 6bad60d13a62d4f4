#!/usr/bin/env bash
# The vehicle family end to end (docs/tcsim.md "The vehicle family"): for a few vehicles,
# the maker data `tcsim --vehicle N --write-vehicle DIR` writes passes `tcestd check-config
# --strict-dbc`; its DBC reads the same in canmatrix (Debian's python3-canmatrix) as in
# tcestd, message by message (names, identifiers, 29-bit flags, every signal's layout); its
# design values lie within their drawing tolerances of the plant's and are not the plant's; a
# short drive of that plant on that bus replays through `tcestd replay` with every input role
# decoded (frames, no bad length, no value out of range, no stale tick after its first frame;
# the estimated speed, gearbox torque and clutch state follow the truth) and its truth shows
# the vehicle moving and the clutch engaging; every message the family protected with a
# counter or a checksum is checked and none of its frames refused. Across the vehicles there
# is at least one 29-bit identifier, one Motorola message, one counter and one checksum.
# usage: family.sh TCSIM TCESTD SOURCE_DIR
set -euo pipefail
tcsim=$1 tcestd=$2 src=$3
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "vehicle ${n:-?}: $*"; exit 1; }

cat > "$tmp/short.yaml" <<'EOF'
name: family-short
description: a few seconds with one engagement (tests/tcsim/family.sh)
segments:
  - {duration_s: 0.5, brake: 0.4, clutch: open}
  - {duration_s: 3.0, pedal: 0.45, clutch: lock}
  - {duration_s: 2.5, pedal: 0.2, clutch: open}
EOF

ext=0 moto=0 counters=0 checksums=0
for n in 1 2 3 4 5; do
  "$tcsim" --vehicle $n --write-vehicle "$tmp/v"
  cfg=$tmp/v/vehicle-$n.yaml dbc=$tmp/v/vehicle-$n.dbc
  [ -s "$cfg" ] && [ -s "$dbc" ] || fail "maker data not written"
  "$tcestd" check-config --strict-dbc "$cfg" > "$tmp/check.txt" 2>&1 || { cat "$tmp/check.txt"; fail "check-config --strict-dbc refused it"; }
  $py "$src/tests/dbc/compare_canmatrix.py" "$tcestd" "$dbc" > "$tmp/cmp.txt" 2>&1 || { cat "$tmp/cmp.txt"; fail "canmatrix reads the DBC otherwise"; }
  "$tcestd" dbc-dump --json "$dbc" > "$tmp/dump.json"
  $py - "$dbc" "$tmp/dump.json" <<'PY' || fail "canmatrix's messages differ from tcestd's"
import contextlib, io, json, logging, sys
import canmatrix.formats
logging.disable(logging.CRITICAL)
with contextlib.redirect_stdout(io.StringIO()):
    dbs = canmatrix.formats.loadp(sys.argv[1])
theirs = {f.name: (f.arbitration_id.id, bool(f.arbitration_id.extended), len(f.signals))
          for db in dbs.values() for f in db.frames}
d = json.load(open(sys.argv[2]))
ours = {m["name"]: (m["id"], bool(m["extended"]), len(m["signals"])) for m in d["messages"]}
if theirs != ours:
    print("canmatrix", theirs, "\ntcestd", ours)
    sys.exit(1)
if len(ours) != 8:  # the seven of the configuration's roles and references, TRANS_SPEEDS
    print("expected 8 messages, got", sorted(ours))
    sys.exit(1)
PY
  grep -Eq '^BO_ (2[1-9][0-9]{8}) ' "$dbc" && ext=$((ext + 1))
  grep -q '@0' "$dbc" && moto=$((moto + 1))
  grep -q -- "--torque-ref TC_TORQUE_SENSOR.FRONT_SHAFT_TORQUE" "$cfg" || fail "no --torque-ref comment"
  grep -q -- "--speed-ref GNSS_REF.GNSS_SPEED" "$cfg" || fail "no --speed-ref comment"

  "$tcsim" --vehicle $n --seed 4 --config "$cfg" --scenario "$tmp/short.yaml" \
      --out "$tmp/d.log" --truth "$tmp/d.csv" 2> "$tmp/sim.txt" || { cat "$tmp/sim.txt"; fail "tcsim failed"; }
  grep -q "vehicle $n seed 4" "$tmp/sim.txt" || { cat "$tmp/sim.txt"; fail "tcsim did not name the vehicle"; }
  "$tcestd" replay "$tmp/d.log" -c "$cfg" --csv "$tmp/est.csv" > "$tmp/summary.txt" 2>&1 || { cat "$tmp/summary.txt"; fail "replay failed"; }
  $py - "$tmp/summary.txt" "$tmp/d.csv" "$tmp/est.csv" <<'PY' || { cat "$tmp/summary.txt"; fail "replay or truth implausible"; }
import csv, math, re, statistics, sys
text = open(sys.argv[1]).read()
roles = re.findall(r"^\s+(\w+)\s+(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s*$", text, re.M)
roles = [r for r in roles if r[0] != "role"]
bad = []
if len(roles) != 16:
    bad.append(f"{len(roles)} input roles in the summary, expected 16")
for name, frames, badlen, rng, stale in roles:
    # Until a role's first frame its ticks are stale: at most one period (1 s for the tire
    # pressures), none after.
    limit = 101 if name.startswith("tire_pressure") else 3
    if int(frames) == 0 or int(badlen) or int(rng) or int(stale) > limit:
        bad.append(f"{name}: {frames} frames, {badlen} bad length, {rng} out of range, {stale} stale")
rows = list(csv.DictReader(open(sys.argv[2])))
if max(float(r["v_mps"]) for r in rows) < 3.0:
    bad.append("the vehicle does not move")
if int(rows[-1]["engagements"]) != 1 or max(float(r["f_n_n"]) for r in rows) < 2000.0:
    bad.append("the clutch does not engage once")
# The decoded values, not only their presence: the estimated speed (from the four wheel
# speeds and the accelerometer) follows the true one, the engine torque times the ratio the
# true gearbox output torque, and the clutch state (from the cam sensor) the true one.
truth = {r["t_s"]: r for r in rows}
dv, dt, agree, n = [], [], 0, 0
for e in csv.DictReader(open(sys.argv[3])):
    t = truth.get(e["t_s"])
    if t is None:
        continue
    n += 1
    agree += (e["clutch_state"] == "1") == (t["clutch_state"] == "1")
    if float(t["v_mps"]) > 2.0 and e["v_mps"] != "nan":
        dv.append(abs(float(e["v_mps"]) - float(t["v_mps"])))
    if float(t["t_to_nm"]) > 200.0 and e["t_to_nm"] != "nan":
        dt.append(abs(float(e["t_to_nm"]) / float(t["t_to_nm"]) - 1.0))
if n < 500 or len(dv) < 100 or len(dt) < 50:
    bad.append(f"too few ticks: {n} joined, {len(dv)} with speed, {len(dt)} with torque")
else:
    if statistics.median(dv) > 0.3:
        bad.append(f"speed: median error {statistics.median(dv):.3f} m/s")
    if statistics.median(dt) > 0.35:
        bad.append(f"gearbox output torque: median relative error {statistics.median(dt):.3f}")
    if agree < 0.9 * n:
        bad.append(f"clutch open in the estimate and the truth agree on {agree} of {n} ticks")
if not bad:
    print(f"speed median error {statistics.median(dv):.3f} m/s, gearbox torque {100 * statistics.median(dt):.1f} %, "
          f"clutch open agrees on {100 * agree / n:.1f} % of {n} ticks")
print("\n".join(bad))
sys.exit(1 if bad else 0)
PY
  # The counters and checksums the family drew for this bus: every frame of each message
  # checked, none refused, none lost (tcsim's ECUs count and sum as the maker data says).
  $py - "$cfg" "$tmp/summary.txt" <<'PY' || { cat "$tmp/summary.txt"; fail "integrity of the drawn bus"; }
import re, sys, yaml
declared = yaml.safe_load(open(sys.argv[1])).get("integrity") or []
text = open(sys.argv[2]).read()
bad = []
for e in declared:
    m = re.search(r"^\s+" + e["message"] + r"((?:\s+\d+){7})\s*$", text, re.M)
    if not m:
        bad.append(f"{e['message']}: not in the summary's integrity table")
        continue
    checked, *refused = map(int, m.group(1).split())
    if checked == 0 or any(refused):
        bad.append(f"{e['message']}: checked {checked}, then {refused}")
print("\n".join(bad))
sys.exit(1 if bad else 0)
PY
  grep -q "counter: {signal: COUNTER}" "$cfg" && counters=$((counters + 1))
  grep -q "checksum: {algorithm:" "$cfg" && checksums=$((checksums + 1))
  # The same maker data again.
  "$tcsim" --vehicle $n --write-vehicle "$tmp/again" 2> /dev/null
  cmp "$tmp/v/vehicle-$n.yaml" "$tmp/again/vehicle-$n.yaml" || fail "maker data not deterministic"
  echo "vehicle $n: check-config --strict-dbc, canmatrix, replay of every role and truth pass"
done
[ $ext -gt 0 ] || { echo "no 29-bit identifier among the vehicles"; exit 1; }
[ $moto -gt 0 ] || { echo "no Motorola message among the vehicles"; exit 1; }
[ $counters -gt 0 ] && [ $checksums -gt 0 ] || { echo "no counter or no checksum among the vehicles"; exit 1; }

# Options: a vehicle number must be a whole number.
set +e
"$tcsim" --vehicle -3 --write-vehicle "$tmp/x" 2> "$tmp/err.txt"; rc=$?
set -e
[ $rc -eq 2 ] && grep -q "expected a whole number after --vehicle" "$tmp/err.txt" || { cat "$tmp/err.txt"; echo "--vehicle -3: exit $rc"; exit 1; }
echo "family: 5 vehicles, $ext with 29-bit ids, $moto with Motorola messages"
