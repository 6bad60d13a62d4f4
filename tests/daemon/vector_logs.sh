#!/usr/bin/env bash
# Vector logs in (docs/files.md "Log formats"): the bundled drive and a real car's log,
# converted by python-can (tests/daemon/vector_convert.py) to ASC and to BLF, each replay to
# the CSV of the candump replay byte for byte; the format comes from the content (the
# converted files are named .log); bad lines and objects are named by file:line:col or
# file:offset, stop the replay or are counted with --skip-bad-lines; --channel-map names
# channels; every kind of frame reads as from the candump log, from python-can's files and
# from can-utils' log2asc. usage: vector_logs.sh TCESTD SOURCE_DIR
set -euo pipefail
tcestd=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# Both formats keep local time; writer and reader share this zone.
export TZ=UTC
convert=$src/tests/daemon/vector_convert.py
cd "$work"
run() {  # run CMD...: exit code in $rc, stdout in out.txt, stderr in err.txt
  set +e
  "$@" >out.txt 2>err.txt
  rc=$?
  set -e
}

# 1. The same CSV from each format, for the bundled drive and a real car.
same_csv() {  # same_csv NAME LOG CONFIG
  local name=$1 log=$2 cfg=$3
  "$tcestd" replay "$log" -c "$cfg" --quiet --csv "$name.csv"
  local frames
  frames=$(grep -c '^(' "$log")
  for fmt in asc blf; do
    /usr/bin/python3 "$convert" $fmt "$log" "$name-$fmt.log" >/dev/null
    run "$tcestd" replay "$name-$fmt.log" -c "$cfg" --csv "$name-$fmt.csv"
    [ "$rc" -eq 0 ] || fail "$name $fmt replay: exit $rc: $(cat err.txt)"
    local upper=${fmt^^}
    grep -q "^  log       $upper, .* $frames frames over" out.txt ||
      fail "$name $fmt: not read as $upper with $frames frames: $(head -3 out.txt)"
    if ! cmp "$name.csv" "$name-$fmt.csv"; then
      diff "$name.csv" "$name-$fmt.csv" | head -6
      fail "$name: the $upper replay's CSV differs from the candump replay's"
    fi
  done
  echo "$name: ASC and BLF replays give the candump replay's CSV ($(($(wc -l <"$name.csv") - 1)) rows, $frames frames)"
}
same_csv demo "$src/data/drives/demo.log" "$src/config/examples/example_4wd_calibrated.yaml"
ford=$src/../shared/data/real/ford_fusion_2017/acc_on_going_at_50km_per_hour.candump
if [ -f "$ford" ]; then
  same_csv ford "$ford" "$src/config/vehicles/ford_fusion_2017.yaml"
else
  echo "ford: $ford not here; the real-car cross-check is left out"
fi
cfg=$src/config/examples/example_4wd_calibrated.yaml
frames=$(grep -c '^(' "$src/data/drives/demo.log")

# 2. A bad ASC line: the replay stops at file:line:col; --skip-bad-lines counts it and loses
# only that line's frame.
awk 'NR == 200 { sub(/ d 8 /, " d 8 ZZ ") } { print }' demo-asc.log >bad.asc
line=$(awk 'NR == 200 { print; exit }' bad.asc)
col=$(awk -v l="$line" 'BEGIN { print index(l, "ZZ") }')
run "$tcestd" replay bad.asc -c "$cfg" --csv bad.csv
[ "$rc" -eq 1 ] || fail "bad ASC line: exit $rc"
grep -q "^bad.asc:200:$col: expected a data byte" err.txt || fail "bad ASC line: $(cat err.txt)"
[ ! -e bad.csv ] || fail "bad ASC line: a CSV was written"
run "$tcestd" replay bad.asc -c "$cfg" --skip-bad-lines
[ "$rc" -eq 0 ] || fail "bad ASC line skipped: exit $rc: $(cat err.txt)"
grep -q "$((frames - 1)) frames over .*; 1 BAD LINES skipped" out.txt || fail "skip summary: $(head -3 out.txt)"
grep -q "bad.asc:200:$col: expected a data byte" out.txt || fail "skipped line not named: $(head -4 out.txt)"
grep -q "tcestd: 1 bad log lines skipped" err.txt || fail "skip notice: $(cat err.txt)"

# 3. A truncated BLF: the frames before the cut are read, the cut is named by its offset.
size=$(stat -c %s demo-blf.log)
head -c $((size - 1000)) demo-blf.log >cut.blf
run "$tcestd" replay cut.blf -c "$cfg"
[ "$rc" -eq 1 ] || fail "truncated BLF: exit $rc"
grep -qE "^cut.blf:[0-9]+: the file ends inside this object" err.txt || fail "truncated BLF: $(cat err.txt)"
run "$tcestd" replay cut.blf -c "$cfg" --skip-bad-lines
[ "$rc" -eq 0 ] || fail "truncated BLF skipped: exit $rc"
grep -q "1 BAD OBJECTS skipped" out.txt || fail "truncated BLF summary: $(head -3 out.txt)"
got=$(sed -n 's/^  log       BLF, [0-9]* objects, \([0-9]*\) frames.*/\1/p' out.txt)
[ "$got" -gt $((frames / 2)) ] && [ "$got" -lt "$frames" ] || fail "truncated BLF: $got frames of $frames"

# 4. Corrupt compressed data: that container is reported by its offset and skipped, the
# containers after it are read.
first=$(/usr/bin/python3 -c '
import struct, sys
d = open(sys.argv[1], "rb").read()
size = struct.unpack_from("<L", d, 4)[0]
print(size + 40)' demo-blf.log)  # inside the first container's zlib data
cp demo-blf.log corrupt.blf
printf '\xff\xff\xff\xff\xff\xff\xff\xff' | dd of=corrupt.blf bs=1 seek="$first" conv=notrunc status=none
run "$tcestd" replay corrupt.blf -c "$cfg" --skip-bad-lines
[ "$rc" -eq 0 ] || fail "corrupt BLF: exit $rc: $(cat err.txt)"
grep -qE "corrupt.blf:144: the container's zlib data is corrupt" out.txt || fail "corrupt BLF: $(head -4 out.txt)"
got=$(sed -n 's/^  log       BLF, [0-9]* objects, \([0-9]*\) frames.*/\1/p' out.txt)
[ "$got" -gt $((frames / 2)) ] && [ "$got" -lt "$frames" ] || fail "corrupt BLF: $got frames of $frames"

# 5. Channels: channel 1 is can0; --channel-map names it otherwise.
run "$tcestd" replay demo-blf.log -c "$cfg" --channel-map 1=can3
grep -q "0 used, 0 with IDs no input uses, $frames on other interfaces" out.txt ||
  fail "--channel-map 1=can3: $(sed -n 3p out.txt)"
"$tcestd" replay demo-asc.log -c "$cfg" --channel-map 2=can1,1=can0 --quiet --csv mapped.csv
cmp demo.csv mapped.csv || fail "--channel-map 1=can0 changed the CSV"
run "$tcestd" replay demo-asc.log -c "$cfg" --channel-map 1=can0,1=can1
[ "$rc" -eq 2 ] && grep -q "channel 1 named twice" err.txt || fail "--channel-map twice: $rc $(cat err.txt)"
run "$tcestd" replay demo-asc.log -c "$cfg" --channel-map 0=can0
[ "$rc" -eq 2 ] && grep -q "channel 1-65535" err.txt || fail "--channel-map 0: $rc $(cat err.txt)"

# 6. Every kind of frame (extended, remote with and without a DLC, CAN FD with BRS and ESI,
# a bus error, another interface) is read from python-can's ASC and BLF and from can-utils'
# log2asc as from the candump log: the same counts of frames used, unknown, on other
# interfaces, error and remote. log2asc -f writes classic frames as CANFD lines (EDL clear)
# and its error frame as a data frame; log2asc's date is the first frame's second, so its
# times are not the log's and only the frames are compared. vector_convert.py sets python-can's
# clock to the log's first millisecond, so its `date` line is `Sat Dec 06 05:46:40. AM 2025`
# (python-can 4.1 drops the fraction's digits when they are 000000), read as a whole second.
cat >kinds.log <<'KINDS'
(1765000000.000100) can0 123#1122334455667788
(1765000000.000200) can0 12345678#AABB
(1765000000.000300) can0 123#R
(1765000000.000400) can0 123#R4
(1765000000.000500) can0 456##1000102030405060708090A0B
(1765000000.000600) can0 456##3000102030405060708090A0B0C0D0E0F101112131415161718191A1B1C1D1E1F
(1765000000.000700) can0 20000080#0000000000000000
(1765000000.000800) can1 7FF#
KINDS
frames_line() { "$tcestd" replay "$1" -c "$cfg" | sed -n 's/^  frames    //p'; }
want=$(frames_line kinds.log)
[ "$want" = "0 used, 4 with IDs no input uses, 1 on other interfaces, 1 error, 2 remote, 0 out of order" ] ||
  fail "kinds.log: $want"
/usr/bin/python3 "$convert" asc kinds.log kinds-asc.log >/dev/null
/usr/bin/python3 "$convert" blf kinds.log kinds-blf.log >/dev/null
log2asc -I kinds.log -O kinds-log2asc.asc can0 can1
for f in kinds-asc.log kinds-blf.log kinds-log2asc.asc; do
  [ "$(frames_line $f)" = "$want" ] || fail "$f: $(frames_line $f), the candump log: $want"
done
log2asc -f -I kinds.log -O kinds-log2asc-f.asc can0 can1
[ "$(frames_line kinds-log2asc-f.asc)" = "0 used, 5 with IDs no input uses, 1 on other interfaces, 0 error, 2 remote, 0 out of order" ] ||
  fail "log2asc -f: $(frames_line kinds-log2asc-f.asc)"
log2asc -I "$src/data/drives/demo.log" -O demo-log2asc.asc can0
[ "$(frames_line demo-log2asc.asc)" = "$(frames_line "$src/data/drives/demo.log")" ] ||
  fail "log2asc's demo drive: $(frames_line demo-log2asc.asc)"

# 7. Local time (tzdata, priority required in Debian): a BLF written in Berlin's winter
# time reads back there to the candump replay's CSV, and read as UTC an hour late.
TZ=Europe/Berlin /usr/bin/python3 "$convert" blf "$src/data/drives/demo.log" berlin.blf >/dev/null
TZ=Europe/Berlin "$tcestd" replay berlin.blf -c "$cfg" --quiet --csv berlin.csv
cmp demo.csv berlin.csv || fail "a BLF written and read in Berlin's time"
"$tcestd" replay berlin.blf -c "$cfg" --quiet --csv berlin-as-utc.csv
late=$(paste -d, <(sed -n 2p berlin-as-utc.csv) <(sed -n 2p demo.csv) | awk -F, '{ print $1 - $(NF / 2 + 1) }')
[ "$late" = 3600 ] || fail "Berlin's BLF read as UTC: $late s late, expected 3600"

# 8. Standard input is read by content too.
"$tcestd" replay - -c "$cfg" --quiet --csv stdin.csv <demo-blf.log
cmp demo.csv stdin.csv || fail "BLF on standard input"
echo "vector logs: bad lines and objects named and counted, channels mapped, every kind of frame read (python-can, log2asc), standard input read"
