#!/usr/bin/env bash
# Live tick latency in the qemu guest (real SocketCAN, tests/vm/vm-run) beside cyclictest in
# the same run: idle, under a cangen flood and with a CPU hog, with live.realtime_priority
# and live.lock_memory off and on. The guest's clock is emulated (TCG), so its figures are
# only meaningful against each other and against cyclictest's (docs/live.md, "Tick latency").
# A figure, not a test: nothing is asserted.
#
# usage: bench/vm_latency.sh [BUILD_DIR] [SECONDS_PER_CASE]
# Prints the table and keeps it in BUILD_DIR/vm/latency/table.md for tools/report.
#   tcestd: the stop summary of `tcestd run` (latency of every tick: timer expiry to the last
#           output frame handed to the socket; p99 to 20 µs bins) and the largest
#           TcLatencyMax / TcLatencyP99 its BUS frames published (1 s windows)
#   cyclictest: rt-tests' timer wake-up latency at the same 10 ms interval and priority
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
secs=${2:-10}
dir=$build/vm/latency
mkdir -p "$build/vm"
VM_RUN_DIR=$dir VM_TIMEOUT=${VM_TIMEOUT:-900} "$root/tests/vm/vm-run" "$build/vm" \
  bash "$root/bench/vm_latency_guest.sh" "$build" "$root" "$secs" >"$build/vm/latency.console" 2>&1 || {
  tail -30 "$build/vm/latency.console" >&2
  exit 1
}
/usr/bin/python3 - "$dir" "$secs" <<'PY'
import math, os, re, sys
d, secs = sys.argv[1], sys.argv[2]

def read(name):
    p = os.path.join(d, name)
    return open(p, errors="replace").read() if os.path.exists(p) else ""

def cyclic(text):
    """min / avg / p99 / max in µs from cyclictest -q -h: its histogram lines 'us count'."""
    hist = [(int(a), int(b)) for a, b in re.findall(r"^(\d{6}) (\d{6,})$", text, re.M)]
    over = re.search(r"# Histogram Overflows: (\d+)", text)
    mx = re.search(r"# Max Latencies: (\d+)", text)
    avg = re.search(r"# Avg Latencies: (\d+)", text)
    total = sum(c for _, c in hist) + (int(over.group(1)) if over else 0)
    if not total or not mx:
        return None
    rank, seen, p99 = math.ceil(0.99 * total), 0, None
    for us, c in hist:
        seen += c
        if seen >= rank:
            p99 = us
            break
    return {"n": total, "avg": int(avg.group(1)) if avg else None,
            "p99": p99 if p99 is not None else int(mx.group(1)), "max": int(mx.group(1))}

def bus_max(text):
    mx = p99 = 0
    for m in re.finditer(r"\) \S+ 6A4#([0-9A-F]{16})", text):
        b = bytes.fromhex(m.group(1))
        mx, p99 = max(mx, b[5] * 20), max(p99, b[7] * 20)
    return mx, p99

rows = []
for rt in ("off", "on"):
    for load in ("idle", "flood", "hog"):
        name = f"{load}-{rt}"
        err = read(f"daemon-{name}.err")
        lat = re.search(r"summary latency: ticks=(\d+) max_us=(\d+) p99_us=(\d+)", err)
        over = re.search(r"summary: ticks=\d+ overruns=(\d+)", err)
        ct = cyclic(read(f"cyclictest-{name}.txt"))
        bmx, bp99 = bus_max(read(f"bus-{name}.log"))
        rows.append([load, "priority 40 + mlockall" if rt == "on" else "off",
                     lat.group(1) if lat else "?", lat.group(3) if lat else "?", lat.group(2) if lat else "?",
                     f"{bp99} / {bmx}", over.group(1) if over else "?",
                     str(ct["n"]) if ct else "?", str(ct["p99"]) if ct else "?", str(ct["max"]) if ct else "?"])
head = ["load", "live.realtime_priority, lock_memory", "tcestd ticks", "tcestd p99 µs", "tcestd max µs",
        "BUS frame p99 / max µs (largest window)", "overruns", "cyclictest loops", "cyclictest p99 µs",
        "cyclictest max µs"]
lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
lines += ["| " + " | ".join(r) + " |" for r in rows]
note = (f"qemu TCG guest, one vCPU, {secs} s of cyclictest per case (-i 10000, -p 40 -m when on); "
        "tcestd over the same seconds plus start and stop; emulated time: compare within the table only.")
table = "\n".join(lines) + "\n\n" + note + "\n"
print(table, end="")
with open(os.path.join(d, "table.md"), "w") as f:
    f.write(table)
PY
