#!/usr/bin/env bash
# A progressive clutch spring (actuator.clutch_spring_progression_per_m, docs/configuration.md):
# the friction stage's normal force is F_N = k_c e (1 + k_c2 e), e = x_b - x_ct, where (2.11)
# gives k_c e. The bundled drive replayed with k_c2 = 150 /m and with 0: the touchpoint is the
# same (its schemes keep (2.11)) and every positive F_N is the linear one times (1 + k_c2 e);
# a k_c2 out of range is refused at its line.
# usage: progressive_spring.sh TCESTD SOURCE_DIR
set -euo pipefail
tcestd=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
sed "s|^dbc: example_4wd.dbc|dbc: $src/config/examples/example_4wd.dbc|" \
  "$src/config/examples/example_4wd.yaml" >lin.yaml
sed "s|clutch_spring_progression_per_m: 0.0 |clutch_spring_progression_per_m: 150 |" lin.yaml >prog.yaml
! cmp -s lin.yaml prog.yaml || { echo "no progression key in the example"; exit 1; }
"$tcestd" replay "$src/data/drives/demo.log" -c lin.yaml --quiet --csv lin.csv
"$tcestd" replay "$src/data/drives/demo.log" -c prog.yaml --quiet --csv prog.csv
/usr/bin/python3 - lin.csv prog.csv <<'PY'
import csv, math, sys
a = list(csv.DictReader(open(sys.argv[1])))
b = list(csv.DictReader(open(sys.argv[2])))
assert len(a) == len(b) and len(a) > 0
k_c, k_c2 = 2.0e7, 150.0
n, worst = 0, 0.0
for x, y in zip(a, b):
    assert x["x_ct_mm"] == y["x_ct_mm"], (x["t_s"], x["x_ct_mm"], y["x_ct_mm"])
    f0, f1 = float(x["f_n_n"]), float(y["f_n_n"])
    if not (math.isfinite(f0) and f0 > 0):
        assert x["f_n_n"] == y["f_n_n"], (x["t_s"], x["f_n_n"], y["f_n_n"])
        continue
    e = f0 / k_c
    want = f0 * (1.0 + k_c2 * e)
    worst = max(worst, abs(f1 - want) / want)
    n += 1
print(f"{n} ticks with F_N > 0; worst relative departure from k_c e (1 + k_c2 e): {worst:.1e}")
assert n > 1000 and worst < 1e-3, (n, worst)
PY
sed "s|clutch_spring_progression_per_m: 0.0 |clutch_spring_progression_per_m: 2e3 |" lin.yaml >bad.yaml
rc=0
"$tcestd" check-config bad.yaml >out.txt 2>&1 || rc=$?
line=$(grep -n "clutch_spring_progression_per_m" bad.yaml | cut -d: -f1)
[ "$rc" -eq 2 ] && grep -q "bad.yaml:$line:.*expected a number in \[0, 1000\] for 'actuator.clutch_spring_progression_per_m'" out.txt ||
  { cat out.txt; echo "k_c2 out of range: rc $rc"; exit 1; }
