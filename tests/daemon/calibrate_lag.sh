#!/usr/bin/env bash
# tcestd calibrate --driven both on a vehicle whose ABS wheel speeds lag: tcsim's calibration
# drive with each WHEEL_SPEEDS frame (0B0) carrying the payload of the one K frames earlier,
# an ABS speed K*10 ms late. The torque fits run on the replay's signal chain (v from (4.11)
# on the wheel speeds, the replay's filtered w-dot), so the lag stays where the replay has it:
# J_f is not fitted into it (held at design, the free fit's estimate reported with its range),
# every fitted value is inside its plausible range, and on a second drive with the same lag the
# T_f replayed with the fragment scores better against the truth than with the design values.
# The held-back validation's figures are in the fragment and on the terminal; a calibration
# whose held-back error is above the design values' is refused with both figures.
set -euo pipefail
tcsim=$1 tcestd=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cfg=$src/config/examples/example_4wd.yaml
k=3
# delay K IN OUT: each 0B0 frame gets the data of the 0B0 frame K earlier (the first K keep
# the first frame's data).
delay() {
  awk -v k="$1" 'BEGIN { n = 0; k += 0 } {
    if (substr($3, 1, 4) == "0B0#") {
      d[n] = substr($3, 5); $3 = "0B0#" d[n >= k ? n - k : 0]; delete d[n - k - 1]; n++
    }
    print }' "$2" >"$3"
}
"$tcsim" --scenario calibration --seed 3 --config "$cfg" --out "$work/cal0.log" --truth "$work/cal.csv" >/dev/null
"$tcsim" --scenario calibration --seed 4 --config "$cfg" --out "$work/val0.log" >/dev/null
"$tcsim" --scenario launches-8 --seed 2 --config "$cfg" --out "$work/drv0.log" --truth "$work/drv.csv" >/dev/null
delay "$k" "$work/cal0.log" "$work/cal.log"
delay "$k" "$work/val0.log" "$work/val.log"
delay "$k" "$work/drv0.log" "$work/drv.log"
# The delay is what it says: frame n of 0B0 holds the payload frame n-K had, nothing else moved.
/usr/bin/python3 - "$work/cal0.log" "$work/cal.log" "$k" <<'PY'
import sys
a = open(sys.argv[1]).read().splitlines()
b = open(sys.argv[2]).read().splitlines()
k = int(sys.argv[3])
assert len(a) == len(b)
pa = [l.split("#")[1] for l in a if " 0B0#" in l]
pb = [l.split("#")[1] for l in b if " 0B0#" in l]
assert len(pa) > 10000 and pb[k:] == pa[:-k] and len(set(pa[5000:5050])) > 1
assert [l for l in a if " 0B0#" not in l] == [l for l in b if " 0B0#" not in l]
assert [l.split("#")[0] for l in a] == [l.split("#")[0] for l in b]
PY
cal() {  # cal LOG FRAGMENT [options]: calibrate, the terminal's messages in FRAGMENT.err
  local log=$1 frag=$2
  shift 2
  "$tcestd" calibrate "$log" -c "$cfg" --speed-ref GNSS_REF.GNSS_SPEED \
    --torque-ref TC_TORQUE_SENSOR.FRONT_SHAFT_TORQUE --torque-at shaft --driven both \
    -o "$frag" "$@" 2>"$frag.err" >/dev/null
}
# Validated as the workflow validates (docs/configuration.md "Layers"): on a second calibration
# drive with the same lag, held back.
cal "$work/cal.log" "$work/frag.yaml" --validate "$work/val.log"
cat "$work/frag.yaml"
val() { grep "^ *$1: " "$2" | head -1 | sed 's/^ *[a-z0-9_]*: *\([^ ]*\).*/\1/'; }
# J_f is held at its design value (1.6 in example_4wd.yaml) and the free fit reported.
if grep -q "^ *front_inertia_kgm2: " "$work/frag.yaml"; then
  echo "front inertia written: $(val front_inertia_kgm2 "$work/frag.yaml")"; exit 1
fi
grep -q "^# not fitted: vehicle.front_inertia_kgm2: held at the design value 1.6 kg m^2; .*standard error .*plausible 0.8..3.2" \
  "$work/frag.yaml" || { echo "J_f: no design value, estimate and range"; exit 1; }
# The stiffnesses are fitted and inside their ranges (0.5..2 x design 2.5e5 / 2.5e5 N).
for key in longitudinal_stiffness_front_n longitudinal_stiffness_rear_n; do
  v=$(val $key "$work/frag.yaml")
  awk -v v="$v" 'BEGIN { exit !(v >= 1.25e5 && v <= 5e5) }' || { echo "$key = '$v'"; exit 1; }
done
# Held-back figures in the fragment and on the terminal, the same text.
grep -q "^# held-back validation: T_f held back on the drive $work/val.log: .* N\*m RMS, .* with the fitted values, .* with the design values; on the fitted ticks " \
  "$work/frag.yaml" || { echo "no held-back figures in the fragment"; exit 1; }
note=$(grep "^# held-back validation: " "$work/frag.yaml" | sed 's/^# held-back validation: //')
grep -qF "tcestd: calibrate: held-back validation: $note" "$work/frag.yaml.err" ||
  { cat "$work/frag.yaml.err"; echo "held-back figures not on the terminal"; exit 1; }
grep -q "^tcestd: calibrate: not fitted: vehicle.front_inertia_kgm2: held at the design value" \
  "$work/frag.yaml.err" || { echo "refusal not on the terminal"; exit 1; }

# The EKF-UI's noise is chosen on the calibration ticks (docs/torque.md, "The EKF-UI's noise,
# chosen in tcestd calibrate"): the fragment names the choice with its figures, and the chosen
# noise's T_f error on the fitted ticks is not above the configured noise's.
choice=$(grep "^ *input_model: " "$work/frag.yaml") || { echo "no input model chosen"; exit 1; }
echo "$choice"
/usr/bin/python3 - "$choice" <<'PY'
import re, sys
m = re.search(r"input_model: (random_walk|unknown_input) +# chosen on (\d+) fitted ticks among 46 "
              r"candidates: T_f error ([0-9.]+) N\*m RMS, (\d+) % of the errors within the sigma "
              r"\(the configured noise: ([0-9.]+) N\*m, (\d+) %\)", sys.argv[1])
assert m, sys.argv[1]
chosen, configured, cover = float(m.group(3)), float(m.group(5)), int(m.group(4))
# Either a consistent sigma (60-76 %) at no more error than a configured one that has it, or
# the smallest error of all: never more error than the configured noise while its sigma is
# no more consistent.
assert chosen <= configured or 60 <= cover <= 76, m.groups()
assert int(m.group(2)) > 1000, m.groups()
PY
grep -q "^ *sd_model_error_rel: [0-9.]* *# [0-9]* % of the fitted ticks' errors within the published sigma" \
  "$work/frag.yaml" || { echo "no sd_model_error_rel"; exit 1; }

# The wheel speeds' delay is fitted where it is (estimators.vehicle_speed.wheel_speed_lag_s,
# jointly with the speed pair): the same calibration without the injected lag gives a delay
# K*10 ms shorter, and the speed pair's scale does not take the lag up.
cal "$work/cal0.log" "$work/frag0.yaml" --validate "$work/val0.log"
lag_k=$(val wheel_speed_lag_s "$work/frag.yaml") lag_0=$(val wheel_speed_lag_s "$work/frag0.yaml")
sc_k=$(val speed_stiffness_front_n "$work/frag.yaml") sc_0=$(val speed_stiffness_front_n "$work/frag0.yaml")
echo "wheel-speed delay: $lag_0 s as logged, $lag_k s with the ABS $k frames late; speed pair C_f $sc_0 / $sc_k N"
awk -v a="$lag_0" -v b="$lag_k" -v k="$k" 'BEGIN { d = b - a - k * 0.01; exit !(a >= 0 && (d < 0 ? -d : d) < 0.005) }' ||
  { echo "the fitted delay does not follow the injected one"; exit 1; }
awk -v a="$sc_0" -v b="$sc_k" 'BEGIN { r = b / a; exit !(r > 0.97 && r < 1.03) }' ||
  { echo "the speed pair took up the lag"; exit 1; }

# The second drive, with the same lag: T_f with the fragment against T_f with the design
# values, scored against tcsim's truth by tools/compare-truth.
cp "$src/config/examples/example_4wd.dbc" "$work/"
sed "s#^dbc: *#dbc: $src/config/examples/#" "$cfg" >"$work/design.yaml"
/usr/bin/python3 "$src/tools/apply-fragment" "$work/design.yaml" "$work/frag.yaml" "$work/fitted.yaml" >/dev/null
"$tcestd" replay "$work/drv.log" -c "$work/fitted.yaml" --quiet --csv "$work/fit.csv"
"$tcestd" replay "$work/drv.log" -c "$work/design.yaml" --quiet --csv "$work/des.csv"
amse() {  # AMSE (5.32) of T_f over the slip and overtaken phases, tick-weighted
  /usr/bin/python3 "$src/tools/compare-truth" "$1" "$work/drv.csv" | awk '
    /T_f .*AMSE/ { for (i = 1; i <= NF; i++) if ($i == "AMSE") a = $(i + 1)
                   for (i = 1; i <= NF; i++) if ($i == "over") n = $(i + 1)
                   s += a * a * n; t += n }
    END { if (t == 0) exit 1; printf "%.2f\n", sqrt(s / t) }'
}
fit=$(amse "$work/fit.csv") des=$(amse "$work/des.csv")
echo "launches-8 seed 2, ABS $k frames late: T_f AMSE $fit N*m with the fragment, $des N*m with the design values"
awk -v f="$fit" -v d="$des" 'BEGIN { exit !(f < d) }' ||
  { echo "the fragment's T_f is not better than the design values'"; exit 1; }

# A calibration worse than the design values on the ticks it did not see is refused with both
# figures: the calibration drive (no lag) with the torque sensor reading 1.8 times the torque
# over the fitted part only (before 92.4 s, where the last 25 % of the ticks begin); the
# held-back tail reads true. The fit follows the false sensor and fails on the tail.
# scale_torque IN OUT FACTOR FROM UNTIL: the torque sensor (2C8) times FACTOR from FROM to
# UNTIL seconds after the log's start.
scale_torque() {
  /usr/bin/python3 - "$@" <<'PY'
import sys
src, dst = sys.argv[1], sys.argv[2]
factor, start, end = float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
t0 = None
with open(src) as f, open(dst, "w") as g:
    for line in f:
        t = float(line[1:line.index(")")])
        t0 = t if t0 is None else t0
        head, _, data = line.rstrip("\n").rpartition("#")
        if head.endswith(" 2C8") and start <= t - t0 < end:  # FRONT_SHAFT_TORQUE: 0|16@1- (0.1,0)
            raw = int.from_bytes(bytes.fromhex(data[0:4]), "little", signed=True)
            raw = max(-32768, min(32767, round(raw * factor)))
            line = head + "#" + raw.to_bytes(2, "little", signed=True).hex().upper() + data[4:] + "\n"
        g.write(line)
PY
}
scale_torque "$work/cal0.log" "$work/biased.log" 1.8 0 92.4
cal "$work/biased.log" "$work/biased.yaml"
line=$(grep "^# held-back validation: " "$work/biased.yaml") || { cat "$work/biased.yaml"; exit 1; }
echo "$line"
# The held-back note gives the 95th percentile of a_x over the scored ticks held back and
# fitted. The tail of the calibration drive (held back in the biased run) is its 0.95-pedal launch, the only full-load one:
# it reaches more than twice the fitted ticks' acceleration (docs/torque.md, the vehicle family).
p95() {  # p95 FILE: "HELD FITTED" from the held-back note
  grep "^# held-back validation: " "$1" |
    sed -n 's/.*; a_x 95th percentile of the scored ticks \([0-9.]*\) m\/s^2 held back, \([0-9.]*\) m\/s^2 fitted.*/\1 \2/p'
}
tail_p95=$(p95 "$work/biased.yaml")
[ -n "$tail_p95" ] || { echo "no a_x percentiles in the held-back note: $note"; exit 1; }
awk -v h="${tail_p95% *}" -v f="${tail_p95#* }" 'BEGIN { exit !(h > 2 * f && f > 0) }' ||
  { echo "tail hold-back a_x p95 held back / fitted: $tail_p95"; exit 1; }
/usr/bin/python3 - "$line" <<'PY'
import re, sys
m = re.search(r": ([0-9.]+) N\*m RMS, [0-9.]+ % \(4.30\) on \d+ ticks with the fitted values, "
              r"([0-9.]+) N\*m RMS, [0-9.]+ % \(4.30\) on \d+ ticks with the design values; .*"
              r"; refused: held-back T_f error ([0-9.]+) N\*m RMS with the fitted values is above "
              r"the design values' ([0-9.]+) N\*m$", sys.argv[1])
assert m, sys.argv[1]
fit, des = float(m.group(1)), float(m.group(2))
assert fit > des and float(m.group(3)) == fit and float(m.group(4)) == des, m.groups()
PY
# Refused: no torque value is written, each refusal names its value and the figures; the
# radii (from the reference speed) stay.
for key in longitudinal_stiffness_front_n longitudinal_stiffness_rear_n n_f1_s4_per_m engine_torque_scale; do
  if grep -q "^ *$key: " "$work/biased.yaml"; then echo "$key written"; exit 1; fi
done
grep -q "^# not fitted: tires.longitudinal_stiffness_front_n: fitted [0-9.e+]*, standard error .*, refused by the held-back validation: held-back T_f error .* above the design values' " \
  "$work/biased.yaml" || { echo "C_f refusal without its value and the figures"; exit 1; }
grep -q "^ *undeformed_radius_front_m: " "$work/biased.yaml" || { echo "radius lost"; exit 1; }
grep -q "^tcestd: calibrate: held-back validation: .*; refused: " "$work/biased.yaml.err" ||
  { echo "refusal not on the terminal"; exit 1; }
# With CTM-3, whose torque equation takes the relaxation length (R.1), the refusal takes the
# relaxation length with the torque fits: it was fitted with them.
sed -e 's/^\(    model:\) ekf_ui /\1 ctm3 /' "$work/design.yaml" >"$work/ctm3.yaml"
grep -q "^    model: ctm3 " "$work/ctm3.yaml"
"$tcestd" calibrate "$work/biased.log" -c "$work/ctm3.yaml" --speed-ref GNSS_REF.GNSS_SPEED \
  --torque-ref TC_TORQUE_SENSOR.FRONT_SHAFT_TORQUE --torque-at shaft --driven both \
  -o "$work/biased3.yaml" 2>/dev/null >/dev/null
grep "relaxation_length" "$work/biased3.yaml"
if grep -q "^ *relaxation_length_front_m: " "$work/biased3.yaml"; then echo "sigma written"; exit 1; fi
grep -q "^# not fitted: tires.relaxation_length_front_m: .*refused by the held-back validation" \
  "$work/biased3.yaml" || { echo "sigma not refused with the torque fits"; exit 1; }

# A held-back error far above the fitted ticks' is refused too, even when the design values do
# worse there: the sensor reads twice the torque over the held-back tail only.
scale_torque "$work/cal0.log" "$work/tail.log" 2 92.4 1e9
cal "$work/tail.log" "$work/tail.yaml"
line=$(grep "^# held-back validation: " "$work/tail.yaml") || { cat "$work/tail.yaml"; exit 1; }
echo "$line"
/usr/bin/python3 - "$line" <<'PY'
import re, sys
m = re.search(r": ([0-9.]+) N\*m RMS, [0-9.]+ % \(4.30\) on \d+ ticks with the fitted values, .*"
              r"on the fitted ticks ([0-9.]+) N\*m RMS.*; refused: held-back T_f error ([0-9.]+) "
              r"N\*m RMS is more than 2 times the fitted ticks' ([0-9.]+) N\*m$", sys.argv[1])
assert m, sys.argv[1]
held, fitted = float(m.group(1)), float(m.group(2))
assert held > 2 * fitted and float(m.group(3)) == held and float(m.group(4)) == fitted, m.groups()
PY
if grep -q "^ *longitudinal_stiffness_front_n: " "$work/tail.yaml"; then echo "C_f written"; exit 1; fi

# A fitted value outside its plausible range is refused with the value, its standard error,
# the design value and the range: the same drive against a configuration whose rear tire is
# drawn 0.38 m (the fitted ~0.406 m is 7 % larger, outside 0.96..1.04 x design); the torque
# fits, which need both radii, are then refused for that reason.
sed -e 's/^\(  undeformed_radius_rear_m:\) *[0-9.]*/\1 0.38/' "$work/design.yaml" >"$work/small.yaml"
grep -q "^  undeformed_radius_rear_m: 0.38" "$work/small.yaml"
"$tcestd" calibrate "$work/cal0.log" -c "$work/small.yaml" --speed-ref GNSS_REF.GNSS_SPEED \
  --torque-ref TC_TORQUE_SENSOR.FRONT_SHAFT_TORQUE --torque-at shaft --driven both \
  -o "$work/small-frag.yaml" 2>"$work/small.err" >/dev/null
grep -q "^# not fitted: tires.undeformed_radius_rear_m: fitted 0.40[0-9]*, standard error [0-9.e+-]*, design 0.38, plausible 0.3648..0.3952: outside the plausible range" \
  "$work/small-frag.yaml" || { cat "$work/small-frag.yaml"; echo "radius outside its range not refused"; exit 1; }
for key in undeformed_radius_rear_m longitudinal_stiffness_front_n; do
  if grep -q "^ *$key: " "$work/small-frag.yaml"; then echo "$key written"; exit 1; fi
done
grep -q "^tcestd: calibrate: not fitted: tires.undeformed_radius_rear_m: .*plausible 0.3648..0.3952" \
  "$work/small.err" || { echo "range refusal not on the terminal"; exit 1; }
# --validate LOG: every calibration tick is fitted and the second drive is the held-back one
# (its figures against its own torque reference); a usage error without --driven both, and a
# hold-back outside 0..0.5.
cal "$work/cal.log" "$work/val.yaml" --validate "$work/drv.log"
grep -q "^# held-back validation: T_f held back on the drive $work/drv.log: [0-9.]* N\*m RMS, .* ticks with the fitted values, [0-9.]* N\*m RMS, .* with the design values; on the fitted ticks [0-9.]* N\*m RMS" \
  "$work/val.yaml" || { cat "$work/val.yaml"; echo "--validate: no figures"; exit 1; }
# With every calibration tick fitted the full-load launch is in the fit: its a_x p95 is above
# the tail hold-back's fitted one.
val_p95=$(p95 "$work/val.yaml")
awk -v f="${val_p95#* }" -v t="${tail_p95#* }" 'BEGIN { exit !(f > t) }' ||
  { echo "--validate a_x p95 '$val_p95' against the tail hold-back's '$tail_p95'"; exit 1; }
rc=0
"$tcestd" calibrate "$work/cal.log" -c "$cfg" --speed-ref GNSS_REF.GNSS_SPEED \
  --validate "$work/drv.log" >/dev/null 2>"$work/u1.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "^tcestd: --validate needs --driven both" "$work/u1.err" ||
  { cat "$work/u1.err"; echo "--validate without --driven both: rc $rc"; exit 1; }
rc=0
cal "$work/cal.log" "$work/u2.yaml" --hold-back 0.7 || rc=$?
[ "$rc" -eq 2 ] && grep -q "^tcestd: --hold-back needs a fraction from 0 to 0.5, got '0.7'" "$work/u2.yaml.err" ||
  { echo "--hold-back 0.7: rc $rc"; exit 1; }
echo "calibrate lag: ABS $k frames late, J_f held and every value plausible; T_f on launches-8 $fit N*m against the design values' $des N*m; a biased calibration and an implausible radius refused"
