#!/usr/bin/env bash
# The bundled drive (scripts/demo's first replay: data/drives/demo.log with the calibrated
# example configuration) replays to the same bytes on amd64 and arm64: the candump and CSV
# outputs of the native binary and of the arm64 binary under the emulator are compared with
# cmp (docs/building.md, "arm64"). usage: replay_identity.sh NATIVE_TCESTD ARM64_TCESTD SRC
set -euo pipefail
native=$1 arm64=$2 src=$3
[ -x "$native" ] || { echo "FAIL: no native tcestd at $native (build the amd64 tree first)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cfg=$src/config/examples/example_4wd_calibrated.yaml
log=$src/data/drives/demo.log
for build in native arm64; do
  "${!build}" replay "$log" -c "$cfg" --quiet --out "$work/$build.log" --csv "$work/$build.csv"
done
# Not a trivial comparison: both replays wrote every tick.
rows=$(($(wc -l <"$work/native.csv") - 1))
[ "$rows" -gt 1000 ] || { echo "FAIL: only $rows rows in the native CSV" >&2; exit 1; }
cmp "$work/native.csv" "$work/arm64.csv"
cmp "$work/native.log" "$work/arm64.log"
echo "replay identity: $rows ticks, CSV and candump byte-identical on amd64 and arm64"
