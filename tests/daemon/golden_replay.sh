#!/usr/bin/env bash
# Golden replay: the committed short drive replays to exactly the committed CSV, and two
# replays write byte-identical CSV and candump files. A numeric change anywhere in the
# pipeline shows here; if it is intended, run scripts/update-golden and review the diff.
set -euo pipefail
tcestd=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cfg=$src/config/examples/example_4wd.yaml
log=$src/tests/data/golden/short.log
for run in 1 2; do
  "$tcestd" replay "$log" -c "$cfg" --quiet --csv "$work/$run.csv" --out "$work/$run.log"
done
cmp "$work/1.csv" "$work/2.csv"
cmp "$work/1.log" "$work/2.log"
if ! cmp "$work/1.csv" "$src/tests/data/golden/short.expected.csv"; then
  diff "$src/tests/data/golden/short.expected.csv" "$work/1.csv" | head -20
  exit 1
fi
head -1 "$work/1.csv" | grep -q '^t_s,x_ct_mm,x_0_mm,t_f_nm,t_f_sd_nm,t_r_nm,t_to_nm,mu_c,v_mps,r_ef_m,r_er_m,clutch_state,slip_rpm,valid_bits'
# Six output frames per tick (TORQUE, SPEED, CLUTCH, HEALTH, BUS, FRICTION), one CSV row per tick.
rows=$(($(wc -l <"$work/1.csv") - 1))
frames=$(wc -l <"$work/1.log")
[ "$frames" -eq $((6 * rows)) ]
# An independent reader (python3-can) sees the same frames in the input drive and our output.
/usr/bin/python3 "$src/tests/daemon/pycan_readback.py" "$log" "$work/1.log"
echo "golden replay: $rows ticks, identical across runs and to the committed CSV"
