# A cangen flood at full speed alongside the drive: the daemon survives, counts what it
# drops, and keeps its outputs; candump receives the same flood in the same run for the
# side-by-side figure (CPU time and drops, as ratios: the guest's timing is emulated).
build=$1 src=$2
TCESTD=$build/daemon/tcestd-alloccount
. "$src/tests/vm/lib.sh"
make_config /tmp/cfg timer vcan0
record "$out/out.log"
sleep 0.3
start_daemon /tmp/cfg/cfg.yaml
(while [ ! -e /tmp/stop-feed ]; do canplayer -I "$drive" vcan0=can0 2>/dev/null || true; sleep 0.05; done) &
feed=$!
# candump as a recorder would run it: every frame, drop counter on, output discarded.
candump -d -L vcan0 >"$out/candump-flood.txt" 2>&1 &
ref=$!
sleep 2
rx0=$(cat /sys/class/net/vcan0/statistics/rx_packets)
d0=$(cpu_ticks "$daemon") c0=$(cpu_ticks "$ref")
mark flood
# TIRE_PRESSURE's identifier with 2 bytes instead of 8: the daemon's kernel filter passes
# it, so the daemon receives, decodes and rejects every frame of the flood.
timeout 4 cangen vcan0 -g 0 -I 3E0 -L 2 -D 1122 -i || true
mark flood-end
d1=$(cpu_ticks "$daemon") c1=$(cpu_ticks "$ref")
rx1=$(cat /sys/class/net/vcan0/statistics/rx_packets)
sleep 2
alive "after the flood"
mark end
touch /tmp/stop-feed
wait "$feed" || true
kill -INT "$ref"
wait "$ref" || true
stop_daemon
stop_recorder "$out/out.log"
echo "flood_frames=$((rx1 - rx0)) daemon_cpu_ticks=$((d1 - d0)) candump_cpu_ticks=$((c1 - c0)) clk_tck=$(getconf CLK_TCK)" | tee "$out/figure"
grep -E "summary|allocations" "$out/daemon.err"
