"""tools/report's performance figures: time per tick (Google Benchmark, callgrind), allocations,
replay throughput beside log2asc and python3-can, peak memory; the vm runs' figures as kept."""
import json
import os
import re
import shutil
import subprocess
import sys
import time

from .common import ROOT
from .report_common import run, scenario_copy


def machine():
    cpu = "?"
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    return {"cpu": cpu, "nproc": os.cpu_count(), "load": open("/proc/loadavg").read().split()[:3],
            "kernel": os.uname().release}


def max_rss_kib(cmd, work):
    """Peak RSS of cmd in KiB and its wall time in s, by GNU time (its child is a fresh small
    process: the RSS high-water mark survives fork and exec, so getrusage of a child forked from
    this Python process would report Python's own size); getrusage only when /usr/bin/time is
    missing."""
    if os.access("/usr/bin/time", os.X_OK):
        out = os.path.join(work, "time.out")
        run(["/usr/bin/time", "-f", "%M %e", "-o", out] + cmd)
        rss, wall = open(out).read().split()[-2:]
        return int(rss), float(wall)
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, ru = os.wait4(p.pid, 0)
    if status != 0:
        sys.exit(f"report: {' '.join(cmd)} failed ({status})")
    return ru.ru_maxrss, time.monotonic() - t0


def live_latency(build):
    """The tick latency table bench/vm_latency.sh kept from its last run in the qemu guest
    (build/vm/latency/table.md); the report does not boot the guest itself."""
    path = os.path.join(build, "vm", "latency", "table.md")
    try:
        text = open(path).read().rstrip()
    except OSError:
        return None
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(os.path.getmtime(path)))
    return f"{text}\n\n(`bench/vm_latency.sh`, run of {when})"


def live_rss(build):
    """tcestd run's peak RSS as the last vm flood run recorded it (tests/vm/check.py writes
    build/vm/flood/figure.txt); the report does not boot the guest itself."""
    path = os.path.join(build, "vm", "flood", "figure.txt")
    try:
        text = open(path).read()
    except OSError:
        return "not measured: run `ctest --test-dir BUILD -L vm` first (it needs the qemu guest)"
    m = re.search(r"peak RSS ([0-9.]+) MiB", text)
    if not m:
        return "not measured: the last vm flood run predates the figure"
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(os.path.getmtime(path)))
    return f"{m.group(1)} MiB (vm run of {when})"


def performance(a, work, tools, pcfg):
    res = {"machine_before": machine()}
    bench = tools["bench_pipeline"]
    demo = os.path.join(ROOT, "data/drives/demo.log")
    # Google Benchmark: ns per tick.
    js = run([bench, f"--log={demo}", f"--config={pcfg}", "--benchmark_format=json",
              "--benchmark_min_time=%s" % ("0.05" if a.quick else "1"),
              "--benchmark_repetitions=%d" % (1 if a.quick else 3),
              "--benchmark_report_aggregates_only=%s" % ("false" if a.quick else "true")])
    data = json.loads(js)
    res["gbench_context"] = data.get("context", {})
    for b in data["benchmarks"]:
        name = b["run_name"] if "run_name" in b else b["name"]
        if b.get("aggregate_name", "median") not in ("median",) and not a.quick:
            continue
        key = "pipeline" if "Pipeline" in name else "engine"
        res[key] = (b["cpu_time"], b["real_time"])
    # callgrind: instructions per tick, only inside run_pipeline_ticks.
    n = 500 if a.quick else 6000
    if shutil.which("valgrind"):
        cg = os.path.join(work, "callgrind.out")
        run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}",
             "--toggle-collect=*run_pipeline_ticks*", bench, f"--log={demo}", f"--config={pcfg}",
             f"--ticks={n}"])
        tot = next((int(l.split()[1]) for l in open(cg) if l.startswith(("summary:", "totals:"))), None)
        res["ir_per_tick"] = tot / n if tot else None
        res["ir_ticks"] = n
    else:
        res["ir_per_tick"] = None
    # Allocations after warm-up.
    o = run([bench, f"--log={demo}", f"--config={pcfg}", "--allocs"])
    m = re.search(r"pipeline (\d+) in (\d+) ticks.*engine (\d+) in (\d+) ticks", o)
    res["allocs"] = tuple(int(x) for x in m.groups()) if m else None
    # Throughput against log2asc and python3-can.
    secs = 30 if a.quick else 3000
    env = dict(os.environ, RUNS="1" if a.quick else "3")
    o = run([os.path.join(ROOT, "bench/replay_vs_log2asc.sh"), a.build, str(secs)], env=env)
    res["throughput_raw"] = o
    tp = {}
    mm = re.search(r"log: (\d+) frames", o)
    tp["frames"] = float(mm.group(1)) if mm else None
    # Rates from the printed seconds (the script rounds the rates to 0.01 M frames/s).
    for key, pat in [("replay", r"write log\+CSV\): ([0-9.]+) s"),
                     ("core", r"without output files \(parse, decode, estimate\):\s+([0-9.]+) s"),
                     ("log2asc", r"log2asc \(parse and print ASC\):\s+([0-9.]+) s"),
                     ("pycan", r"CanutilsLogReader \(parse into Message objects\):\s+([0-9.]+) s")]:
        mm = re.search(pat, o)
        tp[key] = tp["frames"] / float(mm.group(1)) / 1e6 if mm and tp["frames"] and float(mm.group(1)) > 0 else None
    res["throughput"] = tp
    # Peak memory of replay: the hour-long drive and a tenth of it.
    mem = []
    lengths = (30, 3) if a.quick else (3600, 360)
    for secs in lengths:
        sc = scenario_copy("mixed-hour", os.path.join(work, f"mixed-{secs}.yaml"), {"max_duration_s": secs})
        logp, truth = os.path.join(work, f"mixed-{secs}.log"), os.path.join(work, f"mixed-{secs}-truth.csv")
        run([tools["tcsim"], "--scenario", sc, "--seed", "1", "--config", pcfg, "--out", logp, "--truth", truth])
        frames = sum(1 for line in open(logp) if line.startswith("("))
        rss, wall = max_rss_kib([tools["tcestd"], "replay", logp, "-c", pcfg, "--quiet",
                                 "--out", os.path.join(work, "mem-est.log"), "--csv", os.path.join(work, "mem-est.csv")], work)
        mem.append((secs, frames, rss, wall))
        for p in (logp, truth, os.path.join(work, "mem-est.log"), os.path.join(work, "mem-est.csv")):
            os.remove(p)
    res["memory"] = mem
    res["machine_after"] = machine()
    return res
