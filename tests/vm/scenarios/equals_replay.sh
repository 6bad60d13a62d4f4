# canplayer plays the drive into vcan0, `tcestd run` estimates on the frame-triggered tick,
# candump records the output frames. check.py compares them with `tcestd replay`.
build=$1 src=$2
. "$src/tests/vm/lib.sh"
make_config /tmp/cfg trigger vcan0
cp /tmp/cfg/cfg.yaml "$out/cfg.yaml"
drive_once /tmp/cfg/cfg.yaml "$drive"

# Listen-only: the same drive again with --listen-only, and candump records everything on
# vcan0: the daemon estimates (its summary counts the ticks) and not one frame leaves it. The
# configuration says the bus runs at 125 kbit/s, where the six frames every 10 ms are 64.8 %:
# refused for sending, accepted for listening.
sed 's/^  interface: vcan0/  interface: vcan0\n  bitrate: 125000/' /tmp/cfg/cfg.yaml >/tmp/cfg/listen.yaml
rc=0
"$tcestd" check-config /tmp/cfg/listen.yaml >"$out/listen-check.txt" 2>&1 || rc=$?
echo "rc=$rc" >>"$out/listen-check.txt"
candump -D -d -r 8388608 -L vcan0 >"$out/listen.log" 2>/dev/null &
recorder=$!
sleep 0.3
DAEMON_ARGS=--listen-only start_daemon /tmp/cfg/listen.yaml "$out/listen.err"
canplayer -I "$drive" vcan0=can0
sleep 0.3
alive "listen-only, after the drive"
stop_daemon
stop_recorder "$out/listen.log"
grep -E "summary|listen-only" "$out/listen.err"
