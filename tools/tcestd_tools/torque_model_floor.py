"""The error floor of the quasi-static linear tire law (4.2)-(4.4) on tcsim, with ideal sensors.

usage: tools/torque-model-floor CALIBRATION-truth.csv EVAL-truth.csv [...]

Uses only tcsim's truth (the true wheel speeds, speed and effective radius: no sensor at all).
Fits by least squares on the first file's accelerating, clutch-engaged ticks
  T_f = (C (r - v/w_f) + J w_f') / i_fd + c0          ("linear")
  T_f = (C (r - v/w_f - n1 a^2 - n2 a) + J w_f') / i_fd + c0   ("linear + (4.19)", true a)
  T_f = ((C0 + C1 F_zf) (r - v/w_f) + J w_f') / i_fd + c0   ("load-dependent C")
and prints AMSE (5.32) and RMSE% (4.30) of each fit on every file, over the ticks the
torque report scores (truth a > 0.2 m/s^2, clutch state 2 or 3, v >= 1 m/s; |T| >= 20 N m
for the relative error). Keep truth files with `tools/torque-report --keep DIR`.
"""
import csv
import sys

import numpy as np


def load(path):
    rows, w_prev = [], None
    for r in csv.DictReader(open(path, newline="")):
        w_f = 0.5 * (float(r["w_fl_radps"]) + float(r["w_fr_radps"]))
        v, r_f = float(r["v_mps"]), float(r["r_ef_m"])
        w_dot = 0.0 if w_prev is None else (w_f - w_prev) / 0.01
        w_prev = w_f
        if int(r["clutch_state"]) not in (2, 3) or float(r["a_mps2"]) <= 0.2 or v < 1.0:
            continue
        slip = r_f - v / w_f
        a = float(r["a_mps2"])
        rows.append((float(r["t_f_nm"]), slip, slip * float(r["fz_front_n"]), w_dot, a * a, a))
    return np.array(rows)


def design(x, cols):
    return np.column_stack([x[:, c] for c in cols] + [np.ones(len(x))])


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    fits = {"linear": [1, 3], "linear + (4.19)": [1, 3, 4, 5], "load-dependent C": [1, 2, 3]}
    cal = load(sys.argv[1])
    theta = {k: np.linalg.lstsq(design(cal, c), cal[:, 0], rcond=None)[0] for k, c in fits.items()}
    for path in sys.argv[1:]:
        x = load(path)
        cells = []
        for k, c in fits.items():
            e = design(x, c) @ theta[k] - x[:, 0]
            m = np.abs(x[:, 0]) >= 20.0
            cells.append(f"{k}: {np.sqrt(np.mean(e ** 2)):5.1f} N*m "
                         f"{100 * np.sqrt(np.mean((e[m] / x[m, 0]) ** 2)):5.2f} %")
        print(f"{path.rsplit('/', 1)[-1]:34s} " + " | ".join(cells))
    return 0
