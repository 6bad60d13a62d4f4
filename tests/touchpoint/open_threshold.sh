#!/usr/bin/env bash
# The clutch state's open threshold follows the estimated touchpoint (docs/touchpoint.md
# "Outputs"): on a drive whose touchpoint is away from the design value and moves with wear
# (tcsim's wear-50, shortened to 12 launches), the ticks classified open where the truth is
# not, or not open where it is, are fewer than with the fixed open_below_cam_v
# (open_follows_touchpoint: false, the fixed threshold). usage: open_threshold.sh TCESTD TCSIM SOURCE_DIR
set -euo pipefail
tcestd=$1 tcsim=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cfg=$src/config/examples/example_4wd.yaml
sed -e "s|^dbc: *\(.*\)|dbc: $src/config/examples/\1|" "$cfg" >"$work/follow.yaml"
sed -e 's/^    open_follows_touchpoint: true /    open_follows_touchpoint: false /' \
  "$work/follow.yaml" >"$work/fixed.yaml"
! cmp -s "$work/follow.yaml" "$work/fixed.yaml"
sed 's/^repeat: 60/repeat: 12/; s/^name: wear-50/name: wear-12/' \
  "$src/tools/tcsim/scenarios/wear-50.yaml" >"$work/wear-12.yaml"
"$tcsim" --scenario "$work/wear-12.yaml" --seed 1 --config "$cfg" --out "$work/d.log" \
  --truth "$work/t.csv" >/dev/null
for m in follow fixed; do
  "$tcestd" replay "$work/d.log" -c "$work/$m.yaml" --quiet --csv "$work/$m.csv"
  /usr/bin/python3 "$src/tests/touchpoint/prior_metrics.py" "$work/$m.csv" "$work/t.csv" \
    >"$work/$m.txt"
done
get() { sed -n "s/^$2 //p" "$work/$1.txt"; }
for m in follow fixed; do
  echo "$m: $(get $m open_misclassified) ticks misclassified" \
    "($(get $m open_missed) open called engaged, $(get $m open_false) engaged called open)"
done
(( $(get fixed open_misclassified) > 0 )) || { echo "FAIL: the fixed threshold misses nothing"; exit 1; }
(( $(get follow open_misclassified) < $(get fixed open_misclassified) )) ||
  { echo "FAIL: following the touchpoint misclassifies no fewer open ticks"; exit 1; }
# A configuration without the two keys of the following threshold loads and follows (the
# defaults): the same clutch states as the example, which has them at their defaults.
grep -v -e '^    open_follows_touchpoint:' -e '^    open_margin_v:' "$work/follow.yaml" >"$work/plain.yaml"
! cmp -s "$work/follow.yaml" "$work/plain.yaml"
"$tcestd" replay "$work/d.log" -c "$work/plain.yaml" --quiet --csv "$work/plain.csv"
cmp "$work/follow.csv" "$work/plain.csv"
echo "open threshold: following misclassifies fewer open ticks; a file without its keys follows"
