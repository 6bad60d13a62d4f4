#!/usr/bin/env bash
# A drive without learned state shorter than the touchpoint's convergence (tcsim's launch-slip:
# one slipping launch) publishes x_ct from the first tick as the prior (tp_flags 32), so F_N
# and mu_c are valid in the first slip, and the mu table does not learn from the prior.
# docs/touchpoint.md "Outputs". usage: prior_short_drive.sh TCESTD TCSIM SOURCE_DIR
set -euo pipefail
tcestd=$1 tcsim=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cfg=$src/config/examples/example_4wd.yaml
"$tcsim" --scenario launch-slip --seed 1 --config "$cfg" --out "$work/d.log" \
  --truth "$work/t.csv" >/dev/null
"$tcestd" replay "$work/d.log" -c "$cfg" --quiet --csv "$work/e.csv"
/usr/bin/python3 "$src/tests/touchpoint/prior_metrics.py" "$work/e.csv" "$work/t.csv" | tee "$work/m.txt"
get() { sed -n "s/^$1 //p" "$work/m.txt"; }
fail() { echo "FAIL: $*"; exit 1; }
# The first row: touchpoint valid (valid bit 6) and flagged as the prior (tp_flags 32).
(( $(get first_valid_bits) & 64 )) || fail "x_ct not valid at the first tick"
(( $(get first_tp_flags) & 32 )) || fail "x_ct at the first tick not flagged as the prior"
# The drive slips with a load, and F_N and a fresh mu_c exist in that first slip.
(( $(get slip_ticks) > 0 )) || fail "the drive has no slip with F_N above 300 N"
[ "$(get first_slip_f_n_valid)" = 1 ] || fail "F_N not valid at the first slip tick"
[ "$(get first_slip_mu_valid)" = 1 ] || fail "no fresh mu_c in the first slip"
# The table learned nothing while x_ct was the prior.
[ "$(get prior_ticks_learned)" = 0 ] || fail "the mu table learned from a mu_c on the prior"
# The drive is short enough that x_ct stays the prior throughout (else it shows nothing).
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "tp_flags") c = i; next }
  !(int($c / 32) % 2) { n++ } END { exit n ? 1 : 0 }' "$work/e.csv" ||
  fail "x_ct converged on this drive: it does not test the prior"
echo "prior: x_ct from the first tick, F_N and mu_c in the first slip, no table learning"
