#!/usr/bin/env bash
# The shift-in-progress role (docs/configuration.md): where the bus carries the TCM's shift
# bit, status bit 13 marks the shift's ticks and the μ table learns nothing from them; the
# same drive replayed without the role learns on some of those very ticks.
# usage: shift_gate.sh TCESTD TCSIM SOURCE_DIR
set -euo pipefail
tcestd=$1 tcsim=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
sed "s|^dbc: example_4wd.dbc|dbc: $src/config/examples/example_4wd.dbc|" \
  "$src/config/examples/example_4wd.yaml" >base.yaml
# The shift bit by hand in a free bit of the ENGINE frame (0x1A0), as tcsim's TCM sends it.
awk '/^  brake_switch:$/ && !done { print "  shift_in_progress: {id: 0x1A0, start_bit: 40, length: 1, byte_order: intel, signed: false, factor: 1, offset: 0, unit: \"1\", period_ms: 20}"; done = 1 } { print }' \
  base.yaml >shift.yaml
grep -q shift_in_progress shift.yaml
"$tcsim" --scenario launches-8 --seed 1 --config shift.yaml --out d.log --truth t.csv >/dev/null 2>&1
"$tcestd" replay d.log -c shift.yaml --quiet --csv with.csv
"$tcestd" replay d.log -c base.yaml --quiet --csv without.csv
/usr/bin/python3 - <<'PY'
import csv, sys
w = list(csv.DictReader(open("with.csv")))
wo = list(csv.DictReader(open("without.csv")))
truth = list(csv.DictReader(open("t.csv")))
assert len(w) == len(wo), "the two replays differ in ticks"
dist = [i for i, r in enumerate(w) if int(r["status_bits"]) & 8192]
# Gear changes of the truth: every disturbed tick lies within 1 s of one.
changes = [float(truth[i]["t_s"]) for i in range(1, len(truth)) if truth[i]["gear"] != truth[i - 1]["gear"]]
far = [i for i in dist if min((abs(float(w[i]["t_s"]) - c) for c in changes), default=9e9) > 1.0]
learned_with = sum(1 for i in dist if int(w[i]["table_flags"]) & 1)
learned_without = sum(1 for i in dist if int(wo[i]["table_flags"]) & 1)
flag_without = sum(1 for r in wo if int(r["status_bits"]) & 8192)
print(f"{len(dist)} ticks in shifts ({len(changes)} gear changes), table updates on them: "
      f"{learned_with} with the role, {learned_without} without; far from a gear change: {len(far)}")
ok = (len(dist) > 0 and not far and learned_with == 0 and learned_without > 0 and flag_without == 0)
sys.exit(0 if ok else 1)
PY
