# Helpers for the guest side of the vm scenarios (sourced inside the guest, through
# `chroot /host`, so every path is the host's). Set before sourcing: build, src.
# Results go to $VM_OUT; the host side (check.py) reads them after the guest powered off.
set -euo pipefail
out=$VM_OUT
tcestd=${TCESTD:-$build/daemon/tcestd}
drive=$src/tests/data/golden/short.log

fail() {
  echo "FAIL: $*"
  [ -f "$out/daemon.err" ] && tail -30 "$out/daemon.err"
  exit 1
}

# wait_for FILE PATTERN [SECONDS]: until a line of FILE matches (grep -E).
wait_for() {
  local n=$((${3:-20} * 10))
  while [ $n -gt 0 ]; do
    grep -qE "$2" "$1" 2>/dev/null && return 0
    sleep 0.1
    n=$((n - 1))
  done
  fail "timed out waiting for '$2' in $1"
}

# mark NAME: the guest's realtime clock at an event, read by check.py beside candump's stamps.
mark() { echo "$1 $(date +%s.%N)" >>"$out/marks"; }

# make_config DIR trigger|timer IFACE: the example configuration on IFACE, ticking on the
# WHEEL_SPEEDS frame or from the 10 ms timer.
make_config() {
  mkdir -p "$1"
  cp "$src/config/examples/example_4wd.dbc" "$1/"
  sed -e "s/interfaces: \[can0\]/interfaces: [$3]/" -e "s/^  interface: can0/  interface: $3/" \
    "$src/config/examples/example_4wd.yaml" >"$1/cfg.yaml"
  if [ "$2" = trigger ]; then
    # A silence of 10 s (not the default 10 periods) before the tick clock follows measured
    # time and the timer ticks instead: canplayer in an emulated guest on a loaded host can
    # stall for seconds, and the scenario stops the daemon soon after the drive's end.
    sed -i 's/^  # trigger: {message: WHEEL_SPEEDS}.*/  trigger: {message: WHEEL_SPEEDS}\n  trigger_timeout_ms: 10000/' "$1/cfg.yaml"
    grep -q '^  trigger: ' "$1/cfg.yaml" || fail "trigger not set in the configuration"
  fi
}

# start_daemon CONFIG [ERRFILE]: run tcestd in the background (with $DAEMON_ARGS), wait for
# READY.
start_daemon() {
  local err=${2:-$out/daemon.err}
  # shellcheck disable=SC2086
  "$tcestd" run -c "$1" ${DAEMON_ARGS:-} 2>>"$err" &
  daemon=$!
  wait_for "$err" "ready: " 20
}

# stop_daemon: SIGTERM, wait, require exit 0.
stop_daemon() {
  kill -TERM "$daemon"
  local rc=0
  wait "$daemon" || rc=$?
  [ $rc -eq 0 ] || fail "tcestd exited $rc after SIGTERM"
}

# record FILE [FILTER]: candump of the daemon's output frames in the background ($recorder),
# with a receive buffer large enough that a loaded host does not make it drop (-r, forced as
# root) and its drop counter in the log (-d); -D: it stays when the interface goes down.
record() {
  candump -D -d -r 8388608 -L "vcan0,${2:-6A0:7F8}" >"$1" 2>/dev/null &
  recorder=$!
}

# stop_recorder FILE: the emulated guest runs candump late on a loaded host; let it drain its
# socket (the file grows while it does) before stopping it, so the record is complete.
stop_recorder() {
  local last=-1 still=0 n
  while [ $still -lt 30 ]; do
    n=$(stat -c %s "$1")
    if [ "$n" = "$last" ]; then still=$((still + 1)); else still=0; last=$n; fi
    sleep 0.1
  done
  kill -INT "$recorder" 2>/dev/null || true
  wait "$recorder" 2>/dev/null || true
}

alive() { kill -0 "$daemon" 2>/dev/null || fail "tcestd died: $1"; }

# cpu_ticks PID: user + system time of a process in clock ticks (/proc/PID/stat 14, 15).
cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }

# drive_once CONFIG LOG: candump records the output frames to $out/live.log while `tcestd run`
# with CONFIG estimates over one play of LOG (can0 in the log, vcan0 on the bus), then a clean
# stop; the summary lines go to stdout.
drive_once() {
  record "$out/live.log"
  sleep 0.3
  start_daemon "$1"
  mark play
  canplayer -I "$2" vcan0=can0
  mark played
  sleep 0.3
  alive "after the drive"
  stop_daemon
  stop_recorder "$out/live.log"
  grep -E "summary" "$out/daemon.err"
}
