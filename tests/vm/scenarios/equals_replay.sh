# canplayer plays the drive into vcan0, `tcestd run` estimates on the frame-triggered tick,
# candump records the output frames. check.py compares them with `tcestd replay`.
build=$1 src=$2
. "$src/tests/vm/lib.sh"
make_config /tmp/cfg trigger vcan0
cp /tmp/cfg/cfg.yaml "$out/cfg.yaml"
drive_once /tmp/cfg/cfg.yaml "$drive"
