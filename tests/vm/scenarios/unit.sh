# The installed unit under systemd (vm-run with VM_SYSTEMD=1: systemd is PID 1 in the guest):
# `cmake --install` into the guest's root, then `systemctl start tcestd@vcan0` with real time
# off and on must reach READY, publish the drive's outputs, reload and stop cleanly with the
# learned state saved; the same unit with a call the daemon needs taken out of its filter must
# be killed (the filter is what is under test, so the test must be able to fail on it). First
# the daemon outside the unit under `strace -f -c`, real time off and on: the calls it makes.
build=$1 src=$2
. "$src/tests/vm/lib.sh"
unit=tcestd@vcan0.service
[ "$(cat /proc/1/comm)" = systemd ] || fail "PID 1 is $(cat /proc/1/comm), not systemd (vm-run needs VM_SYSTEMD=1)"
prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")
[ "$prefix" = /usr ] || fail "the build's prefix is $prefix: the unit is tested as a system install (/usr)"
# The guest's root is a tmpfs overlay: this install never reaches the host.
cmake --install "$build" >/dev/null || fail "cmake --install"
# One change for the emulated guest: it stalls for seconds on a shared host (the feed or the
# loop), which the 2 s watchdog would take for a hung loop; the watchdog is not under test.
mkdir -p "/run/systemd/system/$unit.d"
printf '[Service]\nWatchdogSec=30s\n' >"/run/systemd/system/$unit.d/vm.conf"
systemctl daemon-reload
systemctl cat "$unit" >"$out/unit.txt"
systemctl show "$unit" -p SystemCallFilter -p SystemCallErrorNumber -p MemoryMax -p MemorySwapMax \
  -p TasksMax -p LimitMEMLOCK -p PrivateMounts >"$out/unit-show.txt"
udevadm settle
systemctl is-active sys-subsystem-net-devices-vcan0.device >/dev/null ||
  fail "no device unit for vcan0: $(systemctl status sys-subsystem-net-devices-vcan0.device 2>&1 | head -3)"

# config NAME off|on: /etc/tcestd/vcan0.yaml, the trigger tick, real time as asked; a copy in
# $out/NAME for check.py.
config() {
  make_config "/tmp/$1" trigger vcan0
  [ "$2" = on ] && printf 'live:\n  lock_memory: true\n  realtime_priority: 10\n' >>"/tmp/$1/cfg.yaml"
  mkdir -p "$out/$1"
  cp "/tmp/$1/cfg.yaml" "$out/$1/cfg.yaml"
  cp "/tmp/$1/cfg.yaml" /etc/tcestd/vcan0.yaml
  mark_journal "$1"
}

# mark_journal NAME: where NAME's journal begins; journal NAME: the unit's lines since then
# (the daemon's and systemd's about it), for check.py.
mark_journal() { journalctl -q -n 1 --show-cursor | sed -n 's/^-- cursor: //p' >"$out/$1/cursor"; }
journal() {
  journalctl --sync
  journalctl -q -o cat -u "$unit" --after-cursor="$(cat "$out/$1/cursor")" >"$out/$1/daemon.err"
  journalctl -q -o json -u "$unit" --after-cursor="$(cat "$out/$1/cursor")" >"$out/$1/daemon.json"
}

# wait_for_journal NAME PATTERN SECONDS: until this invocation's journal has a matching line.
wait_for_journal() {
  local n=$(($3 * 2))
  while [ $n -gt 0 ]; do
    journal "$1"
    grep -qE "$2" "$out/$1/daemon.err" && return 0
    sleep 0.5
    n=$((n - 1))
  done
  fail "$1: timed out waiting for '$2' in the journal"
}

# unit_status NAME: `tcestd status vcan0` as root, and with rt-on's Group=tcestd-status as a
# uid in that group; the runtime folder's and the socket's owner and mode.
unit_status() {
  local d=$out/$1 rc=0
  "$tcestd" status vcan0 >"$d/status.txt" 2>&1 || rc=$?
  echo "$rc" >"$d/status.rc"
  stat -c '%n %G %a' /run/tcestd/vcan0 /run/tcestd/vcan0/status.sock >"$d/status-stat.txt" 2>&1 || true
  if [ "$1" = rt-on ]; then
    rc=0
    setpriv --reuid 1000 --regid 1000 --groups "$(getent group tcestd-status | cut -d: -f3)" \
      "$tcestd" status vcan0 >"$d/status-member.txt" 2>&1 || rc=$?
    echo "$rc" >"$d/status-member.rc"
  fi
}

# under_unit NAME off|on: one drive through the started unit, recorded; what systemd and the
# kernel say about the process; a reload; a stop; the saved state.
under_unit() {
  local d=$out/$1 pid t0 t1
  config "$1" "$2"
  record "$d/live.log"
  sleep 0.3
  t0=$(date +%s%N)
  # Type=notify: returns once READY=1 arrived (or the start failed).
  timeout 60 systemctl start "$unit" || { journal "$1"; fail "$1: systemctl start: $(systemctl status "$unit" 2>&1 | tail -5)"; }
  t1=$(date +%s%N)
  echo "start_to_ready_ms $(((t1 - t0) / 1000000))" >"$d/times"
  pid=$(systemctl show "$unit" -p MainPID --value)
  {
    grep -E '^(Uid|NoNewPrivs|Seccomp|VmLck|Threads):' "/proc/$pid/status"
    grep -E '^Max (locked memory|realtime priority)' "/proc/$pid/limits"
    echo "sched $(chrt -p "$pid" 2>&1 | head -1)"
  } >"$d/proc.txt"
  canplayer -I "$drive" vcan0=can0
  sleep 0.3
  unit_status "$1"
  systemctl show "$unit" -p ActiveState -p SubState -p MemoryCurrent -p TasksCurrent -p NRestarts \
    >"$d/after-drive.txt"
  # `tcestd state reset --instance` refuses while the unit runs (the folder's lock).
  if [ "$1" = rt-off ]; then
    rc=0
    "$tcestd" state reset --instance vcan0 >"$d/reset-running.err" 2>&1 || rc=$?
    echo "$rc" >"$d/reset-running.rc"
  fi
  # ExecReload= (kill -HUP) runs under the same filter; the loop restarts with READY again and,
  # with no trigger frame, publishes nothing until the stop (well inside the 10 s timeout).
  systemctl reload "$unit" || fail "$1: systemctl reload"
  wait_for_journal "$1" "reloading: restarting the loop" 10
  systemctl is-active "$unit" >"$d/after-reload.txt" || true
  systemctl stop "$unit"
  stop_recorder "$d/live.log"
  systemctl show "$unit" -p ActiveState -p Result -p ExecMainCode -p ExecMainStatus -p NRestarts \
    >"$d/after-stop.txt"
  journal "$1"
  ls -l /var/lib/private/tcestd/vcan0/ >"$d/state-dir" 2>&1 || true
  # Stopped: root resets a part of the dynamic user's file through the unit's folder
  # (/var/lib/tcestd/vcan0, a link into /var/lib/private); the file keeps its owner, and
  # rt-on's start must restore it.
  if [ "$1" = rt-off ]; then
    local f=/var/lib/private/tcestd/vcan0/learned.state
    stat -c '%u:%g %a' "$f" >"$d/owner-before" 2>&1 || true
    rc=0
    "$tcestd" state reset --instance vcan0 --part torque >"$d/reset-stopped.txt" 2>&1 || rc=$?
    echo "$rc" >"$d/reset-stopped.rc"
    stat -c '%u:%g %a' "$f" >"$d/owner-after" 2>&1 || true
    "$tcestd" state show --instance vcan0 >"$d/show-instance.txt" 2>&1 || true
  fi
  cp /var/lib/private/tcestd/vcan0/learned.state "$d/learned.state" 2>/dev/null || true
}

# denied NAME CALL: real time on and CALL taken out of the unit's filter (a drop-in): the
# start must fail, the process killed by SIGSYS.
denied() {
  local d=$out/$1
  config "$1" on
  printf '[Service]\nSystemCallFilter=~%s\nRestart=no\n' "$2" >"/run/systemd/system/$unit.d/deny.conf"
  systemctl daemon-reload
  systemctl show "$unit" -p SystemCallFilter >"$d/filter.txt"
  if timeout 60 systemctl start "$unit"; then echo started >"$d/start"; else echo failed >"$d/start"; fi
  systemctl show "$unit" -p ActiveState -p Result -p ExecMainCode -p ExecMainStatus >"$d/after-start.txt"
  journal "$1"
  systemctl stop "$unit" 2>/dev/null || true
  systemctl reset-failed "$unit" 2>/dev/null || true
  rm "/run/systemd/system/$unit.d/deny.conf"
  systemctl daemon-reload
}

# traced NAME off|on: the same drive and a reload, the daemon as root outside the unit (the
# filter would refuse strace's own calls) under strace; the environment systemd gives it, so
# that the sd_notify and watchdog calls are made too (to a socket no one reads).
traced() {
  local d=$out/$1 tracer pid
  config "$1" "$2"
  mkdir -p /tmp/strace-state
  mkdir -p /tmp/strace-run
  NOTIFY_SOCKET=/run/tcestd-trace.notify WATCHDOG_USEC=2000000 STATE_DIRECTORY=/tmp/strace-state \
    RUNTIME_DIRECTORY=/tmp/strace-run strace -f -qq -c -o "$d/strace.txt" /usr/bin/tcestd run -c /etc/tcestd/vcan0.yaml \
    2>"$d/daemon.err" &
  tracer=$!
  wait_for "$d/daemon.err" "ready: " 60
  pid=$(pgrep -P "$tracer" -x tcestd)
  canplayer -I "$drive" vcan0=can0
  sleep 0.3
  # The status server's calls: a reply, and a client dropped at its deadline.
  "$tcestd" status --socket /tmp/strace-run/status.sock >"$d/status.txt" 2>&1 || true
  python3 -c 'import socket,sys,time; s=socket.socket(socket.AF_UNIX); s.connect(sys.argv[1]); time.sleep(2.5)' \
    /tmp/strace-run/status.sock || true
  kill -HUP "$pid"
  wait_for "$d/daemon.err" "reloading: restarting the loop" 20
  sleep 1
  kill -TERM "$pid"
  wait "$tracer" || fail "$1: strace or tcestd exited $?"
}

traced strace-off off
traced strace-on on
under_unit rt-off off
# rt-on's daemon runs with a static group (a drop-in, docs/live.md "Status"): its socket's.
groupadd --system tcestd-status
printf '[Service]\nGroup=tcestd-status\n' >"/run/systemd/system/$unit.d/group.conf"
systemctl daemon-reload
under_unit rt-on on
rm "/run/systemd/system/$unit.d/group.conf"
systemctl daemon-reload
denied deny-mlockall mlockall
denied deny-sched sched_setscheduler
