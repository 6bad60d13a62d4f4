#!/usr/bin/env bash
# Replay throughput against can-utils' log2asc and python3-can's CanutilsLogReader on the same
# generated log, side by side.
# usage: bench/replay_vs_log2asc.sh [BUILD_DIR] [SECONDS_OF_DRIVE]
# Prints frames per second for each (best of RUNS runs each, default 3; python3-can once, it
# is the slowest by far) and the ratios. A figure, not a test: nothing is asserted.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
seconds=${2:-3000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cfg=$root/config/examples/example_4wd.yaml
"$build/tools/gendrive/tcestd-gendrive" --config "$cfg" --out "$work/drive.log" --duration "$seconds" --seed 3 2>/dev/null
frames=$(grep -c '^(' "$work/drive.log")
bytes=$(stat -c %s "$work/drive.log")

runs=${RUNS:-3}
# shellcheck source=bench/best_of.sh
. "$root/bench/best_of.sh"

cat "$work/drive.log" >/dev/null  # page cache warm for both
t_replay=$(best "$build/daemon/tcestd" replay "$work/drive.log" -c "$cfg" --quiet \
  --out "$work/est.log" --csv "$work/est.csv")
t_core=$(best "$build/daemon/tcestd" replay "$work/drive.log" -c "$cfg" --quiet)
t_l2a=$(best log2asc -I "$work/drive.log" -O "$work/drive.asc" can0)
ticks=$(($(wc -l <"$work/est.csv") - 1))
# python3-can (Debian's, /usr/bin/python3): read every message, nothing else.
t_pycan=0
if /usr/bin/python3 -c 'import can' 2>/dev/null; then
  runs=1 t_pycan=$(best /usr/bin/python3 -c 'import sys, can
n = 0
for _ in can.CanutilsLogReader(sys.argv[1]):
    n += 1
print(n)' "$work/drive.log")
fi

awk -v f="$frames" -v b="$bytes" -v tr="$t_replay"  -v tc="$t_core" -v tl="$t_l2a" -v tp="$t_pycan" -v ticks="$ticks" \
    -v cpu="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')" -v n="$(nproc)" 'BEGIN {
  printf "machine: %s, %d cores\n", cpu, n
  printf "log: %d frames, %.1f MB, %d ticks of estimation\n", f, b / 1e6, ticks
  printf "tcestd replay (parse, decode, estimate, encode, write log+CSV): %.3f s, %.2f M frames/s\n", tr / 1e9, f / (tr / 1e9) / 1e6
  printf "tcestd replay without output files (parse, decode, estimate):  %.3f s, %.2f M frames/s\n", tc / 1e9, f / (tc / 1e9) / 1e6
  printf "log2asc (parse and print ASC):                                 %.3f s, %.2f M frames/s\n", tl / 1e9, f / (tl / 1e9) / 1e6
  if (tp > 0)
    printf "python3-can CanutilsLogReader (parse into Message objects):  %.3f s, %.2f M frames/s\n", tp / 1e9, f / (tp / 1e9) / 1e6
  else
    printf "python3-can CanutilsLogReader: not installed for /usr/bin/python3\n"
  printf "ratio: tcestd replay is %.2fx the speed of log2asc (%.2fx without output files)\n", tl / tr, tl / tc
  if (tp > 0)
    printf "ratio: tcestd replay is %.2fx the speed of python3-can (%.2fx without output files)\n", tp / tr, tp / tc
}'
