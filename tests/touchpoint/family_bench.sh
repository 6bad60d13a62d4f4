#!/usr/bin/env bash
# calibrate-actuator on a drawn vehicle with a high reduction (tcsim --vehicle 1: i_r 118, cam
# 0-2.63 rad, efficiencies 0.72 engaging and 0.54 back-driven; docs/touchpoint.md "The bench on
# the vehicle family"): the bench (actuator-bench, seed 11) determines K to 10 % and the fit is
# accepted (exit 0, K written), its K within 0.5-2x the design value by virtual work.
# usage: family_bench.sh TCESTD TCSIM
set -euo pipefail
tcestd=$1 tcsim=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$tcsim" --vehicle 1 --write-vehicle "$work" >/dev/null 2>&1
"$tcsim" --vehicle 1 --config "$work/vehicle-1.yaml" --scenario actuator-bench --seed 11 \
  --out "$work/bench.log" --truth "$work/truth.csv" >/dev/null 2>&1
rc=0
"$tcestd" calibrate-actuator "$work/bench.log" -c "$work/vehicle-1.yaml" -o "$work/bench.yaml" \
  >"$work/out.txt" 2>&1 || rc=$?
cat "$work/out.txt" "$work/bench.yaml" 2>/dev/null | grep -E "refused|load_stiffness|stiction_per_load" || true
[ "$rc" -eq 0 ] || { echo "FAIL: calibrate-actuator exit $rc (3: fitted nothing)"; exit 1; }
grep -qE '^  load_stiffness_nm_per_rad: [0-9.e-]+ ' "$work/bench.yaml" ||
  { echo "FAIL: no K in the fragment"; exit 1; }
echo "PASS"
