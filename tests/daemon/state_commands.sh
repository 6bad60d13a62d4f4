#!/usr/bin/env bash
# `tcestd state show|reset|export|import` on files written by `tcestd replay --state`
# (docs/files.md, "Learned state commands"): what show prints against the replay's own CSV and
# an independent hash of the configuration, export/import giving the same bytes back (also
# for the older schemas of the fuzz corpus), each part reset and what a replay from the reset
# file then does, strict JSON errors with file:line:col and nothing written, and the refusal
# while another process (flock(1) here; a live daemon in vm_state) holds the state folder.
# usage: state_commands.sh TCESTD TCSIM SOURCE_DIR
set -euo pipefail
tcestd=$1 tcsim=$2 src=$3
py=/usr/bin/python3
work=$(mktemp -d)
holder=
trap '[ -n "$holder" ] && kill "$holder" 2>/dev/null; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$work"
mkdir -m 0700 st
sed -e "s|^dbc: *\(.*\)|dbc: $src/config/examples/\1|" "$src/config/examples/example_4wd.yaml" >cfg.yaml
# wear-50 cut to 6 launches, as state_resume: the table learns from the fourth launch on.
sed 's/^repeat: 60/repeat: 6/; s/^name: wear-50/name: wear-6/' \
  "$src/tools/tcsim/scenarios/wear-50.yaml" >wear-6.yaml
"$tcsim" --scenario wear-6.yaml --seed 1 --config "$src/config/examples/example_4wd.yaml" --out drive.log >/dev/null
"$tcestd" replay drive.log -c cfg.yaml --quiet --csv full.csv --state st/learned.state
sum() { sha256sum "$1" | cut -d' ' -f1; }
orig=$(sum st/learned.state)

# --- show -----------------------------------------------------------------------------
"$tcestd" state show st/learned.state -c cfg.yaml >show.txt
cat show.txt
grep -q '^schema    5, sequence ' show.txt || fail "schema 5 and a sequence"
# The configuration's hash, computed here from its files (the YAML, then the DBC it names),
# each as a little-endian u64 length and its bytes.
want_hash=$($py - cfg.yaml "$src/config/examples/example_4wd.dbc" <<'EOF'
import hashlib, struct, sys
h = hashlib.sha256()
for p in sys.argv[1:]:
    b = open(p, "rb").read()
    h.update(struct.pack("<Q", len(b)) + b)
print(h.hexdigest())
EOF
)
grep -qF "written by tcestd replay, version $("$tcestd" version | cut -d' ' -f2), configuration sha256 $want_hash" show.txt ||
  fail "provenance: replay, version, configuration hash $want_hash"
# Learned up to the log's last frame (its time, to the second).
last=$(tail -1 drive.log | sed 's/^(\([0-9]*\)\..*/\1/')
grep -qF "learned up to $(date -u -d "@$last" +%Y-%m-%dT%H:%M:%SZ)" show.txt || fail "learned-up-to time"
grep -q '(those of cfg.yaml)' show.txt || fail "identity matches the configuration"
# x_ct and its SD as the replay's last CSV row prints them (x_ct_mm 2, x_ct_sd_mm 18), the
# touchpoint being unchanged after the last update.
read -r csv_x csv_sd < <(tail -1 full.csv | awk -F, '{ printf "%.4f %.4f\n", $2, $18 }')
grep -qF "x_ct $csv_x mm, sigma $csv_sd mm" show.txt || fail "x_ct $csv_x mm, sigma $csv_sd mm as the CSV"
# The table learned: some node has samples, and its sigma is below the prior's 0.01.
awk '/slip rpm/ { t = 1; next } t && NF == 4 { if ($4 > 0 && $3 < 0.01) ok = 1 } END { exit !ok }' show.txt ||
  fail "a taught node with its sigma"

"$tcestd" state show st/learned.state --json -c cfg.yaml >show.json
$py - show.json show.txt <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
s = d["state"]
assert s["format"] == "tcestd learned state" and s["schema"] == 5, s
assert s["provenance"]["writer"] == "replay"
assert d["bytes"] > 48 and d["learned_until_utc"].endswith("Z")
nodes = len(s["axis_rpm"])
assert len(d["sigma"]["table_mu"]) == nodes == len(s["table"]["mu"])
# The text's table rows are the JSON's values, rounded.
rows = []
on = False
for line in open(sys.argv[2]):
    f = line.split()
    if "slip" in f:
        on = True
        continue
    if on and len(f) == 4:
        rows.append(f)
    elif on:
        break
assert len(rows) == nodes, rows
for k, r in enumerate(rows):
    assert abs(float(r[1]) - s["table"]["mu"][k]) < 1e-5, (r, k)
    assert abs(float(r[2]) - d["sigma"]["table_mu"][k]) < 1e-5, (r, k)
    assert int(r[3]) == s["table"]["counts"][k]
assert abs(d["sigma"]["touchpoint_x_ct_m"] * 1e3 - float(open(sys.argv[2]).read().split("x_ct ")[1].split()[0])) < 1e-4
print("show --json: %d nodes, the text's values" % nodes)
EOF

# --- export / import: the same bytes ----------------------------------------------------
"$tcestd" state export st/learned.state -o s.json
"$tcestd" state import s.json copy.state >/dev/null
cmp st/learned.state copy.state || fail "export then import is not byte-identical"
for f in "$src"/tests/fuzz/corpus/learned_state/schema-*; do
  "$tcestd" state export "$f" >old.json
  rm -f old.state
  "$tcestd" state import old.json old.state >/dev/null
  cmp "$f" old.state || fail "$(basename "$f"): export then import is not byte-identical"
done
echo "export/import: byte-identical for the replay's file and $(ls "$src"/tests/fuzz/corpus/learned_state/schema-* | wc -l) corpus files (schemas 1-5)"
# Import over a file keeps the old one aside.
"$tcestd" state import s.json copy.state >imp.txt
ls copy.state.import-* >/dev/null || fail "import keeps the old file aside"

# --- strict JSON: file:line:col, nothing written -----------------------------------------
# bad CASE EXPECTED-MESSAGE PYTHON-EDIT: the edit runs on the text of s.json.
cp st/learned.state target.state
before=$(sum target.state)
bad() {
  local name=$1 want=$2 edit=$3
  $py -c "import sys; t = open('s.json').read(); $edit; open('$name.json', 'w').write(t)"
  set +e
  "$tcestd" state import "$name.json" target.state >/dev/null 2>err.txt
  local rc=$?
  set -e
  [ $rc -eq 1 ] || fail "$name: exit $rc, expected 1"
  grep -qF -- "$want" err.txt || { cat err.txt; fail "$name: expected '$want'"; }
  grep -q "^nothing written" err.txt || fail "$name: says nothing written"
  [ "$(sum target.state)" = "$before" ] || fail "$name: target changed"
  [ "$(ls target.state* | wc -l)" -eq 1 ] || fail "$name: left a file beside the target"
  echo "  $name: $(head -1 err.txt)"
}
echo "refused imports:"
line_of() { grep -n "$1" s.json | head -1 | cut -d: -f1; }
bad unknown-key 'unknown key "theta_mm"' "t = t.replace('\"theta_nm\"', '\"theta_mm\"', 1)"
grep -qE "^unknown-key.json:$(line_of '"adaptive"'):[0-9]+: touchpoint.adaptive: unknown key \"theta_mm\", expected one of theta_nm" err.txt ||
  fail "unknown key at its line"
bad wrong-type "sequence: expected an integer, got a string" "t = t.replace('\"sequence\": ', '\"sequence\": \"', 1).replace(',\n  \"vehicle', '\",\n  \"vehicle', 1)"
grep -q "^wrong-type.json:$(line_of '"sequence"'):15: " err.txt || fail "wrong type at its line:col"
bad out-of-range "touchpoint.adaptive.decay: expected a share from 0 to 1, got 1.5" "import re; t = re.sub(r'\"decay\": [^,]*', '\"decay\": 1.5', t, count=1)"
bad format-version "format_version: expected 1 (this build reads that version), got 2" "t = t.replace('\"format_version\": 1', '\"format_version\": 2')"
bad schema "schema: expected a learned-state schema from 1 to 5, got 9" "t = t.replace('\"schema\": 5', '\"schema\": 9')"
bad trailing-comma "expected a key (a string), got '}'" "i = t.rindex('\\n}'); t = t[:i] + ',' + t[i:]"
bad duplicate-key "key \"sequence\" given twice (first at 5:3)" "t = t.replace('\"sequence\"', '\"sequence\": 1, \"sequence\"', 1)"
bad missing-key "table: missing key \"updates\"" "import re; t = re.sub(r'\n *\"updates\": [0-9]+,', '', t)"
bad truncated "expected ',' or '}', got the end of the file" "t = t[:t.index('\"table\"')].rstrip(' ,\\n')"
bad negative-count "table.counts[0]: expected an integer from 0 to 4294967295, got -1" "import re; t = re.sub(r'\"counts\": \[[0-9]+', '\"counts\": [-1', t)"
bad axis "axis_rpm[1]: expected a node above the one before (the axis increases strictly), got 0" "t = t.replace('\"axis_rpm\": [0, 5', '\"axis_rpm\": [0, 0')"
bad nodes "table.mu: expected 4 items (one per node of axis_rpm), got 3" "import re; t = re.sub(r'\"mu\": \[([^,]*), ', r'\"mu\": [', t)"
bad not-positive-definite "table.r_diag: expected R (r_diag, r_off) positive definite, it is not" "import re; t = re.sub(r'\"r_diag\": \[[^,]*', '\"r_diag\": [-1', t)"
bad identity "vehicle_identity: expected 16 lower-case hex digits" "t = t.replace('\"vehicle_identity\": \"', '\"vehicle_identity\": \"A', 1)"
bad not-json "expected a value (an object, array, string, number, true, false or null), got 'T'" "t = 'TCESTDLS'"
bad huge "expected a finite number, 1e999 is out of a double's range" "import re; t = re.sub(r'\"theta_nm\": [^,]*', '\"theta_nm\": 1e999', t, count=1)"

# --- reset, part by part ----------------------------------------------------------------
# A replay of the drive's first 60 s from each file; the columns of the touchpoint (x_ct, x_0,
# x_ct V, its SD: 2, 3, 17, 18) over the whole replay, and the table's own (mu_table and its
# SD: 22, 23) over the rows before the table first learns in either replay compared (its
# torques, and what it learns, follow the touchpoint's x_ct through the normal force).
first=$(head -1 drive.log | sed 's/^(\([0-9]*\)\..*/\1/')
awk -v end=$((first + 60)) '{ if (substr($1, 2) + 0 < end) print }' drive.log >short.log
replay_from() {  # FILE OUT.csv: a replay of short.log starting from a copy of FILE
  rm -f st/r.state
  [ -n "$1" ] && cp "$1" st/r.state
  "$tcestd" replay short.log -c cfg.yaml --quiet --csv "$2" --state st/r.state
}
tp=2,3,17,18
# same_table A.csv B.csv: columns 22-23 equal up to the first row where either table learned
# (table_flags, column 29, bit 0), with at least 200 such rows (2 s).
same_table() {
  local n
  n=$(paste -d, "$1" "$2" | awk -F, 'NR > 1 && ($29 % 2 == 1 || $60 % 2 == 1) { print NR - 1; exit }')
  n=${n:-$(wc -l <"$1")}
  [ "$n" -gt 200 ] || fail "$1, $2: the table learns within $n rows"
  cmp -s <(head -n "$n" "$1" | cut -d, -f22,23) <(head -n "$n" "$2" | cut -d, -f22,23)
}
replay_from st/learned.state from-full.csv
replay_from "" from-none.csv
cmp -s <(cut -d, -f$tp from-full.csv) <(cut -d, -f$tp from-none.csv) && fail "the learned touchpoint changes nothing"
same_table from-full.csv from-none.csv && fail "the learned table changes nothing"
for part in touchpoint table torque; do
  cp st/learned.state "st/$part.state"
  "$tcestd" state reset "st/$part.state" --part "$part" >reset.txt
  cat reset.txt
  aside=$(ls st/"$part".state.reset-*)
  [ "$(sum "$aside")" = "$orig" ] || fail "$part: the old file is kept aside byte for byte"
  "$tcestd" state show "st/$part.state" >show-$part.txt
  grep -q "written by tcestd reset" show-$part.txt || fail "$part: provenance says reset"
  replay_from "st/$part.state" "from-$part.csv"
done
grep -q "^touchpoint cleared" show-touchpoint.txt && grep -q "^table     mu_c" show-touchpoint.txt
grep -q "^table     cleared" show-table.txt && grep -q "^touchpoint adaptive" show-table.txt
grep -q "^torque    none (cleared" show-torque.txt
# A cleared part starts from the configuration, the others from the file.
cmp <(cut -d, -f$tp from-touchpoint.csv) <(cut -d, -f$tp from-none.csv) || fail "touchpoint reset: from the configuration"
same_table from-touchpoint.csv from-full.csv || fail "touchpoint reset: the table kept"
same_table from-table.csv from-none.csv || fail "table reset: from the configuration"
cmp <(cut -d, -f$tp from-table.csv) <(cut -d, -f$tp from-full.csv) || fail "table reset: the touchpoint kept"
cmp <(cut -d, -f$tp from-torque.csv) <(cut -d, -f$tp from-full.csv) || fail "torque reset: the touchpoint kept"
echo "reset --part: each cleared part replays as from no file, the others as from the whole file"
# The whole file: kept aside, removed.
cp st/learned.state st/whole.state
"$tcestd" state reset st/whole.state >/dev/null
[ ! -e st/whole.state ] || fail "a whole reset removes the file"
[ "$(sum st/whole.state.reset-*)" = "$orig" ] || fail "a whole reset keeps the file aside"
# Nothing to reset; a part of a file that does not load.
set +e
"$tcestd" state reset st/whole.state 2>err.txt; rc=$?
set -e
[ $rc -eq 1 ] && grep -q "nothing to reset" err.txt || fail "reset of no file"
printf 'garbage' >st/bad.state
set +e
"$tcestd" state reset st/bad.state --part table 2>err.txt; rc=$?
set -e
[ $rc -eq 1 ] && grep -q "reset it whole" err.txt && [ "$(cat st/bad.state)" = garbage ] || fail "part reset of a bad file"

# --- --instance, and the refusal while the folder is locked -------------------------------
mkdir -m 0700 -p root/car1
cp st/learned.state root/car1/learned.state
shown=$("$tcestd" state show --instance car1 --state-root root)  # whole: no SIGPIPE at grep -q
grep -q "^file      root/car1/learned.state" <<<"$shown" || fail "--instance"
# Another process holds the folder's lock, as `tcestd run` does while it runs (flock(2) on
# the folder, one process, so that killing it frees the lock).
$py -c 'import fcntl, os, sys, time
fd = os.open(sys.argv[1], os.O_RDONLY | os.O_DIRECTORY)
fcntl.flock(fd, fcntl.LOCK_EX)
time.sleep(120)' root/car1 &
holder=$!
for _ in $(seq 50); do flock -n root/car1 true 2>/dev/null || break; sleep 0.1; done
for cmd in "reset --instance car1 --state-root root" "reset --instance car1 --state-root root --part table" \
           "import s.json --instance car1 --state-root root"; do
  set +e
  # shellcheck disable=SC2086
  "$tcestd" state $cmd >/dev/null 2>err.txt; rc=$?
  set -e
  [ $rc -eq 1 ] || fail "state $cmd while locked: exit $rc"
  grep -qF "root/car1: refused: a running tcestd holds this state folder's lock" err.txt || fail "refusal message"
  grep -qF "systemctl stop tcestd@car1" err.txt || fail "refusal says how"
  [ "$(sum root/car1/learned.state)" = "$orig" ] && [ "$(ls root/car1 | wc -l)" -eq 1 ] || fail "nothing changed while locked"
done
echo "while locked: $(head -1 err.txt)"
"$tcestd" state show --instance car1 --state-root root >/dev/null || fail "show reads while locked"
# tcestd run refuses the folder as well (exit 2, before any socket).
set +e
timeout 20 "$tcestd" run -c cfg.yaml --state-dir root/car1 2>err.txt; rc=$?
set -e
[ $rc -eq 2 ] && grep -q "locked by another process" err.txt || fail "run on a locked folder: exit $rc"
kill "$holder"
wait "$holder" 2>/dev/null || true
holder=
"$tcestd" state reset --instance car1 --state-root root --part table >/dev/null || fail "reset once unlocked"
# Usage errors.
for args in "show" "reset x --part clutch" "show --instance a/b" "show x --state-root r" "frob x"; do
  set +e
  # shellcheck disable=SC2086
  "$tcestd" state $args >/dev/null 2>&1; rc=$?
  set -e
  [ $rc -eq 2 ] || fail "state $args: exit $rc, expected 2"
done
echo "state commands: show, export/import, reset per part, refusals checked"
