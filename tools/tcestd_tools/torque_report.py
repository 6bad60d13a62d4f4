"""Table 4.2 / 5.1-style comparison of the clutch torque models on tcsim drives.

usage: tools/torque-report [--tcsim PATH] [--tcestd PATH] [--config VEHICLE.yaml]
                           [--sim-config VEHICLE.yaml] [--seeds N] [--set KEY=VALUE ...]
                           [--scenario NAME ...] [--keep DIR]

Generates each scenario's drive with tcsim (default build/tools/tcsim/tcsim), replays it with
every model (ctm1, ctm2, ctm3, ekf_ui) through `tcestd replay` with the configuration's
`estimators.torque.model` replaced, and scores the estimates against the truth over the
accelerating ticks with the clutch engaged, as tools/compare-truth does: AMSE (5.32) in N*m
and RMSE% (4.30)/(5.33), overtaken and slip separately (both without the ticks of a gear
change's window, scoring.shift_times), with the speed and front radius errors beside them.
--set KEY=VALUE replaces the value of KEY in the configuration (SECTION.KEY, or a longer path,
for a key that occurs in several sections), e.g. --set n_f1_s4_per_m=0.
--sim-config gives tcsim a different configuration (one whose loader predates a key of the
estimators' configuration). Other tools call run_drive() and config_for() (tools/tune-ekf-noise).
"""
import argparse
import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile

from . import yaml_keys
from .common import EXAMPLE, absolute_dbc, binary, num, require
from .scoring import TorqueErrors, scored_tick, shift_times

MODELS = ["ctm1", "ctm2", "ctm3", "ekf_ui"]
# Overtaken-only and overtaken-plus-slip scenarios, as Tables 4.2 and 5.1 split them.
SCENARIOS = ["standing-start-locked", "shifts-under-load", "launch-slip", "demo"]


def score(est_path, truth_path):
    """({clutch state: TorqueErrors} for the states 2 and 3 that have scored ticks outside a
    gear change's window, speed RMSE m/s above 1 m/s, mean front radius error mm)."""
    with open(est_path, newline="") as f:
        est = {r["t_s"]: r for r in csv.DictReader(f)}
    acc = {st: TorqueErrors() for st in (2, 3)}
    v2 = vn = 0
    rf = []
    with open(truth_path, newline="") as f:
        truth = list(csv.DictReader(f))
    shifting = shift_times(truth)
    for tr in truth:
        e = est.get(tr["t_s"])
        if e is None:
            continue
        vt, ve = num(tr["v_mps"]), num(e["v_mps"])
        if vt is not None and vt > 1.0 and ve is not None:
            v2 += (ve - vt) ** 2
            vn += 1
        rt, re_ = num(tr["r_ef_m"]), num(e["r_ef_m"])
        if rt is not None and re_ is not None:
            rf.append(re_ - rt)
        if scored_tick(tr) and tr["t_s"] not in shifting:
            acc[int(tr["clutch_state"])].add(num(e["t_f_nm"]), num(tr["t_f_nm"]), num(e["t_f_sd_nm"]))
    vr = math.sqrt(v2 / vn) if vn else float("nan")
    rfm = 1e3 * sum(rf) / len(rf) if rf else float("nan")
    return {st: s for st, s in acc.items() if s.n}, vr, rfm


def config_for(base, model, sets, path):
    """A copy of the configuration `base` at `path` with estimators.torque.model and each
    KEY=VALUE of `sets` replaced, its DBC path made absolute."""
    text = absolute_dbc(open(base).read(), base)
    changes = [(("estimators", "torque", "model"), model)]
    try:
        for kv in sets:
            k, v = kv.split("=", 1)
            changes.append((yaml_keys.find(text, k, where=base).path, v))
        text = yaml_keys.set_values(text, changes)
    except LookupError as e:
        sys.exit(f"torque-report: {e}")
    with open(path, "w") as f:
        f.write(text)


def run_drive(tcsim, tcestd, sim_cfg, cfgs, work, scenario, seed):
    """One scenario's drive from tcsim, replayed with each model's configuration ({model:
    path}): {model: score()} (the files stay in `work`)."""
    log = os.path.join(work, f"{scenario}-{seed}.log")
    truth = os.path.join(work, f"{scenario}-{seed}-truth.csv")
    subprocess.run([tcsim, "--scenario", scenario, "--config", sim_cfg, "--out", log,
                    "--truth", truth, "--seed", str(seed)], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    out = {}
    for m, cfg in cfgs.items():
        est = os.path.join(work, f"{scenario}-{seed}-{m}.csv")
        subprocess.run([tcestd, "replay", log, "-c", cfg, "--quiet", "--csv", est], check=True)
        out[m] = score(est, truth)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tcsim", default=binary("tcsim"))
    ap.add_argument("--tcestd", default=binary("tcestd"))
    ap.add_argument("--config", default=EXAMPLE)
    ap.add_argument("--sim-config", default=None)
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--scenario", action="append", default=None)
    ap.add_argument("--model", action="append", default=None, choices=MODELS,
                    help="score only these models (default all four)")
    ap.add_argument("--keep", default=None, help="keep drives and estimates in this folder")
    a = ap.parse_args()
    require("torque-report", (a.tcsim, a.tcestd))
    scenarios = a.scenario or SCENARIOS
    models = a.model or MODELS
    work = a.keep or tempfile.mkdtemp(prefix="torque-report-")
    os.makedirs(work, exist_ok=True)
    cfgs = {}
    for m in models:
        cfgs[m] = os.path.join(work, f"config-{m}.yaml")
        config_for(a.config, m, a.set, cfgs[m])
    sim_cfg = a.sim_config or a.config
    print(f"torque-report: tcsim {a.tcsim}, config {a.config}"
          + (f" (tcsim: {sim_cfg})" if a.sim_config else "")
          + (f", set {' '.join(a.set)}" if a.set else "") + f", seeds 1..{a.seeds}")
    print(f"{'scenario':23s} {'model':7s} | {'overtaken AMSE':>14s} {'RMSE%':>7s} {'n':>5s} | "
          f"{'slip AMSE':>9s} {'RMSE%':>7s} {'n':>5s} | {'v RMSE':>7s} {'r_ef err':>8s} | {'|e|<sd':>6s}")
    totals = {m: {2: [0.0, 0.0, 0], 3: [0.0, 0.0, 0]} for m in models}
    zt = {m: [0, 0] for m in models}  # errors within one sigma, ticks with a sigma
    for sc in scenarios:
        for seed in range(1, a.seeds + 1):
            scores = run_drive(a.tcsim, a.tcestd, sim_cfg, cfgs, work, sc, seed)
            for m in models:
                res, vr, rfm = scores[m]
                cells = []
                for st in (2, 3):
                    if st in res:
                        s = res[st]
                        amse, rmse, n = s.amse(), s.rmse_pct(), s.n
                        zt[m][0] += s.z1
                        zt[m][1] += s.nz
                        cells.append(f"{amse:9.1f} N*m {rmse:6.2f}% {n:5d}" if st == 2 else
                                     f"{amse:9.1f} {rmse:6.2f}% {n:5d}")
                        t = totals[m][st]
                        t[0] += amse * amse * n
                        t[1] += rmse * rmse * n
                        t[2] += n
                    else:
                        cells.append(f"{'-':>14s} {'-':>7s} {'-':>5s}" if st == 2 else
                                     f"{'-':>9s} {'-':>7s} {'-':>5s}")
                zs = [res[st].within_sd() for st in res if res[st].within_sd() is not None]
                zcell = f"{100 * sum(zs) / len(zs):5.0f}%" if zs else "     -"
                name = sc if seed == 1 else f"{sc} #{seed}"
                print(f"{name:23s} {m:7s} | {cells[0]} | {cells[1]} | {vr:7.4f} {rfm:6.2f}mm | {zcell}")
    print("all scenarios (tick-weighted):")
    for m in models:
        row = []
        for st in (2, 3):
            t = totals[m][st]
            row.append(f"{math.sqrt(t[0] / t[2]):7.1f} N*m {math.sqrt(t[1] / t[2]):6.2f}%" if t[2] else "      -")
        z = (f"   within 1 sd {100.0 * zt[m][0] / zt[m][1]:.0f}% of {zt[m][1]} ticks"
             if zt[m][1] else "")
        print(f"  {m:7s} overtaken {row[0]}   slip {row[1]}{z}")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 0
