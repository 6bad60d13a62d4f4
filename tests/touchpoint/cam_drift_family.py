#!/usr/bin/env python3
"""The home-stop check measured on the vehicle family (docs/touchpoint.md "Cam sensor drift").

For each vehicle: the bench (actuator-bench, seed 11) gives home_stop_v through
`tcestd calibrate-actuator`; cam-drift-keyon (0.12 V from key-on) and its twin without drift
(seed 2, and --seeds more) are replayed with that reference; the offset each drive's stop shows
(calibrate-actuator on the drive's log, the same estimator), the first flagged tick (status bit
15) and the flagged ticks of the drives without drift are printed.

usage: cam_drift_family.py TCESTD TCSIM SRC [--vehicles 1-5] [--seeds 2] [--tolerance V]
"""
import argparse, csv, os, re, subprocess, sys, tempfile

def run(*cmd, ok=(0,)):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode not in ok:
        sys.exit("%s: exit %d\n%s" % (" ".join(cmd), p.returncode, p.stderr))
    return p.stdout

def home_of(tcestd, log, cfg):
    out = run(tcestd, "calibrate-actuator", log, "-c", cfg, ok=(0, 3))
    m = re.search(r"^    home_stop_v: ([-0-9.]+) ", out, re.M)
    return float(m.group(1)) if m else float("nan")

def flags(path):
    rows = list(csv.DictReader(open(path)))
    t0 = float(rows[0]["t_s"])
    hits = [float(r["t_s"]) - t0 for r in rows if int(r["status_bits"]) & 0x8000]
    return hits[0] if hits else float("nan"), len(hits), len(rows)

def vehicles(spec):
    out = []
    for part in spec.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("tcestd"); ap.add_argument("tcsim"); ap.add_argument("src")
    ap.add_argument("--vehicles", default="1-5")
    ap.add_argument("--seeds", default="2")
    ap.add_argument("--tolerance", type=float, default=None)
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    scen = os.path.join(a.src, "tools/tcsim/scenarios/cam-drift-keyon.yaml")
    print("vehicle  home_stop_v  bench err mV | seed  clean offset mV  drift offset mV  "
          "flag at s  flagged ticks (drift)  flagged ticks (clean)")
    with tempfile.TemporaryDirectory() as w:
        clean = os.path.join(w, "clean.yaml")
        open(clean, "w").write(open(scen).read().replace("cam_drift_v: 0.12", "cam_drift_v: 0.0"))
        for v in vehicles(a.vehicles):
            run(a.tcsim, "--vehicle", str(v), "--write-vehicle", w)
            cfg = os.path.join(w, "vehicle-%d.yaml" % v)
            bench, truth = os.path.join(w, "bench.log"), os.path.join(w, "bench.csv")
            run(a.tcsim, "--vehicle", str(v), "--config", cfg, "--scenario", "actuator-bench",
                "--seed", "11", "--out", bench, "--truth", truth)
            home = home_of(a.tcestd, bench, cfg)
            true0 = min(float(r["cam_v"]) for r in csv.DictReader(open(truth)))
            layer = os.path.join(w, "home-%d.yaml" % v)
            tol = "" if a.tolerance is None else "    tolerance_v: %g\n" % a.tolerance
            open(layer, "w").write("base: vehicle-%d.yaml\nestimators:\n  cam_reference:\n"
                                   "    home_stop_v: %.4f\n%s" % (v, home, tol))
            for s in seeds:
                res = {}
                for case, sc in (("drift", "cam-drift-keyon"), ("clean", clean)):
                    log, est = os.path.join(w, case + ".log"), os.path.join(w, case + ".csv")
                    run(a.tcsim, "--vehicle", str(v), "--config", cfg, "--scenario", sc,
                        "--seed", str(s), "--out", log)
                    run(a.tcestd, "replay", log, "-c", layer, "--quiet", "--csv", est)
                    res[case] = (home_of(a.tcestd, log, layer) - home, flags(est))
                print("%7d  %11.4f  %12.1f | %4d  %15.1f  %15.1f  %9.2f  %21s  %21d" % (
                    v, home, 1e3 * (home - true0), s, 1e3 * res["clean"][0], 1e3 * res["drift"][0],
                    res["drift"][1][0], "%d/%d" % res["drift"][1][1:], res["clean"][1][1]),
                    flush=True)

main()
