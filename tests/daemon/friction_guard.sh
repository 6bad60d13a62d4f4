#!/usr/bin/env bash
# The fusion's loop guard (docs/friction.md "Fused torque"): the table learns (6.3) from the
# tire-side T_f only. A 6-launch wear drive replayed with estimators.friction.fuse true and
# false gives the same mu_c, table and table torque on every tick, bit for bit in the CSV,
# while the fused torque does differ from T_f (so the fusion acted).
set -euo pipefail
tcestd=$1 tcsim=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed -e "s|^dbc: *\(.*\)|dbc: $src/config/examples/\1|" "$src/config/examples/example_4wd.yaml" >"$work/on.yaml"
sed -e 's/^    fuse: true /    fuse: false /' "$work/on.yaml" >"$work/off.yaml"
! cmp -s "$work/on.yaml" "$work/off.yaml"
sed 's/^repeat: 60/repeat: 6/; s/^name: wear-50/name: wear-6/' \
  "$src/tools/tcsim/scenarios/wear-50.yaml" >"$work/wear-6.yaml"
"$tcsim" --scenario "$work/wear-6.yaml" --seed 1 --config "$src/config/examples/example_4wd.yaml" --out "$work/drive.log" >/dev/null
for m in on off; do
  "$tcestd" replay "$work/drive.log" -c "$work/$m.yaml" --quiet --csv "$work/$m.csv"
done
cols() {  # the named columns of a CSV
  awk -F, -v want="$2" 'NR == 1 { n = split(want, w, " "); for (i = 1; i <= NF; i++) idx[$i] = i; next }
    { line = ""; for (k = 1; k <= n; k++) line = line $(idx[w[k]]) ","; print line }' "$1"
}
learn="mu_c mu_flags mu_table mu_table_sd t_c_table_nm table_flags"
cols "$work/on.csv" "$learn" >"$work/on.learn"
cols "$work/off.csv" "$learn" >"$work/off.learn"
# The table must have learned, or the equality says nothing.
awk -F, '$6 % 2 == 1 { n++ } END { print "table updates: " n; exit n > 20 ? 0 : 1 }' "$work/on.learn"
cmp "$work/on.learn" "$work/off.learn"
# The fused torque moved away from T_f on some ticks.
cols "$work/on.csv" "t_f_nm t_c_fused_nm" | awk -F, '$1 != "nan" && $2 != "nan" && $1 != $2 { n++ }
  END { print "fused differs from T_f on " n " ticks"; exit n > 100 ? 0 : 1 }'
echo "loop guard: the table's inputs and values are the same with and without the fusion"
