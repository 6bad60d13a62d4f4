"""The error floor of the linear tire law (4.2)-(4.4) on tcsim, with ideal sensors: the text's
quasi-static law and the transient slip (R.1)-(R.2) of docs/equations.md.

usage: tools/torque-model-floor CALIBRATION-truth.csv EVAL-truth.csv [...]

Uses only tcsim's truth (the true wheel speeds, speed and effective radius: no sensor at all).
Fits by least squares on the first file's accelerating, clutch-engaged ticks
  T_f = (C (r - v/w_f) + J w_f') / i_fd + c0          ("linear")
  T_f = (C (r - v/w_f - n1 a^2 - n2 a) + J w_f') / i_fd + c0   ("linear + (4.19)", true a)
  T_f = ((C0 + C1 F_zf) (r - v/w_f) + J w_f') / i_fd + c0   ("load-dependent C")
  T_f = (C r lambda' + J w_f') / i_fd + c0, lambda' the slip (4.3) through (R.2)
                                                      ("transient", sigma chosen on the first
                                                       file among 0.05..1.0 m)
and prints AMSE (5.32) and RMSE% (4.30) of each fit on every file, over the ticks the
torque report scores (truth a > 0.2 m/s^2, clutch state 2 or 3, v >= 1 m/s; |T| >= 20 N m
for the relative error). Keep truth files with `tools/torque-report --keep DIR`, or take
them from `tools/family-report --work DIR` (DIR/vehicle-N/cal-truth.csv, eval-*-truth.csv).
"""
import csv
import math
import sys

import numpy as np

SIGMAS = [0.05 * k for k in range(1, 21)]  # m


def load(path, sigma=0.0):
    """The scored ticks' [T_f, slip, slip F_z, w_f', a^2, a]; with sigma > 0 the slip is the
    transient one (R.2), run over every tick of the file."""
    rows, w_prev, t_prev, lam = [], None, None, None
    for r in csv.DictReader(open(path, newline="")):
        t = float(r["t_s"])
        w_f = 0.5 * (float(r["w_fl_radps"]) + float(r["w_fr_radps"]))
        v, r_f = float(r["v_mps"]), float(r["r_ef_m"])
        w_dot = 0.0 if w_prev is None else (w_f - w_prev) / 0.01
        w_prev = w_f
        tire = r_f * w_f
        steady = (tire - v) / tire if tire > 0.5 else 0.0
        dt = None if t_prev is None else t - t_prev
        t_prev = t
        if sigma <= 0.0 or lam is None or not dt or dt <= 0.0 or dt > 0.1:
            lam = steady
        else:
            lam += -math.expm1(-dt * max(abs(v), 0.5) / sigma) * (steady - lam)
        if int(r["clutch_state"]) not in (2, 3) or float(r["a_mps2"]) <= 0.2 or v < 1.0:
            continue
        slip = r_f * lam
        a = float(r["a_mps2"])
        rows.append((float(r["t_f_nm"]), slip, slip * float(r["fz_front_n"]), w_dot, a * a, a))
    return np.array(rows)


def design(x, cols):
    return np.column_stack([x[:, c] for c in cols] + [np.ones(len(x))])


def scores(x, cols, theta):
    e = design(x, cols) @ theta - x[:, 0]
    m = np.abs(x[:, 0]) >= 20.0
    return np.sqrt(np.mean(e ** 2)), 100 * np.sqrt(np.mean((e[m] / x[m, 0]) ** 2))


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    fits = {"linear": [1, 3], "linear + (4.19)": [1, 3, 4, 5], "load-dependent C": [1, 2, 3]}
    cal = load(sys.argv[1])
    theta = {k: np.linalg.lstsq(design(cal, c), cal[:, 0], rcond=None)[0] for k, c in fits.items()}
    # The transient slip: sigma by the calibration file's residual, C with it.
    best = None
    for s in SIGMAS:
        x = load(sys.argv[1], s)
        th = np.linalg.lstsq(design(x, [1, 3]), x[:, 0], rcond=None)[0]
        rms = scores(x, [1, 3], th)[0]
        if best is None or rms < best[0]:
            best = (rms, s, th)
    _, sigma, th_tr = best
    print(f"transient: sigma {sigma:.2f} m chosen on {sys.argv[1].rsplit('/', 1)[-1]}")
    for path in sys.argv[1:]:
        x, xt = load(path), load(path, sigma)
        cells = []
        for k, c in fits.items():
            amse, rmse = scores(x, c, theta[k])
            cells.append(f"{k}: {amse:5.1f} N*m {rmse:5.2f} %")
        amse, rmse = scores(xt, [1, 3], th_tr)
        cells.append(f"transient: {amse:5.1f} N*m {rmse:5.2f} %")
        print(f"{path.rsplit('/', 1)[-1]:34s} " + " | ".join(cells))
    return 0
