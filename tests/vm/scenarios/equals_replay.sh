# canplayer plays the drive into vcan0, `tcestd run` estimates on the frame-triggered tick,
# candump records the output frames. check.py compares them with `tcestd replay`.
build=$1 src=$2
. "$src/tests/vm/lib.sh"
make_config /tmp/cfg trigger vcan0
cp /tmp/cfg/cfg.yaml "$out/cfg.yaml"
record "$out/live.log"
sleep 0.3
start_daemon /tmp/cfg/cfg.yaml
mark play
canplayer -I "$drive" vcan0=can0
mark played
sleep 0.3
alive "after the drive"
stop_daemon
stop_recorder "$out/live.log"
grep -E "summary" "$out/daemon.err"
