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
    # A silence of 3 s (not the default 10 periods) before the tick clock follows measured
    # time and the timer ticks instead: canplayer in an emulated guest can stall for tens of
    # milliseconds, and the scenario stops the daemon within 3 s of the drive's end.
    sed -i 's/^  # trigger: {message: WHEEL_SPEEDS}.*/  trigger: {message: WHEEL_SPEEDS}\n  trigger_timeout_ms: 3000/' "$1/cfg.yaml"
    grep -q '^  trigger: ' "$1/cfg.yaml" || fail "trigger not set in the configuration"
  fi
}

# start_daemon CONFIG [ERRFILE]: run tcestd in the background, wait for READY.
start_daemon() {
  local err=${2:-$out/daemon.err}
  "$tcestd" run -c "$1" 2>>"$err" &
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

alive() { kill -0 "$daemon" 2>/dev/null || fail "tcestd died: $1"; }

# cpu_ticks PID: user + system time of a process in clock ticks (/proc/PID/stat 14, 15).
cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }
