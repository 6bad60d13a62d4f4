#!/usr/bin/env bash
# tcestd calibrate --driven both on tcsim drives: the calibration drive (with the torque
# sensor and GNSS reference channels of the example DBC) gives every 4WD parameter; a drive
# that never accelerates refuses the stiffness and says why. The reference channels are no
# estimator input: replaying with and without them gives the same estimates.
set -euo pipefail
tcsim=$1 tcestd=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cfg=$src/config/examples/example_4wd.yaml
"$tcsim" --scenario calibration --seed 3 --config "$cfg" --out "$work/cal.log" --truth "$work/cal.csv"
# The reference frames are on the bus at 100 Hz (0x2C8 torque sensor, 0x300 GNSS).
ticks=$(($(wc -l <"$work/cal.csv") - 1))
n_tq=$(grep -c ' 2C8#' "$work/cal.log" || true)
n_gn=$(grep -c ' 300#' "$work/cal.log" || true)
[ "$n_tq" -gt $((ticks * 9 / 10)) ] && [ "$n_gn" -gt $((ticks * 9 / 10)) ] ||
  { echo "reference frames: $n_tq torque, $n_gn GNSS for $ticks ticks"; exit 1; }
"$tcestd" calibrate "$work/cal.log" -c "$cfg" --speed-ref GNSS_REF.GNSS_SPEED \
  --torque-ref TC_TORQUE_SENSOR.FRONT_SHAFT_TORQUE --torque-at shaft --driven both \
  -o "$work/frag.yaml" >"$work/out.txt"
cat "$work/frag.yaml"
for key in undeformed_radius_front_m undeformed_radius_rear_m longitudinal_stiffness_front_n \
  longitudinal_stiffness_rear_n n_f1_s4_per_m meas_sd_w_f_radps meas_sd_v_mps \
  process_sd_w_f_radps; do
  grep -q "^ *$key: " "$work/frag.yaml" || { echo "not fitted: $key"; exit 1; }
done
val() { grep "^ *$1: " "$work/frag.yaml" | head -1 | sed 's/^ *[a-z0-9_]*: *\([^ ]*\).*/\1/'; }
# Plausibility, not the plant's values: stiffnesses of the order of a tire's (1e5..1e6 N).
awk -v f="$(val longitudinal_stiffness_front_n)" -v r="$(val longitudinal_stiffness_rear_n)" \
  'BEGIN { exit !(f > 1e5 && f < 1e6 && r > 1e5 && r < 1e6) }' ||
  { echo "implausible stiffness"; exit 1; }
# Every parameter is either fitted or refused with its estimate and the reason; a fitted
# engine-torque scale is inside the plausible band.
for key in front_inertia_kgm2 rear_inertia_kgm2 engine_torque_scale; do
  if ! grep -q "^ *$key: " "$work/frag.yaml"; then
    grep -q "^# not fitted: vehicle.$key: .*standard error" "$work/frag.yaml" ||
      { echo "$key neither fitted nor refused with a reason"; exit 1; }
  fi
done
if grep -q "^ *engine_torque_scale: " "$work/frag.yaml"; then
  awk -v s="$(val engine_torque_scale)" 'BEGIN { exit !(s > 0.85 && s < 1.15) }' ||
    { echo "implausible scale accepted"; exit 1; }
fi
# The relaxation length (R.1): held, saying why, for the EKF-UI, whose model does not take it;
# with CTM-3, whose torque equation and speed (R.3) do, chosen by the profile over replays
# with its standard error, one value for both axles.
grep -q "^# not fitted: tires.relaxation_length_front_m: held at 0 m: the EKF-UI" "$work/frag.yaml" ||
  { echo "EKF-UI: the relaxation length is not held with its reason"; exit 1; }
sed -e 's/^\(    model:\) ekf_ui /\1 ctm3 /' -e "s#^dbc: *#dbc: $src/config/examples/#" "$cfg" >"$work/ctm3.yaml"
grep -q "^    model: ctm3 " "$work/ctm3.yaml"
"$tcestd" calibrate "$work/cal.log" -c "$work/ctm3.yaml" --speed-ref GNSS_REF.GNSS_SPEED \
  --torque-ref TC_TORQUE_SENSOR.FRONT_SHAFT_TORQUE --torque-at shaft --driven both \
  -o "$work/frag3.yaml" >/dev/null
grep "relaxation_length" "$work/frag3.yaml"
# Written with the profile's figures, or fitted and then refused by the held-back validation
# with the torque fits (the tail this drive holds back is its full-load launch).
if grep -q "^  relaxation_length_front_m: " "$work/frag3.yaml"; then
  grep -qE "^  relaxation_length_front_m: [0-9.]+   # \(R.1\)-\(R.3\) profile least squares over replays, front residual [0-9.]+ N\*m RMS at the wheels at sigma 0, [0-9.]+ at [0-9.]+ m, [0-9]+ ticks, standard error" "$work/frag3.yaml" ||
    { echo "CTM-3: the relaxation length is written without its profile"; exit 1; }
  sf=$(grep "^  relaxation_length_front_m: " "$work/frag3.yaml" | sed 's/^ *[a-z_]*: *\([^ ]*\).*/\1/')
  grep -q "^  relaxation_length_rear_m: $sf " "$work/frag3.yaml" || { echo "rear sigma is not the front's"; exit 1; }
else
  line=$(grep "^# not fitted: tires.relaxation_length_front_m: fitted [0-9.]*, standard error [0-9.e-]*, refused by the held-back validation" "$work/frag3.yaml") ||
    { echo "CTM-3: the relaxation length neither fitted nor refused after its profile"; exit 1; }
  sf=$(echo "$line" | sed 's/.*: fitted \([0-9.]*\),.*/\1/')
  grep -q "^# not fitted: tires.relaxation_length_rear_m: fitted $sf, .*refused by the held-back validation" "$work/frag3.yaml" ||
    { echo "rear sigma is not the front's, or not refused with it"; exit 1; }
  grep -q "^# not fitted: tires.longitudinal_stiffness_front_n: .*refused by the held-back validation" "$work/frag3.yaml" ||
    { echo "sigma refused without the torque fits"; exit 1; }
fi
awk -v s="$sf" 'BEGIN { exit !(s > 0.05 && s < 1.0) }' || { echo "sigma $sf outside the grid"; exit 1; }
# The fitted sigma's held-back speed against the reference, beside sigma 0's.
grep -qE "^# held-back speed: speed \(4.11\) against GNSS_REF.GNSS_SPEED on [0-9]+ held-back ticks: [0-9.]+ m/s RMS at sigma [0-9.]+ m, [0-9.]+ m/s at sigma 0" "$work/frag3.yaml" ||
  { echo "CTM-3: no held-back speed for sigma"; exit 1; }
# A steady cruise does not excite C: refused with the reason.
"$tcsim" --scenario cruise-2wd --seed 3 --config "$cfg" --out "$work/cr.log" --truth "$work/cr.csv"
"$tcestd" calibrate "$work/cr.log" -c "$cfg" --speed-ref GNSS_REF.GNSS_SPEED \
  --torque-ref TC_TORQUE_SENSOR.FRONT_SHAFT_TORQUE --torque-at shaft --driven both \
  -o "$work/frag2.yaml" >/dev/null
grep -q "^# not fitted: tires.longitudinal_stiffness_front_n" "$work/frag2.yaml" ||
  { cat "$work/frag2.yaml"; echo "cruise: C_f should be refused"; exit 1; }
# Without the torque sensor, --driven both is a usage error.
if "$tcestd" calibrate "$work/cal.log" -c "$cfg" --speed-ref GNSS_REF.GNSS_SPEED \
  --driven both >/dev/null 2>&1; then
  echo "--driven both without --torque-ref accepted"; exit 1
fi
# The references are not inputs: dropping their frames changes no estimate.
grep -v -e ' 2C8#' -e ' 300#' "$work/cal.log" >"$work/noref.log"
"$tcestd" replay "$work/cal.log" -c "$cfg" --quiet --csv "$work/a.csv"
"$tcestd" replay "$work/noref.log" -c "$cfg" --quiet --csv "$work/b.csv"
cmp "$work/a.csv" "$work/b.csv"
# vehicle.engine_torque_scale multiplies T_to (and nothing else reads it).
sed -e 's/^\(  engine_torque_scale:\) *[0-9.]*/\1 0.5/' -e "s#^dbc: *#dbc: $src/config/examples/#" \
  "$cfg" >"$work/half.yaml"
grep -q "^  engine_torque_scale: 0.5" "$work/half.yaml"
"$tcestd" replay "$work/cal.log" -c "$work/half.yaml" --quiet --csv "$work/h.csv"
python3 - "$work/a.csv" "$work/h.csv" <<'PY'
import csv, math, sys
a = list(csv.DictReader(open(sys.argv[1])))
h = list(csv.DictReader(open(sys.argv[2])))
n = 0
for x, y in zip(a, h):
    ta, th = float(x["t_to_nm"]), float(y["t_to_nm"])
    if math.isfinite(ta) and abs(ta) > 50:
        assert abs(th - 0.5 * ta) < 0.011, (x["t_s"], ta, th)  # CSV keeps 2 decimals
        n += 1
assert n > 1000, n
PY

# calibrate-actuator on the bench drive: the fragment names the angle K is the tangent at,
# whether it is the samples' median or given by --at-cam-rad, so that applied as it is the
# estimator uses the same tangent; and the fragment loads.
"$tcsim" --scenario actuator-bench --seed 1 --config "$cfg" --out "$work/bench.log" --truth "$work/bench.csv" >/dev/null
"$tcestd" calibrate-actuator "$work/bench.log" -c "$cfg" -o "$work/act.yaml"
grep -qE "^  operating_cam_rad: [0-9.]+  # median cam angle of the bench samples" "$work/act.yaml" || { cat "$work/act.yaml"; exit 1; }
"$tcestd" calibrate-actuator "$work/bench.log" -c "$cfg" --at-cam-rad 0.8 -o "$work/act08.yaml"
grep -q "^  operating_cam_rad: 0.8000  # given by --at-cam-rad" "$work/act08.yaml" || { cat "$work/act08.yaml"; exit 1; }
python3 "$src/tools/apply-fragment" "$cfg" "$work/act08.yaml" "$work/act08-cfg.yaml" >/dev/null
grep -q "operating_cam_rad: 0.8" "$work/act08-cfg.yaml" || { echo "fragment not applied"; exit 1; }
cp "$src/config/examples/example_4wd.dbc" "$work/"
"$tcestd" check-config "$work/act08-cfg.yaml" >/dev/null
# Spring and friction apart: the per-load stiction level is fitted from the two directions'
# difference, with its SE and design value, and the fragment writes it where the touchpoint
# estimator's friction model reads it; the constant level is fitted or refused with a reason.
grep -qE "^      stiction_per_load: [0-9.]+  # fitted, SE [0-9.e-]+; design " "$work/act.yaml" || { cat "$work/act.yaml"; echo "stiction_per_load not fitted"; exit 1; }
grep -qE "^      stiction_n: [0-9.]+  # fitted|^      # stiction_n refused: .+" "$work/act.yaml" || { cat "$work/act.yaml"; echo "stiction_n neither fitted nor refused with a reason"; exit 1; }
grep -qE "^  load_stiffness_nm_per_rad: [0-9.]+  # spring, both directions: .* design [0-9.]+ by virtual work" "$work/act.yaml" || { cat "$work/act.yaml"; exit 1; }
grep -qE "^# bench touchpoint x_ct [0-9.]+ mm \(SE [0-9.]+ mm\) by \(2.16\): x_c0 [-+][0-9.]+ mm" "$work/act.yaml" || { cat "$work/act.yaml"; exit 1; }
python3 "$src/tools/apply-fragment" "$cfg" "$work/act.yaml" "$work/act-cfg.yaml" >/dev/null
mu=$(grep "^      stiction_per_load: " "$work/act.yaml" | sed 's/^ *stiction_per_load: *\([^ ]*\).*/\1/')
grep -q "^      stiction_per_load: $mu " "$work/act-cfg.yaml" || { echo "stiction_per_load not applied"; exit 1; }
awk -v m="$mu" 'BEGIN { exit !(m > 0 && m < 1) }' || { echo "implausible stiction_per_load $mu accepted"; exit 1; }
"$tcestd" check-config "$work/act-cfg.yaml" >/dev/null
# --no-friction: the back-driven samples alone, no friction levels.
"$tcestd" calibrate-actuator "$work/bench.log" -c "$cfg" --no-friction -o "$work/act1.yaml"
grep -q "identified, one direction" "$work/act1.yaml" && ! grep -q "friction:" "$work/act1.yaml" || { cat "$work/act1.yaml"; exit 1; }
# An implausible spring is refused with the value, its design value and why: with k_c a
# quarter of the example's, the design K by virtual work is a quarter too.
sed -e 's/^\(  clutch_stiffness_n_per_m:\) *[0-9.e]*/\1 5.0e6/' -e "s#^dbc: *#dbc: $src/config/examples/#" \
  "$cfg" >"$work/soft.yaml"
grep -q "^  clutch_stiffness_n_per_m: 5.0e6" "$work/soft.yaml"
if "$tcestd" calibrate-actuator "$work/bench.log" -c "$work/soft.yaml" -o "$work/act3.yaml" 2>"$work/act3.err"; then
  echo "implausible K accepted"; exit 1
fi
grep -q "^# actuator.load_stiffness_nm_per_rad refused: K .* the design .*outside 0.5x..2x" "$work/act3.err" || { cat "$work/act3.err"; exit 1; }
# A drive with the clutch never moving in both directions at rest refuses, saying why.
if "$tcestd" calibrate-actuator "$work/cr.log" -c "$cfg" -o "$work/act2.yaml" 2>"$work/act2.err"; then
  echo "cruise: calibrate-actuator should refuse"; exit 1
fi
grep -q "refused: " "$work/act2.err" || { cat "$work/act2.err"; exit 1; }
echo "calibrate 4wd: fitted on $ticks ticks; cruise refused; references are not inputs; actuator fragment names its angle, fits the friction levels apart and refuses a drive that does not excite them"
