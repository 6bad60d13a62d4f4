# Control mode on a real socket: canplayer plays a one-launch drive that carries tcsim's
# clutch position request into vcan0, `tcestd run` with the backstepping scheme's
# `control: true` publishes TCESTD_COMMAND (0x6A6) beside its six frames, candump records
# them; check.py compares every frame with `tcestd replay` of the same drive.
build=$1 src=$2
. "$src/tests/vm/lib.sh"
make_config /tmp/cfg trigger vcan0
sed -i -f "$src/tests/data/control-mode.sed" /tmp/cfg/cfg.yaml
grep -q '^      control: true' /tmp/cfg/cfg.yaml || fail "control mode not set in the configuration"
cp /tmp/cfg/cfg.yaml "$out/cfg.yaml"
sed 's/^repeat: 8/repeat: 1/' "$src/tools/tcsim/scenarios/launches-8.yaml" >/tmp/cfg/launch-1.yaml
"$build/tools/tcsim/tcsim" --scenario /tmp/cfg/launch-1.yaml --seed 1 --config /tmp/cfg/cfg.yaml \
  --out "$out/drive.log" 2>/dev/null
# tcsim names the configuration's interface; the log is kept on can0, as the golden drive is,
# so that canplayer maps it onto vcan0 and the host's replay reads it.
sed -i 's/^\(([0-9.]*)\) vcan0 /\1 can0 /' "$out/drive.log"
grep -q ' can0 0C8#' "$out/drive.log" || fail "the drive carries no position request on can0"
drive_once /tmp/cfg/cfg.yaml "$out/drive.log"
