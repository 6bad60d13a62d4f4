#!/usr/bin/env bash
# The converter characteristic (docs/torque.md, "The converter characteristic"): on a tcsim
# drive whose bus has no torque-ratio signal but the engine and turbine speeds and the lock-up
# bit, T_to from vehicle.converter and the gear is much closer to tcsim's true T_to in the
# launches than the gear's ratio alone (RMS below 0.6 times), also with the turbine speed
# from the rear wheels; the TCM's torque_ratio on the same drive is printed beside them.
# usage: converter_torque.sh TCESTD TCSIM SOURCE_DIR
set -euo pipefail
tcestd=$1 tcsim=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
gears='  gear_ratios: [4.70, 2.99, 2.15, 1.77, 1.52, 1.28, 1.00, 0.85]'
# The drive's bus carries both: the TCM's torque ratio and TRANS_SPEEDS (example_4wd.dbc).
sed -e "s|^dbc: example_4wd.dbc|dbc: $src/config/examples/example_4wd.dbc|" \
    -e 's|^  torque_ratio: {message: ENGINE, signal: TORQUE_RATIO}$|&\
  engine_speed: {message: TRANS_SPEEDS, signal: ENG_SPEED}\
  turbine_speed: {message: TRANS_SPEEDS, signal: TURBINE_SPEED}\
  converter_locked: {message: TRANS_SPEEDS, signal: TCC_LOCKED}|' \
    "$src/config/examples/example_4wd.yaml" >ratio.yaml
grep -q '^  converter_locked: {message: TRANS_SPEEDS' ratio.yaml
grep -qF "$gears" ratio.yaml
sed 's|^  torque_ratio: {message: ENGINE, signal: TORQUE_RATIO}$|  torque_ratio: absent|' \
  ratio.yaml >gear.yaml
grep -q '^  torque_ratio: absent$' gear.yaml
# tcsim's converter map of vehicle 0 (tools/tcsim/include/tcestd/tcsim/params.hpp) as design data.
awk -v g="$gears" '{ print } index($0, g) == 1 {
  print "  converter:"
  print "    speed_ratio: [0, 0.5, 0.8, 0.9, 1.0]"
  print "    torque_ratio: [2.05, 1.55, 1.12, 1.0, 1.0]" }' gear.yaml >conv.yaml
sed 's|^  turbine_speed: .*|  turbine_speed: absent|' conv.yaml >wheels.yaml
"$tcestd" check-config conv.yaml >/dev/null
"$tcsim" --scenario launches-8 --seed 1 --config ratio.yaml --out d.log --truth t.csv >/dev/null 2>&1
for c in conv gear wheels ratio; do "$tcestd" replay d.log -c $c.yaml --quiet --csv $c.csv; done
/usr/bin/python3 - <<'PY'
import csv, math, sys
truth = {r["t_s"]: r for r in csv.DictReader(open("t.csv"))}
runs = {c: list(csv.DictReader(open(c + ".csv"))) for c in ("conv", "gear", "wheels", "ratio")}
assert len(set(len(r) for r in runs.values())) == 1, "the replays differ in ticks"
def launch(t):  # pulling away in first or second gear, the converter multiplying
    return float(t["v_mps"]) < 8.0 and int(t["gear"]) in (1, 2) and float(t["t_to_nm"]) > 300.0
def score(rows, sel):
    err = [float(r["t_to_nm"]) - float(truth[r["t_s"]]["t_to_nm"]) for r in rows
           if r["t_s"] in truth and sel(truth[r["t_s"]]) and r["t_to_nm"] != "nan"]
    ref = [float(truth[r["t_s"]]["t_to_nm"]) for r in rows if r["t_s"] in truth and sel(truth[r["t_s"]])]
    rms = math.sqrt(sum(e * e for e in err) / len(err)) if err else float("nan")
    mean = sum(err) / len(err) if err else float("nan")
    return len(err), len(ref), rms, mean, math.sqrt(sum(x * x for x in ref) / len(ref))
bit = 1 << 14
ok = True
for name, sel in (("launches", launch), ("all moving ticks", lambda t: float(t["v_mps"]) > 0.5)):
    figs = {c: score(runs[c], sel) for c in runs}
    n, nref, _, _, rms_ref = figs["conv"]
    print(f"T_to against tcsim's truth, {name} ({n} ticks scored of {nref}, truth RMS {rms_ref:.0f} N*m):")
    for c, label in (("conv", "characteristic, turbine speed from the bus"),
                     ("wheels", "characteristic, turbine speed from the rear wheels"),
                     ("gear", "gear ratio alone"),
                     ("ratio", "the TCM's torque_ratio signal (reference)")):
        k, _, rms, mean, _ = figs[c]
        print(f"  {label:52s} RMS {rms:7.1f} N*m ({100 * rms / rms_ref:5.1f} %), mean {mean:+7.1f} N*m")
    if name == "launches":
        ok &= n > 200 and figs["conv"][2] < 0.6 * figs["gear"][2] and figs["wheels"][2] < 0.6 * figs["gear"][2]
        ok &= figs["gear"][0] == n and figs["wheels"][0] == n
flagged = sum(1 for r in runs["conv"] if int(r["status_bits"]) & bit)
flagged_gear = sum(1 for r in runs["gear"] if int(r["status_bits"]) & bit)
print(f"status bit 14 on {flagged} of {len(runs['conv'])} ticks with the characteristic, {flagged_gear} without")
ok &= flagged > 0 and flagged_gear == 0
sys.exit(0 if ok else 1)
PY
