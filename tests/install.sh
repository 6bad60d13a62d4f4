#!/usr/bin/env bash
# `cmake --install` into a staging root (DESTDIR) puts the binary, the unit, the networkd
# examples, the example configuration and its DBC where a Debian system expects them, and
# systemd accepts the unit. usage: install.sh BUILD_DIR
set -euo pipefail
build=$1
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
DESTDIR=$stage cmake --install "$build" >/dev/null
prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")
unitdir=$(sed -n 's/^TCESTD_SYSTEMD_UNIT_DIR:PATH=//p' "$build/CMakeCache.txt")
conf=/etc/tcestd
[ "$prefix" = /usr ] || conf=$prefix/etc/tcestd
for f in "$prefix/bin/tcestd" "$unitdir/tcestd@.service" "$conf/example_4wd.yaml" \
         "$conf/example_4wd.dbc" "$prefix/share/doc/tcestd/examples/80-tcestd-can.network" \
         "$prefix/share/doc/tcestd/live.md"; do
  [ -e "$stage$f" ] || fail "not installed: $f"
done
if [ "$prefix" = /usr ]; then
  [ "$unitdir" = /lib/systemd/system ] || [ "$unitdir" = /usr/lib/systemd/system ] || fail "unit dir $unitdir"
fi
unit=$stage$unitdir/tcestd@.service
grep -q "^ExecStart=$prefix/bin/tcestd run -c $conf/%i.yaml$" "$unit" || fail "ExecStart: $(grep ExecStart "$unit")"
# The bounds on what the daemon may take (docs/live.md, systemd): private mounts, memory and
# tasks, and locked memory finite (mlockall of the whole process, MCL_FUTURE included).
for key in '^PrivateMounts=yes$' '^MemoryMax=[0-9]+[KMG]?$' '^MemorySwapMax=0$' '^TasksMax=[0-9]+$' \
           '^LimitMEMLOCK=[0-9]+[KMG]?$'; do
  grep -qE "$key" "$unit" || fail "unit: no line matching $key"
done
grep -qE '^SystemCallFilter=.*mlockall' "$unit" && grep -qE '^SystemCallFilter=.*sched_setscheduler' "$unit" ||
  fail "unit: the filter must allow mlockall and sched_setscheduler (live.lock_memory, live.realtime_priority)"
# The installed example configuration loads from where it was installed.
"$stage$prefix/bin/tcestd" check-config "$stage$conf/example_4wd.yaml" >/dev/null || fail "installed example config"
if command -v systemd-analyze >/dev/null; then
  # An instance of the template, with the paths of the staging root.
  inst=$stage/tcestd@vcan0.service
  sed "s|$prefix/bin/tcestd|$stage$prefix/bin/tcestd|" "$unit" >"$inst"
  out=$(systemd-analyze verify "$inst" 2>&1 || true)
  echo "$out" | grep -v -E "sys-subsystem-net-devices|Failed to .*bus|Unit .* not found|^$" | grep . && fail "systemd-analyze verify: $out"
  score=$(systemd-analyze security --offline=yes "$inst" 2>/dev/null | sed -n 's/.*Overall exposure level for .*: \([0-9.]*\).*/\1/p')
  echo "systemd-analyze security: exposure $score"
  [ -n "$score" ] || fail "systemd-analyze security gave no score"
  awk -v s="$score" 'BEGIN { exit !(s <= 2.0) }' || fail "exposure $score above 2.0"
fi
echo "install: files in place, unit verified"
