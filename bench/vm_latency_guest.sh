# Guest side of bench/vm_latency.sh (runs in the qemu guest through tests/vm/vm-run): for each
# load (idle, cangen flood, CPU hog) and each real-time setting (live.realtime_priority and
# live.lock_memory off, then 40 and true), `tcestd run` ticks from its 10 ms timer over the
# drive played in a loop while cyclictest measures the same guest's timer wake-up latency
# at the same interval and the same priority. Writes, per case, the daemon's stop summary
# and cyclictest's histogram to $VM_OUT; bench/vm_latency.sh prints the table.
# usage (in the guest): vm_latency_guest.sh BUILD_DIR SOURCE_DIR SECONDS
build=$1 src=$2 secs=${3:-10}
. "$src/tests/vm/lib.sh"
hog_pid= flood_pid=
for rt in off on; do
  for load in idle flood hog; do
    name=$load-$rt
    make_config "/tmp/$name" timer vcan0
    ct_args=(-q -D "$secs" -i 10000 -h 20000)
    if [ "$rt" = on ]; then
      printf 'live:\n  lock_memory: true\n  realtime_priority: 40\n' >>"/tmp/$name/cfg.yaml"
      ct_args+=(-p 40 -m)
    fi
    record "$out/bus-$name.log" 6A4:7FF
    start_daemon "/tmp/$name/cfg.yaml" "$out/daemon-$name.err"
    rm -f /tmp/stop-feed
    (while [ ! -e /tmp/stop-feed ]; do canplayer -I "$drive" vcan0=can0 2>/dev/null || true; done) &
    feed=$!
    case $load in
      flood) cangen vcan0 -g 0 -I 3E0 -L 2 -D 1122 -i 2>/dev/null & flood_pid=$! ;;
      hog) (while :; do :; done) & hog_pid=$! ;;
    esac
    sleep 1
    cyclictest "${ct_args[@]}" >"$out/cyclictest-$name.txt" 2>&1 || echo "cyclictest failed: $?" >>"$out/cyclictest-$name.txt"
    for p in $flood_pid $hog_pid; do
      kill "$p" 2>/dev/null || true
      wait "$p" 2>/dev/null || true
    done
    flood_pid= hog_pid=
    touch /tmp/stop-feed
    wait "$feed" || true
    alive "after $name"
    stop_daemon
    stop_recorder "$out/bus-$name.log"
    grep -E "summary latency|summary: |SCHED_FIFO|mlockall" "$out/daemon-$name.err" || true
  done
done
