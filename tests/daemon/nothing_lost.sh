#!/usr/bin/env bash
# Nothing a user owns is lost (docs/files.md): an output that is an input is refused, a run
# that fails or is interrupted leaves the files already there as they were and no temporary
# behind, a file that is not a candump log is an error, standard output's write errors are
# seen, and the exit codes are the README's. usage: nothing_lost.sh TCESTD SOURCE_DIR
set -euo pipefail
tcestd=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$work"
cp "$src/config/examples/example_4wd.yaml" "$src/config/examples/example_4wd.dbc" .
cp "$src/data/drives/demo.log" demo.log
cp "$src/tests/data/golden/short.log" short.log
cfg=example_4wd.yaml
sum() { sha256sum "$1" | cut -d' ' -f1; }
# run CMD...: its exit code in $rc, stderr in err.txt, stdout in out.txt
run() {
  set +e
  "$@" >out.txt 2>err.txt
  rc=$?
  set -e
}
expect() {  # expect CODE WHAT
  [ "$rc" -eq "$1" ] || fail "$2: exit $rc, expected $1; stderr: $(head -5 err.txt)"
}
no_temporaries() {
  local left
  left=$(find "$work" -name '.*.tcestd-*' | head -3)
  [ -z "$left" ] || fail "$1: temporary files left: $left"
}

# The reference outputs of the demo drive, and how long its replay takes here (ms).
t0=$(date +%s%N)
"$tcestd" replay demo.log -c $cfg --quiet --out ref.log --csv ref.csv
replay_ms=$((($(date +%s%N) - t0) / 1000000 + 1))
ref_log=$(sum ref.log) ref_csv=$(sum ref.csv)

# 1. An output that is an input is refused before anything starts, with both names.
cfg_sum=$(sum $cfg) dbc_sum=$(sum example_4wd.dbc) short_sum=$(sum short.log)
run "$tcestd" replay short.log -c $cfg --out short.log
expect 2 "--out the log"
grep -q "^tcestd: --out short.log is the same file as the log (short.log)" err.txt || fail "--out the log: $(cat err.txt)"
[ "$(sum short.log)" = "$short_sum" ] || fail "--out the log changed the log"
run "$tcestd" replay short.log -c $cfg --csv $cfg
expect 2 "--csv the configuration"
grep -q "is the same file as the configuration" err.txt || fail "--csv the config: $(cat err.txt)"
printf 'base: %s\n' "$cfg" >layer.yaml
run "$tcestd" replay short.log -c layer.yaml --csv $cfg
expect 2 "--csv the base of a layered configuration"
grep -q "is the same file as the base configuration" err.txt || fail "--csv the base: $(cat err.txt)"
[ "$(sum $cfg)" = "$cfg_sum" ] || fail "--csv the base changed the base"
run "$tcestd" replay short.log -c $cfg --csv example_4wd.dbc
expect 2 "--csv the DBC"
grep -q "is the same file as the DBC file" err.txt || fail "--csv the DBC: $(cat err.txt)"
ln -s short.log link.log
ln short.log hard.log
run "$tcestd" replay short.log -c $cfg --out link.log
expect 2 "--out a symlink to the log"
run "$tcestd" replay short.log -c $cfg --out hard.log
expect 2 "--out a hard link to the log"
run "$tcestd" replay short.log -c $cfg --out same.out --csv ./same.out
expect 2 "--out and --csv the same new file"
grep -q "each output needs its own file" err.txt || fail "--out = --csv: $(cat err.txt)"
[ ! -e same.out ] || fail "--out = --csv wrote a file"
run "$tcestd" replay short.log -c $cfg --state $cfg
expect 2 "--state the configuration"
run "$tcestd" calibrate short.log -c $cfg --speed-ref GNSS_REF.GNSS_SPEED -o $cfg
expect 2 "calibrate -o the configuration"
run "$tcestd" calibrate-actuator short.log -c $cfg -o short.log
expect 2 "calibrate-actuator -o the log"
[ "$(sum $cfg)" = "$cfg_sum" ] && [ "$(sum example_4wd.dbc)" = "$dbc_sum" ] &&
  [ "$(sum short.log)" = "$short_sum" ] || fail "an input changed"
rm link.log hard.log
# Standard input and standard output are the files behind them.
set +e
"$tcestd" replay - -c $cfg --out short.log <short.log 2>err.txt
rc=$?
set -e
expect 2 "--out the file behind standard input"
[ "$(sum short.log)" = "$short_sum" ] || fail "--out the file behind standard input changed it"
set +e
"$tcestd" replay short.log -c $cfg --out - >>short.log 2>err.txt
rc=$?
set -e
expect 2 "--out - appended to the log"
[ "$(sum short.log)" = "$short_sum" ] || fail "--out - >> the log changed it"
"$tcestd" replay short.log -c $cfg --quiet --out short-ref.log
cat short.log | "$tcestd" replay - -c $cfg --out - --quiet | cat >piped.log || fail "replay - --out - through pipes"
[ "$(sum piped.log)" = "$(sum short-ref.log)" ] || fail "replay - --out - through pipes differs"
run "$tcestd" replay short.log -c $cfg --out - --csv -
expect 2 "--out - --csv -"
# Options given twice or with an empty value are usage errors.
run "$tcestd" replay short.log -c $cfg --out ''
expect 2 "--out ''"
run "$tcestd" replay short.log -c $cfg -c $cfg
expect 2 "-c given twice"
grep -q "given twice" err.txt || fail "-c twice: $(cat err.txt)"

# A symlinked output is followed: the file it names is replaced, the link stays a link.
cp ref.csv target.csv
echo stale >target.csv
ln -s target.csv via.csv
"$tcestd" replay demo.log -c $cfg --quiet --csv via.csv
[ -L via.csv ] && [ "$(sum target.csv)" = "$ref_csv" ] || fail "output through a symlink"
rm via.csv target.csv
# A folder is not an output.
mkdir folder
run "$tcestd" replay short.log -c $cfg --csv folder
expect 2 "--csv a folder (refused before the replay)"
[ ! -s out.txt ] || fail "a refused output printed a summary: $(cat out.txt)"
grep -q "folder: a folder, expected a regular file to write" err.txt || fail "--csv folder: $(cat err.txt)"
rmdir folder

# 2. A run that fails leaves the files already there as they were.
cp ref.log prev.log
run "$tcestd" replay missing.log -c $cfg --out prev.log --csv prev.csv
expect 1 "missing log"
[ "$(sum prev.log)" = "$ref_log" ] || fail "a failed replay truncated prev.log"
[ ! -e prev.csv ] || fail "a failed replay created prev.csv"
# A bad line half-way: no partial output, and the summary says nothing was written.
{ head -3000 demo.log; echo "(1765000000.500000) can0 0B0#00112"; sed -n '3001,$p' demo.log; } >bad.log
echo kept >kept.csv
run "$tcestd" replay bad.log -c $cfg --out kept.log --csv kept.csv
expect 1 "bad line"
[ "$(cat kept.csv)" = kept ] || fail "a replay stopped by a bad line replaced kept.csv"
[ ! -e kept.log ] || fail "a replay stopped by a bad line created kept.log"
grep -q "not written kept.csv" out.txt || fail "summary of a failed replay: $(grep -i wrote out.txt)"
if grep -q "wrote " out.txt; then fail "a failed replay's summary says 'wrote'"; fi
no_temporaries "failed replays"

# 5. A file-size limit is a write error naming the file, not a silent kill; nothing replaced.
echo old >big.csv
set +e
(ulimit -f 100; exec "$tcestd" replay demo.log -c $cfg --quiet --csv big.csv) 2>err.txt
rc=$?
set -e
expect 1 "ulimit -f"
grep -q "big.csv: write error: File too large" err.txt || fail "ulimit -f message: $(cat err.txt)"
[ "$(cat big.csv)" = old ] || fail "ulimit -f replaced big.csv"
no_temporaries "ulimit -f"

# A run that fails after one output is whole replaces neither: here the CSV cannot be
# written (/dev/full is written in place), so the log must stay as it was.
if [ -w /dev/full ]; then
  echo previous >pair.log
  run "$tcestd" replay demo.log -c $cfg --quiet --out pair.log --csv /dev/full
  expect 1 "--csv /dev/full beside --out"
  [ "$(cat pair.log)" = previous ] || fail "a failed replay replaced one of its outputs"
fi
# A reader of standard output that goes away (SIGPIPE) is an interrupt like the others.
set +e
"$tcestd" replay demo.log -c $cfg --out - --csv pipe-cut.csv 2>err.txt | head -c 100 >/dev/null
rc=${PIPESTATUS[0]}
set -e
expect 141 "SIGPIPE"
grep -q "interrupted by SIGPIPE: pipe-cut.csv not written" err.txt || fail "SIGPIPE message: $(cat err.txt)"
[ ! -e pipe-cut.csv ] || fail "SIGPIPE left pipe-cut.csv"
no_temporaries "SIGPIPE"
# An interrupted calibration names its -o (opened at the start) and leaves it as it was.
mkfifo cal.fifo
echo "# earlier" >cal.yaml
set +e
"$tcestd" calibrate cal.fifo -c $cfg --speed-ref GNSS_REF.GNSS_SPEED -o cal.yaml 2>err.txt &
pid=$!
exec 3>cal.fifo
head -2000 demo.log >&3
sleep 0.3
kill -INT $pid
wait $pid
rc=$?
exec 3>&-
set -e
expect 130 "interrupted calibrate"
grep -q "interrupted by SIGINT: cal.yaml not written" err.txt || fail "calibrate interrupt message: $(cat err.txt)"
[ "$(cat cal.yaml)" = "# earlier" ] || fail "an interrupted calibrate changed cal.yaml"
no_temporaries "interrupted calibrate"

# Two replays to the same outputs at once: each output is whole, never spliced.
"$tcestd" replay demo.log -c $cfg --quiet --out two.log --csv two.csv &
p1=$!
"$tcestd" replay demo.log -c $cfg --quiet --out two.log --csv two.csv &
p2=$!
wait $p1 || fail "first concurrent replay"
wait $p2 || fail "second concurrent replay"
[ "$(sum two.log)" = "$ref_log" ] && [ "$(sum two.csv)" = "$ref_csv" ] || fail "concurrent replays spliced a file"

# An interrupted replay (SIGINT or SIGTERM at a random moment, many times): each output is
# either the file that was there or the whole new one, never a piece; no temporary is left;
# the exit code is 128 + the signal, or 0 when the replay had finished.
echo previous >int.log
echo previous >int.csv
interrupted=0 named=0
for k in $(seq 1 30); do
  sig=$([ $((k % 2)) -eq 0 ] && echo INT || echo TERM)
  "$tcestd" replay demo.log -c $cfg --quiet --out int.log --csv int.csv 2>err.txt &
  pid=$!
  # A moment anywhere in the replay, and a little past its end.
  delay=$((RANDOM % (replay_ms * 11 / 10 + 1)))
  sleep "$((delay / 1000)).$(printf '%03d' $((delay % 1000)))"
  kill -s $sig $pid 2>/dev/null || true
  set +e
  wait $pid
  rc=$?
  set -e
  want=$([ $sig = INT ] && echo 130 || echo 143)
  if [ $rc -eq 0 ]; then
    [ "$(sum int.log)" = "$ref_log" ] && [ "$(sum int.csv)" = "$ref_csv" ] || fail "run $k: finished but outputs differ"
  else
    [ $rc -eq "$want" ] || fail "run $k: SIG$sig gave exit $rc: $(cat err.txt)"
    interrupted=$((interrupted + 1))
    # The line names what was not written (nothing, when the signal came before main()).
    grep -qE "^tcestd: interrupted by SIG$sig(: (int.log|int.csv|int.log, int.csv) not written|$)" err.txt ||
      [ ! -s err.txt ] || fail "run $k: message $(cat err.txt)"
    grep -q "int.log, int.csv not written" err.txt && named=$((named + 1))
    for f in int.log int.csv; do
      s=$(sum $f)
      ref=$([ $f = int.log ] && echo "$ref_log" || echo "$ref_csv")
      [ "$(cat $f)" = previous ] || [ "$s" = "$ref" ] || fail "run $k: $f is neither the old file nor the whole new one"
    done
  fi
  no_temporaries "interrupted run $k"
done
[ $named -gt 0 ] || fail "no run was interrupted while writing: the signals all came too early or too late"
echo "nothing_lost: $interrupted of 30 replays interrupted ($named while writing both outputs), every output whole (replay $replay_ms ms)"

# 3, 4, 12. --state is a regular file or a free name in a folder of the user's own, checked
# before the replay runs; nothing at the path is renamed or replaced when it is refused.
mkdir -m 0700 st
run "$tcestd" replay short.log -c $cfg --state st
expect 2 "--state a folder"
grep -q "^tcestd: st: a folder" err.txt && [ -d st ] || fail "--state a folder: $(cat err.txt)"
run "$tcestd" replay short.log -c $cfg --state nowhere/c.state
expect 2 "--state in a missing folder"
grep -q "a learned-state folder must exist" err.txt && [ ! -e nowhere ] || fail "--state in a missing folder: $(cat err.txt)"
mkdir -m 1777 open
run "$tcestd" replay short.log -c $cfg --state open/c.state
expect 2 "--state in a world-writable folder"
grep -q "group- or world-writable" err.txt || fail "--state in a 1777 folder: $(cat err.txt)"
ln -s short.log st/link.state
run "$tcestd" replay short.log -c $cfg --state st/link.state
expect 2 "--state a symbolic link"
[ -L st/link.state ] && [ "$(sum short.log)" = "$short_sum" ] || fail "--state a link: moved or changed"
if [ "$(id -u)" -eq 0 ]; then
  # A device node of our own (as /dev/null, which a root replay must never move).
  mknod st/null c 1 3
  run "$tcestd" replay short.log -c $cfg --state st/null
  expect 2 "--state a character device"
  [ -c st/null ] || fail "--state a device: the node was moved"
fi
# A link planted at the temporary name is never followed: the save is refused, the decoy kept.
echo decoy >decoy
ln -s "$work/decoy" st/c.state.tmp
run "$tcestd" replay demo.log -c $cfg --quiet --state st/c.state
expect 2 "a link at STATE.tmp (refused before the replay)"
[ "$(cat decoy)" = decoy ] || fail "the state save wrote through a link at STATE.tmp"
grep -q "c.state.tmp: a symbolic link holds the learned state's temporary name" err.txt || fail "a link at STATE.tmp: $(cat err.txt)"
rm st/c.state.tmp
"$tcestd" replay demo.log -c $cfg --quiet --state st/c.state || fail "--state in a folder of our own"
[ -f st/c.state ] || fail "--state not saved"

# 9. A file that is not a candump log is an error, not an empty success.
head -c 200000 /dev/urandom | tr -d '(' >random.bin
run "$tcestd" replay random.bin -c $cfg --csv r.csv
expect 1 "random bytes"
grep -qE "random.bin: (no CAN frame in [0-9]+ lines|.*line longer)" err.txt || fail "random bytes: $(cat err.txt)"
[ ! -e r.csv ] || fail "random bytes wrote r.csv"
: >empty.log
run "$tcestd" replay empty.log -c $cfg
expect 1 "empty log"
grep -q "empty.log: empty, expected a candump log" err.txt || fail "empty log: $(cat err.txt)"
run "$tcestd" replay /dev/zero -c $cfg
expect 1 "a character device as the log"
grep -q "/dev/zero: a character device, expected a candump, ASC or BLF log" err.txt || fail "/dev/zero log: $(cat err.txt)"
# A pipe is a log ("-" is standard input).
set +e
"$tcestd" replay - -c $cfg --quiet --csv pipe.csv <demo.log
rc=$?
set -e
expect 0 "log from standard input"
[ "$(sum pipe.csv)" = "$ref_csv" ] || fail "log from a pipe differs"

# 11. Standard output's write errors are seen.
if [ -w /dev/full ]; then
  run sh -c "'$tcestd' dbc -c $cfg >/dev/full"
  expect 1 "dbc > /dev/full"
  grep -q "standard output: write error: No space left on device" err.txt || fail "dbc > /dev/full: $(cat err.txt)"
  run "$tcestd" replay short.log -c $cfg --csv /dev/full
  expect 1 "--csv /dev/full"
  grep -q "/dev/full: write error: No space left on device" err.txt || fail "--csv /dev/full: $(cat err.txt)"
  if grep -q "wrote /dev/full" out.txt; then fail "'wrote /dev/full' printed"; fi
fi

# 12. One set of exit codes: nothing fitted is 3 for both calibrations, and -o is not
# replaced by a fragment of refusals.
echo "# a good earlier calibration" >frag.yaml
run "$tcestd" calibrate-actuator short.log -c $cfg -o frag.yaml
expect 3 "calibrate-actuator with nothing fitted"
grep -q "nothing fitted: frag.yaml not written" err.txt || fail "calibrate-actuator message: $(cat err.txt)"
[ "$(cat frag.yaml)" = "# a good earlier calibration" ] || fail "calibrate-actuator replaced frag.yaml"
run "$tcestd" calibrate short.log -c $cfg --speed-ref GNSS_REF.GNSS_SPEED --driven rear -o frag.yaml
[ $rc -eq 0 ] || [ $rc -eq 3 ] || fail "calibrate on short.log: exit $rc: $(cat err.txt)"
echo "nothing_lost: all checks passed"
