#!/usr/bin/env bash
# The DBC side of the command line (docs/dbc.md): check-config lists DBC warnings, replay says
# how many there are, --strict-dbc refuses them, and dbc-dump shows a file as text and as JSON
# of exactly the documented schema.
set -euo pipefail
tcestd=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# The example beside a second DBC with 13 problems in messages no input uses.
cp "$src/config/examples/example_4wd.dbc" "$work/"
{
  printf 'BO_ 1275 2017_5: 8 XXX\n SG_ 5_SEC_DISABLE_TIMER : 45|3@0+ (1,0) [0|7] "" XXX\n'
  printf ' SG_ NEW_SIGNAL_4 : 56|5@0+ (1,0) [0|255] "" XXX\n'
  for i in 1 2 3 4 5 6 7 8 9; do printf 'CM_ SG_ 1492 LEAD_CAR_%s "x";\n' "$i"; done
  printf 'VAL_ 1275 5_SEC_DISABLE_TIMER 0 "off" 1 "on"\n'
} >"$work/extra.dbc"
sed 's/^dbc: example_4wd.dbc.*/dbc: [example_4wd.dbc, extra.dbc]/' \
  "$src/config/examples/example_4wd.yaml" >"$work/cfg.yaml"
grep -q '^dbc: \[example_4wd.dbc, extra.dbc\]' "$work/cfg.yaml" || fail "sed of the dbc line"

"$tcestd" check-config "$work/cfg.yaml" >"$work/check.txt" || fail "check-config refused: $(cat "$work/check.txt")"
[ "$(grep -c ': warning: ' "$work/check.txt")" -eq 10 ] || fail "first ten listed: $(cat "$work/check.txt")"
grep -q "^$work/extra.dbc:1:10: warning: .*'2017_5' begins with a digit" "$work/check.txt" ||
  fail "file:line:col of the first warning: $(head -3 "$work/check.txt")"
grep -qx '\.\.\. and 3 more' "$work/check.txt" || fail "count of the rest: $(cat "$work/check.txt")"
grep -q '^13 DBC warnings' "$work/check.txt" || fail "total"
grep -q ': valid (' "$work/check.txt" || fail "valid line"

# --strict-dbc: the same problems are errors, exit 2; so is the configuration key.
set +e
"$tcestd" check-config --strict-dbc "$work/cfg.yaml" >/dev/null 2>"$work/strict.txt"
rc=$?
set -e
[ $rc -eq 2 ] || fail "check-config --strict-dbc exit $rc, expected 2"
[ "$(grep -c "^$work/extra.dbc:" "$work/strict.txt")" -eq 13 ] || fail "strict errors: $(cat "$work/strict.txt")"
{ echo "strict_dbc: true"; cat "$work/cfg.yaml"; } >"$work/strict.yaml"
if "$tcestd" check-config "$work/strict.yaml" >/dev/null 2>&1; then fail "strict_dbc: true accepted"; fi

# replay: one summary line on stderr, the outputs as without the warnings.
printf '(0.000000) can0 0B0#0000000000000000\n' >"$work/one.log"
"$tcestd" replay "$work/one.log" -c "$work/cfg.yaml" --quiet 2>"$work/replay.txt" ||
  fail "replay: $(cat "$work/replay.txt")"
grep -qx 'extra.dbc: 13 DBC warnings (check-config lists them)' "$work/replay.txt" ||
  fail "replay summary: $(cat "$work/replay.txt")"
[ "$(wc -l <"$work/replay.txt")" -eq 1 ] || fail "one line: $(cat "$work/replay.txt")"
if "$tcestd" replay "$work/one.log" -c "$work/cfg.yaml" --quiet --strict-dbc 2>/dev/null; then
  fail "replay --strict-dbc accepted"
fi

# dbc-dump: text, then JSON of exactly the schema of docs/dbc.md.
"$tcestd" dbc-dump "$work/extra.dbc" >"$work/dump.txt"
grep -q 'Name: *2017_5' "$work/dump.txt" || fail "dump: message"
grep -q 'Id: *0x4fb' "$work/dump.txt" || fail "dump: hex id"
grep -q "^$work/extra.dbc:3:21: .*'NEW_SIGNAL_4' is dropped" "$work/dump.txt" || fail "dump: warning"
"$tcestd" dbc-dump --json "$src/config/examples/example_4wd.dbc" >"$work/dump.json"
"$tcestd" dbc-dump --json "$work/extra.dbc" >"$work/extra.json"
/usr/bin/python3 - "$work/dump.json" "$work/extra.json" <<'PY' || fail "dbc-dump --json schema"
import json, sys
top = {"messages", "warnings"}
msg = {"id", "extended", "name", "length", "signals"}
sig = {"name", "start_bit", "length", "byte_order", "signed", "factor", "offset", "minimum",
       "maximum", "unit"}
warn = {"line", "column", "message"}
for path in sys.argv[1:]:
    d = json.load(open(path, encoding="utf-8"))
    assert set(d) == top, d.keys()
    for m in d["messages"]:
        assert set(m) == msg, m.keys()
        assert isinstance(m["id"], int) and isinstance(m["extended"], bool)
        for s in m["signals"]:
            assert set(s) == sig, s.keys()
            assert s["byte_order"] in ("intel", "motorola") and isinstance(s["signed"], bool)
    for w in d["warnings"]:
        assert set(w) == warn, w.keys()
example = json.load(open(sys.argv[1]))
wheel = next(m for m in example["messages"] if m["name"] == "WHEEL_SPEEDS")
assert wheel["id"] == 176 and wheel["length"] == 8 and not wheel["extended"], wheel
fl = wheel["signals"][0]
assert fl == {"name": "WHL_SPD_FL", "start_bit": 0, "length": 16, "byte_order": "intel",
              "signed": False, "factor": 0.01, "offset": 0, "minimum": 0, "maximum": 655.34,
              "unit": "rad/s"}, fl
assert example["warnings"] == []
assert len(json.load(open(sys.argv[2]))["warnings"]) == 13
PY
set +e
"$tcestd" dbc-dump "$work/nowhere.dbc" 2>/dev/null; rc=$?
"$tcestd" dbc-dump 2>/dev/null; rc2=$?
set -e
[ $rc -eq 1 ] || fail "dbc-dump of a missing file exit $rc, expected 1"
[ $rc2 -eq 2 ] || fail "dbc-dump without a file exit $rc2, expected 2"
# The help captured first: grep -q leaves at its match, and tcestd writing the rest of the help
# into the closed pipe would fail the pipeline (SIGPIPE under pipefail).
help=$("$tcestd" --help)
grep -q 'dbc-dump FILE \[--json\]' <<<"$help" || fail "--help names dbc-dump"
echo "cli_dbc: ok"
