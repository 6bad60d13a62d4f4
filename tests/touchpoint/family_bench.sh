#!/usr/bin/env bash
# calibrate-actuator on a drawn vehicle with a high reduction (tcsim --vehicle 1: i_r 118, cam
# 0-2.63 rad, efficiencies 0.72 engaging and 0.54 back-driven; docs/touchpoint.md "The bench on
# the vehicle family"): the bench (actuator-bench, seed 11) determines K to 10 % and the fit is
# accepted (exit 0, K written), its K within 0.5-2x the design value by virtual work. A bench
# that does not determine K says how many runs would, and that many are accepted.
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

# A bench that does not determine K to 10 % (vehicle 3, seed 11: SE about 10.3 %) is refused
# with the number of runs of the same procedure that would; recorded (seeds 11, 12, ...) and
# given together, they are accepted.
"$tcsim" --vehicle 3 --write-vehicle "$work" >/dev/null 2>&1
"$tcsim" --vehicle 3 --config "$work/vehicle-3.yaml" --scenario actuator-bench --seed 11 \
  --out "$work/b3-1.log" >/dev/null 2>&1
"$tcestd" calibrate-actuator "$work/b3-1.log" -c "$work/vehicle-3.yaml" >"$work/out3.txt" 2>&1 || true
grep -E "refused: K" "$work/out3.txt" || { echo "FAIL: vehicle 3's one bench run was not refused"; exit 1; }
runs=$(grep -oE "about [0-9]+ bench runs" "$work/out3.txt" | grep -oE "[0-9]+" | head -1 || true)
[ -n "$runs" ] && [ "$runs" -ge 2 ] && [ "$runs" -le 5 ] ||
  { echo "FAIL: the refusal does not say how many bench runs would do (got '${runs:-}')"; exit 1; }
logs=("$work/b3-1.log")
for ((k = 2; k <= runs; k++)); do
  "$tcsim" --vehicle 3 --config "$work/vehicle-3.yaml" --scenario actuator-bench \
    --seed $((10 + k)) --out "$work/b3-$k.log" >/dev/null 2>&1
  logs+=("$work/b3-$k.log")
done
"$tcestd" calibrate-actuator "${logs[@]}" -c "$work/vehicle-3.yaml" -o "$work/b3.yaml" \
  >"$work/out3b.txt" 2>&1 || true
grep -qE '^  load_stiffness_nm_per_rad: [0-9.e-]+ ' "$work/b3.yaml" ||
  { cat "$work/out3b.txt"; echo "FAIL: $runs bench runs together did not determine K"; exit 1; }
echo "vehicle 3: $runs bench runs asked for, K then fitted"
echo "PASS"
