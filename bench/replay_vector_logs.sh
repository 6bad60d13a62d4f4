#!/usr/bin/env bash
# Replay throughput of one drive as a candump log, a Vector ASC and a Vector BLF file
# (converted by python3-can, tests/daemon/vector_convert.py), side by side.
# usage: bench/replay_vector_logs.sh [BUILD_DIR] [SECONDS_OF_DRIVE]
# Prints, per format, the file's size and the replay's frames per second without output files
# (best of RUNS runs, default 3). A figure, not a test: nothing is asserted.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
seconds=${2:-600}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export TZ=UTC
cfg=$root/config/examples/example_4wd.yaml
"$build/tools/gendrive/tcestd-gendrive" --config "$cfg" --out "$work/drive.log" --duration "$seconds" --seed 3 2>/dev/null
for fmt in asc blf; do
  /usr/bin/python3 "$root/tests/daemon/vector_convert.py" $fmt "$work/drive.log" "$work/drive.$fmt" >/dev/null
done
frames=$(grep -c '^(' "$work/drive.log")
runs=${RUNS:-3}
# shellcheck source=bench/best_of.sh
. "$root/bench/best_of.sh"
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
echo "drive: $frames frames, $seconds s (tcestd-gendrive --seed 3)"
for f in drive.log drive.asc drive.blf; do
  cat "$work/$f" >/dev/null  # page cache warm
  t=$(best "$build/daemon/tcestd" replay "$work/$f" -c "$cfg" --quiet)
  awk -v f="$f" -v n="$frames" -v t="$t" -v b="$(stat -c %s "$work/$f")" 'BEGIN {
    printf "%-10s %7.1f MB  replay %.3f s, %.2f M frames/s\n", f, b / 1e6, t / 1e9, n / (t / 1e9) / 1e6 }'
done
