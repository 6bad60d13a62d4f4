"""Choose the EKF-UI's noise on the calibration drive only (never on an evaluation drive).

usage: tools/tune-ekf-noise [--config VEHICLE.yaml] [--tcsim PATH] [--input-model M]
                            [--grid KEY=v1,v2,... ...] [--seed N]

Runs tools/torque-report's drive and score (torque_report.run_drive) on tcsim's `calibration` scenario (the drive `tcestd calibrate`
fits the model on, with its front-shaft torque reference) for every combination of the grid
and prints, per combination, the EKF-UI's AMSE (5.32) and RMSE% (5.33) against that
reference and the fraction of its errors within one reported sigma. It picks the
combination with the smallest tick-weighted AMSE among those whose 1-sigma fraction lies in
[0.60, 0.76] (a consistent sigma), or the smallest AMSE if none does. Then, for that
combination, it picks `sd_model_error_rel` (the relative model error added to the published
sigma) as the smallest of 0, 0.01, ... 0.2 for which at least 68 % of the calibration
drive's errors (tick by tick, overtaken and slip together, a gear change's window left out as
tools/compare-truth scores it apart) lie within one sigma, and prints
the whole choice as --set arguments. `tcestd calibrate --driven both` makes the same choice
on a user's calibration log (docs/torque.md, "The EKF-UI's noise, chosen in tcestd calibrate").
"""
import argparse
import csv
import itertools
import math
import os
import shutil
import tempfile

from . import torque_report
from .common import CALIBRATED, binary, require
from .scoring import scored_tick, shift_times

DEFAULT_GRID = [
    "process_sd_t_f_nm=1,2,3,5,10",
    "process_sd_v_mps=0.0005,0.001,0.002,0.005",
    "process_sd_w_f_radps=0.003,0.01,0.03",
]


def calibration_score(a, sets, work):
    """torque_report.score() of the EKF-UI on the calibration drive with the --set list `sets`
    (the drive, its truth and the estimates stay in `work`)."""
    cfg = os.path.join(work, "config-ekf_ui.yaml")
    torque_report.config_for(a.config, "ekf_ui", sets, cfg)
    return torque_report.run_drive(a.tcsim, a.tcestd, a.config, {"ekf_ui": cfg}, work, "calibration", 1)["ekf_ui"]


def sigma_errors(est_path, truth_path):
    """(error, estimate, published sigma) of T_f on the ticks torque_report.score() scores
    (overtaken and slip together, a gear change's window left out) that have a sigma."""
    with open(est_path, newline="") as f:
        est = {r["t_s"]: r for r in csv.DictReader(f)}
    with open(truth_path, newline="") as f:
        truth = list(csv.DictReader(f))
    shifting = shift_times(truth)
    errs = []
    for tr in truth:
        e = est.get(tr["t_s"])
        try:
            t_true, t_est, sd = float(tr["t_f_nm"]), float(e["t_f_nm"]), float(e["t_f_sd_nm"])
            scored = scored_tick(tr)
        except (TypeError, ValueError):
            continue  # a row without a number (an empty clutch state, a missing estimate)
        if scored and tr["t_s"] not in shifting and math.isfinite(t_est) and sd > 0:
            errs.append((t_est - t_true, t_est, sd))
    return errs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default=CALIBRATED)
    ap.add_argument("--tcsim", default=binary("tcsim"))
    ap.add_argument("--tcestd", default=binary("tcestd"))
    ap.add_argument("--input-model", default="random_walk")
    ap.add_argument("--grid", action="append", default=None)
    ap.add_argument("--set", action="append", default=[], help="fixed KEY=VALUE for every run")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    require("tune-ekf-noise", (a.tcsim, a.tcestd))
    grid = [(kv.split("=", 1)[0], kv.split("=", 1)[1].split(",")) for kv in (a.grid or DEFAULT_GRID)]
    work = tempfile.mkdtemp(prefix="tune-ekf-")
    rows = []
    for values in itertools.product(*[v for _, v in grid]):
        sets = [f"input_model={a.input_model}"] + a.set + [f"{k}={v}" for (k, _), v in zip(grid, values)]
        res, _, _ = calibration_score(a, sets, work)
        over, slip = res[2], res.get(3)
        n2, n3 = over.n, slip.n if slip else 0
        amse = ((over.amse() ** 2 * n2 + (slip.amse() ** 2 * n3 if slip else 0.0)) / (n2 + n3)) ** 0.5
        zs = [s.within_sd() for s in res.values() if s.within_sd() is not None]
        z = sum(zs) / len(zs)
        desc = " ".join(f"{k}={v}" for (k, _), v in zip(grid, values))
        print(f"{desc:70s} AMSE {amse:6.1f} N*m  overtaken {over.rmse_pct():6.2f}%  slip "
              f"{f'{slip.rmse_pct():.2f}' if slip else '-':>6s}%  within 1 sd {100 * z:3.0f}%", flush=True)
        rows.append((amse, z, values))
    ok = [r for r in rows if 0.60 <= r[1] <= 0.76]
    pick = min(ok or rows, key=lambda r: r[0])
    choice = [f"{k}={v}" for (k, _), v in zip(grid, pick[2])]
    print(("consistent sigma: " if ok else "no combination has a consistent sigma; smallest AMSE: ")
          + " ".join(choice) + f"  (AMSE {pick[0]:.1f} N*m, within 1 sd {100 * pick[1]:.0f}%)")
    # Stage 2: the relative model error of the published sigma, on the same drive.
    calibration_score(a, ["sd_model_error_rel=0", f"input_model={a.input_model}"] + a.set + choice, work)
    errs = sigma_errors(os.path.join(work, "calibration-1-ekf_ui.csv"),
                        os.path.join(work, "calibration-1-truth.csv"))
    shutil.rmtree(work, ignore_errors=True)
    eps = 0.0
    for i in range(21):
        eps = 0.01 * i
        frac = sum(abs(d) <= math.sqrt(sd * sd + (eps * t) ** 2) for d, t, sd in errs) / len(errs)
        if frac >= 0.68:
            break
    print(f"sd_model_error_rel={eps:.2f}: {100 * frac:.0f}% of {len(errs)} calibration-drive errors within 1 sd")
    print("choice: " + " ".join(f"--set {c}" for c in choice + [f"sd_model_error_rel={eps:.2f}"]))
    return 0
