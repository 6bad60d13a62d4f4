# Learned state live: a tcsim drive whose fourth launch teaches the friction table, played
# into vcan0; SIGKILL after a periodic save, a restart that must load that file (not the
# defaults), then SIGTERM, whose save must write a new file holding the learned table.
build=$1 src=$2
. "$src/tests/vm/lib.sh"
tcsim=$build/tools/tcsim/tcsim
# wear-50 cut to 6 launches (as the state_resume test); the table first learns at 74.9 s,
# so the drive is cut at 78 s, after that engagement has ended.
sed 's/^repeat: 60/repeat: 6/; s/^name: wear-50/name: wear-6/' \
  "$src/tools/tcsim/scenarios/wear-50.yaml" >/tmp/wear-6.yaml
"$tcsim" --scenario /tmp/wear-6.yaml --seed 1 --config "$src/config/examples/example_4wd.yaml" \
  --out /tmp/wear-6.log >/dev/null
first=$(head -1 /tmp/wear-6.log | sed 's/^(\([0-9]*\)\..*/\1/')
awk -v end=$((first + 78)) '{ if (substr($1, 2) + 0 < end) print }' /tmp/wear-6.log >/tmp/drive.log
cp /tmp/drive.log "$out/drive.log"
make_config /tmp/cfg trigger vcan0
# Saves every 2 s in the first run; the restart's configuration saves only on stop (an hour),
# so the file it leaves can only come from the SIGTERM save.
cp /tmp/cfg/cfg.yaml /tmp/cfg/stop-only.yaml
printf 'live:\n  state_save_period_s: 2\n' >>/tmp/cfg/cfg.yaml
printf 'live:\n  state_save_period_s: 3600\n' >>/tmp/cfg/stop-only.yaml
cp /tmp/cfg/cfg.yaml "$out/cfg.yaml"
mkdir -p /tmp/state

# 1. The drive, then SIGKILL once a periodic save after its end is on disk.
"$tcestd" run -c /tmp/cfg/cfg.yaml --state-dir /tmp/state 2>"$out/first.err" &
daemon=$!
wait_for "$out/first.err" "ready: " 20
canplayer -I /tmp/drive.log vcan0=can0
alive "after the drive"
# The file's sequence (header bytes 16..23) must move twice more: a save that started before
# the drive's last frames may not hold them, the next one does.
file_seq() { od -An -tu8 -j16 -N8 /tmp/state/learned.state 2>/dev/null | tr -d ' '; }
s0=$(file_seq)
s0=${s0:-0}
n=0
while s=$(file_seq) && [ $((${s:-0} - s0)) -lt 2 ]; do
  sleep 0.2
  n=$((n + 1))
  [ $n -lt 300 ] || fail "no periodic save after the drive (sequence $s0)"
done
kill -KILL "$daemon"
wait "$daemon" 2>/dev/null || true
cp /tmp/state/learned.state "$out/killed.state"
ls -l /tmp/state >"$out/state-dir-after-kill"

# 2. Restart on the same folder: the file left by the killed daemon must be loaded.
record "$out/restart.log" 6A4:7FF
sleep 0.3
"$tcestd" run -c /tmp/cfg/stop-only.yaml --state-dir /tmp/state 2>"$out/second.err" &
daemon=$!
wait_for "$out/second.err" "ready: " 20
# Triggered ticks: a few frames of the drive make the daemon publish BUS frames.
head -400 /tmp/drive.log >/tmp/few.log
canplayer -I /tmp/few.log vcan0=can0
sleep 0.5
kill -TERM "$daemon"
rc=0
wait "$daemon" || rc=$?
[ $rc -eq 0 ] || fail "tcestd exited $rc after SIGTERM"
stop_recorder "$out/restart.log"
cp /tmp/state/learned.state "$out/stopped.state"
ls -l /tmp/state >"$out/state-dir-after-stop"
grep -E "learned state|summary" "$out/first.err" "$out/second.err"
