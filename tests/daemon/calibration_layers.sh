#!/usr/bin/env bash
# A calibration is a layer over the design file (docs/configuration.md, "Layers"): the bench
# calibration lies over the design file, the drive's over the bench's, and replaying with the
# top file gives exactly what a copy of the design file with the fitted values written in
# gives (tools/apply-fragment). The design file is never touched; each calibration names its
# base and its logs with their SHA-256.
set -euo pipefail
tcsim=$1 tcestd=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
mkdir vehicle
cp "$src/config/examples/example_4wd.yaml" "$src/config/examples/example_4wd.dbc" vehicle/
design=vehicle/example_4wd.yaml
design_sum=$(sha256sum <"$design")
"$tcsim" --scenario actuator-bench --seed 11 --config "$design" --out bench.log >/dev/null 2>&1
"$tcsim" --scenario calibration --seed 3 --config "$design" --out cal.log >/dev/null 2>&1
"$tcsim" --scenario launch-slip --seed 2 --config "$design" --out eval.log >/dev/null 2>&1

"$tcestd" calibrate-actuator bench.log -c "$design" -o vehicle/bench.yaml >/dev/null
"$tcestd" calibrate cal.log -c vehicle/bench.yaml --speed-ref GNSS_REF.GNSS_SPEED \
  --torque-ref TC_TORQUE_SENSOR.FRONT_SHAFT_TORQUE --torque-at shaft --driven both \
  -o vehicle/drive.yaml >/dev/null
[ "$(sha256sum <"$design")" = "$design_sum" ] || fail "the design file changed"

# Each names its base beside it and its log with the log's own hash.
grep -q '^base: "example_4wd.yaml"' vehicle/bench.yaml || fail "bench base: $(grep base: vehicle/bench.yaml)"
grep -q '^base: "bench.yaml"' vehicle/drive.yaml || fail "drive base: $(grep base: vehicle/drive.yaml)"
for pair in bench.log:vehicle/bench.yaml cal.log:vehicle/drive.yaml; do
  log=${pair%%:*} cal=${pair#*:}
  want=$(sha256sum "$log" | cut -d' ' -f1)
  grep -q "path: \"$log\", bytes: \"$(stat -c %s "$log")\", sha256: \"$want\"" "$cal" ||
    fail "$cal: no sha256 $want for $log: $(grep sha256 "$cal")"
done

# check-config shows the chain, top first, and each file's provenance.
"$tcestd" check-config vehicle/drive.yaml >check.txt
grep -q "^vehicle/drive.yaml: over base vehicle/bench.yaml$" check.txt || fail "$(cat check.txt)"
grep -q "^vehicle/bench.yaml: over base vehicle/example_4wd.yaml$" check.txt || fail "$(cat check.txt)"
grep -q "^vehicle/drive.yaml: provenance: command: tcestd calibrate$" check.txt || fail "$(cat check.txt)"
grep -q "^vehicle/bench.yaml: provenance: command: tcestd calibrate-actuator$" check.txt ||
  fail "$(cat check.txt)"

# The layered replay equals the replay of the design file with the values written in.
/usr/bin/python3 "$src/tools/apply-fragment" "$design" vehicle/bench.yaml vehicle/merged1.yaml >/dev/null
/usr/bin/python3 "$src/tools/apply-fragment" vehicle/merged1.yaml vehicle/drive.yaml vehicle/merged.yaml >/dev/null
"$tcestd" replay eval.log -c vehicle/drive.yaml --quiet --csv layered.csv
"$tcestd" replay eval.log -c vehicle/merged.yaml --quiet --csv merged.csv
"$tcestd" replay eval.log -c "$design" --quiet --csv design.csv
cmp layered.csv merged.csv || fail "layered and merged replays differ"
# ... and the calibration changed something (else the comparison above shows nothing).
if cmp -s layered.csv design.csv; then fail "the calibration changed no estimate"; fi

# The calibration moves with its vehicle folder: bases are relative.
mv vehicle moved
"$tcestd" check-config moved/drive.yaml >/dev/null || fail "moved folder does not load"
echo "calibration layers: ok"
