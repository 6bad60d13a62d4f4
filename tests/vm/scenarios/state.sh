# Learned state live: a tcsim drive whose fourth launch teaches the friction table, played
# into vcan0; SIGKILL in the middle of the drive after its engagement saves, a restart that
# must load the last of them (not the defaults), then SIGTERM, whose save must write a new
# file holding the learned table.
build=$1 src=$2
. "$src/tests/vm/lib.sh"
tcsim=$build/tools/tcsim/tcsim
# wear-50 cut to 6 launches (as the state_resume test); the table first learns at 74.9 s.
# The first 78 s are played, then the daemon is killed while the rest plays.
sed 's/^repeat: 60/repeat: 6/; s/^name: wear-50/name: wear-6/' \
  "$src/tools/tcsim/scenarios/wear-50.yaml" >/tmp/wear-6.yaml
"$tcsim" --scenario /tmp/wear-6.yaml --seed 1 --config "$src/config/examples/example_4wd.yaml" \
  --out /tmp/wear-6.log >/dev/null
first=$(head -1 /tmp/wear-6.log | sed 's/^(\([0-9]*\)\..*/\1/')
awk -v end=$((first + 78)) '{ if (substr($1, 2) + 0 < end) print > "/tmp/drive.log"; else print > "/tmp/rest.log" }' /tmp/wear-6.log
cp /tmp/drive.log "$out/drive.log"
make_config /tmp/cfg trigger vcan0
# No periodic save within the scenario (an hour): every file comes from an engagement (first
# run) or from the clean stop (restart), so its sequence number says which saves ran.
printf 'live:\n  state_save_period_s: 3600\n' >>/tmp/cfg/cfg.yaml
cp /tmp/cfg/cfg.yaml "$out/cfg.yaml"
mkdir -p /tmp/state

# 1. The drive's first 78 s, then SIGKILL in the middle of the rest.
"$tcestd" run -c /tmp/cfg/cfg.yaml --state-dir /tmp/state 2>"$out/first.err" &
daemon=$!
wait_for "$out/first.err" "ready: " 20
canplayer -I /tmp/drive.log vcan0=can0
alive "after the drive's first part"
canplayer -I /tmp/rest.log vcan0=can0 &
feed=$!
sleep 1
kill -KILL "$daemon"
wait "$daemon" 2>/dev/null || true
kill "$feed" 2>/dev/null || true
wait "$feed" 2>/dev/null || true
cp /tmp/state/learned.state "$out/killed.state" || fail "no state file after the engagements"
ls -l /tmp/state >"$out/state-dir-after-kill"

# 2. Restart on the same folder: the file left by the killed daemon must be loaded.
record "$out/restart.log" 6A4:7FF
sleep 0.3
"$tcestd" run -c /tmp/cfg/cfg.yaml --state-dir /tmp/state 2>"$out/second.err" &
daemon=$!
wait_for "$out/second.err" "ready: " 20
# While it runs, `tcestd state reset` refuses: the daemon holds the state folder's lock.
rc=0
"$tcestd" state reset /tmp/state/learned.state >"$out/reset-running.out" 2>"$out/reset-running.err" || rc=$?
echo "$rc" >"$out/reset-running.rc"
ls /tmp/state >"$out/state-dir-after-refusal"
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

# 3. The state commands on the file `run` wrote, the daemon stopped: show, the JSON round
# trip, a reset of the table that the daemon's folder lock no longer refuses.
"$tcestd" state show /tmp/state/learned.state -c /tmp/cfg/cfg.yaml >"$out/show-run.txt" 2>&1 || true
mkdir -m 0700 /tmp/copy
"$tcestd" state export /tmp/state/learned.state -o /tmp/copy/run.json
"$tcestd" state import /tmp/copy/run.json /tmp/copy/learned.state >/dev/null
cmp /tmp/state/learned.state /tmp/copy/learned.state && echo identical >"$out/roundtrip-run"
rc=0
"$tcestd" state reset /tmp/state/learned.state --part table >"$out/reset-stopped.out" 2>&1 || rc=$?
echo "$rc" >"$out/reset-stopped.rc"
"$tcestd" state show /tmp/state/learned.state >"$out/show-reset.txt" 2>&1 || true
