# SIGHUP reloads (a valid configuration restarts the loop; an invalid one is refused and the
# old one keeps running); SIGTERM stops cleanly through the learned-state save hook; after
# SIGKILL a restart runs the load step (what the state holds: the state scenario).
build=$1 src=$2
. "$src/tests/vm/lib.sh"
make_config /tmp/cfg timer vcan0
start_daemon /tmp/cfg/cfg.yaml
record "$out/out.log"
sleep 1
# The reloaded configuration asks for real time: the new loop must apply it (root in the
# guest may lock memory and take SCHED_FIFO).
# And a receive buffer below net.core.rmem_max, so that the kernel grants it (doubled).
printf 'live:\n  lock_memory: true\n  realtime_priority: 10\n  rx_buffer_bytes: 65536\n' >>/tmp/cfg/cfg.yaml
kill -HUP "$daemon"
wait_for "$out/daemon.err" "reloading: restarting the loop" 5
wait_for "$out/daemon.err" "SCHED_FIFO priority 10" 5
chrt -p "$daemon" 2>&1 | grep -q SCHED_FIFO || fail "not SCHED_FIFO after reload: $(chrt -p "$daemon" 2>&1)"
grep -q "VmLck:[[:space:]]*[1-9]" "/proc/$daemon/status" || fail "memory not locked after reload: $(grep VmLck "/proc/$daemon/status")"
sleep 1
cp /tmp/cfg/cfg.yaml /tmp/cfg/good.yaml
sed -i 's/  mass_kg: 2949/  mass_kg: -1/' /tmp/cfg/cfg.yaml
mark hup-bad
kill -HUP "$daemon"
wait_for "$out/daemon.err" "reload refused" 5
sleep 1
mark after-bad
alive "after a refused reload"
cp /tmp/cfg/good.yaml /tmp/cfg/cfg.yaml
stop_daemon
stop_recorder "$out/out.log"

"$tcestd" run -c /tmp/cfg/cfg.yaml 2>"$out/second.err" &
daemon=$!
wait_for "$out/second.err" "ready: " 20
sleep 0.5
kill -KILL "$daemon"
wait "$daemon" || true
"$tcestd" run -c /tmp/cfg/cfg.yaml 2>"$out/third.err" &
daemon=$!
wait_for "$out/third.err" "ready: " 20
stop_daemon
