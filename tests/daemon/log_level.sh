#!/usr/bin/env bash
# The log's level as a user sets it (docs/live.md "Logs"): --log-level on the command line,
# logging.level in the configuration, the command line winning; bad levels refused.
set -euo pipefail
tcestd=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cfg=$src/config/examples/example_4wd.yaml
fail() { echo "FAIL: $*" >&2; exit 1; }
cp "$src/config/examples/example_4wd.dbc" "$work/"

# A log with one bad line: --skip-bad-lines warns "1 bad log lines skipped" on standard error.
head -100 "$src/tests/data/golden/short.log" >"$work/bad.log"
echo "(1765000000.500000) can0 0B0#00112" >>"$work/bad.log"
replay() { "$tcestd" replay "$work/bad.log" --skip-bad-lines --quiet "$@"; }

replay -c "$cfg" 2>"$work/err.txt"
grep -q "^tcestd: 1 bad log lines skipped$" "$work/err.txt" || fail "default: $(cat "$work/err.txt")"
replay -c "$cfg" --log-level error 2>"$work/err.txt"
[ ! -s "$work/err.txt" ] || fail "--log-level error wrote: $(cat "$work/err.txt")"
replay --log-level warning -c "$cfg" 2>"$work/err.txt"
grep -q "1 bad log lines skipped" "$work/err.txt" || fail "--log-level warning: $(cat "$work/err.txt")"

# The configuration's level, and the command line's over it.
{ cat "$cfg"; printf '\nlogging:\n  level: error\n'; } >"$work/quiet.yaml"
"$tcestd" check-config "$work/quiet.yaml" >/dev/null || fail "logging.level: error refused"
replay -c "$work/quiet.yaml" 2>"$work/err.txt"
[ ! -s "$work/err.txt" ] || fail "logging.level error wrote: $(cat "$work/err.txt")"
replay -c "$work/quiet.yaml" --log-level info 2>"$work/err.txt"
grep -q "^tcestd: 1 bad log lines skipped$" "$work/err.txt" ||
  fail "--log-level info does not win over logging.level: $(cat "$work/err.txt")"

# off writes nothing, not even an error; the exit code still says it.
set +e
"$tcestd" replay /nonexistent.log -c "$cfg" --quiet --log-level off 2>"$work/err.txt"
rc=$?
set -e
[ $rc -eq 1 ] && [ ! -s "$work/err.txt" ] || fail "off: exit $rc, $(cat "$work/err.txt")"

# A bad level on the command line is a usage error (exit 2), on any command.
for args in "check-config $cfg --log-level loud" "dbc --log-level" "state show x --log-level WARN" \
  "replay x.log -c $cfg --log-level info --log-level error"; do
  set +e
  # shellcheck disable=SC2086
  "$tcestd" $args >/dev/null 2>"$work/err.txt"
  rc=$?
  set -e
  [ $rc -eq 2 ] || fail "'$args': exit $rc, expected 2"
  grep -q "^tcestd: --log-level" "$work/err.txt" || fail "'$args': $(head -1 "$work/err.txt")"
  grep -q "^usage: tcestd" "$work/err.txt" || fail "'$args': no usage text"
done
"$tcestd" check-config "$cfg" --log-level loud 2>"$work/err.txt" || true
head -1 "$work/err.txt" |
  grep -qx "tcestd: --log-level: expected one of trace | debug | info | warning | error | off, got 'loud'" ||
  fail "bad level message: $(head -1 "$work/err.txt")"

# ... in the configuration, an error at its file:line:col.
{ cat "$cfg"; printf '\nlogging:\n  level: loud\n'; } >"$work/loud.yaml"
line=$(grep -n "^  level: loud" "$work/loud.yaml" | cut -d: -f1)
set +e
"$tcestd" check-config "$work/loud.yaml" 2>"$work/err.txt"
rc=$?
set -e
[ $rc -eq 2 ] || fail "logging.level loud: exit $rc"
grep -qx "$work/loud.yaml:$line:10: expected one of trace | debug | info | warning | error | off for 'logging.level', got 'loud'" \
  "$work/err.txt" || fail "logging.level loud: $(cat "$work/err.txt")"
{ cat "$cfg"; printf '\nlogging:\n  levle: info\n'; } >"$work/typo.yaml"
set +e
"$tcestd" check-config "$work/typo.yaml" 2>"$work/err.txt"
rc=$?
set -e
[ $rc -eq 2 ] && grep -q "unknown key 'levle' in 'logging'" "$work/err.txt" ||
  fail "logging.levle: exit $rc, $(cat "$work/err.txt")"
echo "log_level: ok"
