"""Chapter 6 figures on tcsim's repeated-engagement drive (wear-50).

usage: tools/friction-report [--tcsim PATH] [--tcestd PATH] [--config VEHICLE.yaml]
                             [--torque-config CAL.yaml | --no-torque-calibration]
                             [--scenario NAME] [--seed N] [--set KEY=VALUE ...] [--keep DIR]

Generates the drive with tcsim, replays it with `tcestd replay --state`, and prints:
  1. node convergence over engagements (Fig. 6.7): the table's nodes after each engagement;
  2. the table-predicted clutch torque n_c mu F_N R_ceff against the truth and against the
     EKF-UI T_f over the slip phases (the text: AMSE 14.8 N*m, RMSE 2.66 %), and the fused
     torque against the truth;
  3. the table against tcsim's true mu curve at the nodes;
and the same table fed with tcsim's TRUE T_c and F_N (from the truth CSV), so that the
table's own quality is visible apart from its inputs'. The table is re-run here in Python
from the replay's CSV (fresh mu_c samples at |slip|) with the same algorithm (6.10') as
estimators/src/friction/adaptive_table.cpp; its final nodes are checked against the daemon's.
--torque-config CAL.yaml (default config/examples/example_4wd_calibrated.yaml): the torque
calibration of docs/torque.md is applied to --config: every key whose comment in CAL.yaml says
"calibrated" or "tune-ekf-noise" (radii, slip stiffnesses, (4.19), the EKF-UI's input model
and noise) is written in at its section path (before --set).
--set KEY=VALUE replaces the value of KEY in the configuration (SECTION.KEY, or a longer
path, for a key that occurs in several sections), as tools/touchpoint-report does.
"""
import argparse
import csv
import math
import os
import subprocess
import sys
import tempfile

import yaml

from . import yaml_keys
from .common import CALIBRATED, EXAMPLE, absolute_dbc, binary, num
from .scoring import err_stats

FRICTION = ("estimators", "friction")


def set_keys(text, specs):
    """`text` with each KEY=VALUE written in, KEY a key or the end of its section path."""
    changes = []
    for kv in specs:
        key, value = kv.split("=", 1)
        try:
            changes.append((yaml_keys.find(text, key).path, value))
        except LookupError as e:
            sys.exit(f"friction-report: {e}")
    return yaml_keys.set_values(text, changes)


def calibration_sets(path):
    """(path, value) of every value of the calibrated example whose comment says "calibrated"
    or "tune-ekf-noise"."""
    return yaml_keys.marked(open(path).read(), r"calibrated|tune-ekf-noise")


def table_setup(text):
    """(n_c R_ceff (6.1)-(6.2), the table's nodes, Table's parameters) of a configuration's
    estimators.friction."""
    cfg = yaml.safe_load(text)
    f = lambda path, default: float(yaml_keys.lookup(cfg, FRICTION + path, default))
    arm = f(("surfaces",), 12) * 0.5 * (f(("inner_radius_m",), 0.054) + f(("outer_radius_m",), 0.070))
    nodes = [float(v) for v in yaml_keys.lookup(cfg, FRICTION + ("table", "nodes_rpm"))]
    table = dict(theta0=f(("table", "initial_value"), 0.11),
                 beta=f(("table", "forgetting"), 0.999),
                 r0=f(("table", "initial_information"), 1.0),
                 floor=f(("table", "floor_information"), 1.0),
                 sd0=f(("table", "initial_residual_sd"), 0.01),
                 tau=f(("table", "residual_time_constant_samples"), 500))
    return arm, nodes, table


def fusion_gate(text):
    """(min |slip| rpm, min F_N N) of the fusion (estimators.friction)."""
    cfg = yaml.safe_load(text)
    return (float(yaml_keys.lookup(cfg, FRICTION + ("fusion", "min_slip_rpm"), 1.0)),
            float(yaml_keys.lookup(cfg, FRICTION + ("min_normal_force_n",), 300)))


class Table:
    """The RLS table of (6.10') in information form, Thomas solve: as adaptive_table.cpp."""

    def __init__(self, nodes, theta0, beta, r0, floor, sd0, tau):
        self.x = list(nodes)
        n = len(nodes)
        self.th = [theta0] * n
        self.d = [r0] * n
        self.o = [0.0] * n
        self.beta, self.floor, self.a = beta, floor, 1.0 / tau
        self.var = sd0 * sd0
        self.counts = [0] * n

    def locate(self, x):
        xs = self.x
        if x <= xs[0]:
            return 0, 0.0
        if x >= xs[-1]:
            return len(xs) - 2, 1.0
        i = max(k for k in range(len(xs) - 1) if xs[k] <= x)
        return i, (x - xs[i]) / (xs[i + 1] - xs[i])

    @staticmethod
    def solve(d, o, rhs):
        n = len(d)
        c, z = [0.0] * n, [0.0] * n
        m = d[0]
        c[0] = o[0] / m if n > 1 else 0.0
        z[0] = rhs[0] / m
        for k in range(1, n):
            m = d[k] - o[k - 1] * c[k - 1]
            c[k] = o[k] / m if k + 1 < n else 0.0
            z[k] = (rhs[k] - o[k - 1] * z[k - 1]) / m
        for k in range(n - 2, -1, -1):
            z[k] -= c[k] * z[k + 1]
        return z

    def learn(self, x, y):
        i, r = self.locate(abs(x))
        p0, p1 = 1.0 - r, r
        e = y - (p0 * self.th[i] + p1 * self.th[i + 1])
        leak = (1.0 - self.beta) * self.floor
        d = [self.beta * v + leak for v in self.d]
        o = [self.beta * v for v in self.o]
        d[i] += p0 * p0
        d[i + 1] += p1 * p1
        o[i] += p0 * p1
        phi = [0.0] * len(d)
        phi[i], phi[i + 1] = p0, p1
        g = self.solve(d, o, phi)
        self.d, self.o = d, o
        self.th = [t + gk * e for t, gk in zip(self.th, g)]
        self.var += self.a * (e * e - self.var)
        self.counts[i if r < 0.5 else i + 1] += 1

    def value(self, x):
        i, r = self.locate(abs(x))
        return (1.0 - r) * self.th[i] + r * self.th[i + 1]


def true_mu(s, temp_c):
    # docs/tcsim.md: mu = [mu0 + (mu1 - mu0)(1 - e^{-s/s0}) + mu_v s] (1 - k_T (T - 60))
    return (0.095 + 0.027 * (1.0 - math.exp(-s / 6.0)) + 1e-4 * s) * (1.0 - 1.5e-3 * (temp_c - 60.0))


def replay_tables(rows, tr, nodes, tp, arm):
    """Two tables learned over a replay: from the pipeline's fresh mu_c samples (the estimates'
    rows) and from the truth's T_c / (arm F_N). Returns both, their nodes after each engagement
    and at the end, the truly slipping ticks with F_N > 300 N as (estimate row, truth row),
    their clutch temperatures and the number of engagements."""
    t_est = Table(nodes, **tp)
    t_true = Table(nodes, **tp)
    snaps_est, snaps_true = [], []
    last_eng = 0
    slip_rows = []
    temps = []
    for e in rows:
        t = tr.get(e["t_s"])
        if t is None:
            continue
        if int(e["mu_flags"] or 0) & 1 and num(e["mu_c"]) is not None and num(e["slip_rpm"]) is not None:
            t_est.learn(num(e["slip_rpm"]), num(e["mu_c"]))
        tc, fn, st = num(t["t_c_nm"]), num(t["f_n_n"]), int(t["clutch_state"])
        s_true = num(t["slip_rpm"])
        if st == 3 and tc is not None and fn is not None and fn > 300.0 and s_true is not None:
            t_true.learn(s_true, tc / (arm * fn))
            temps.append(num(t["clutch_temp_c"]) or 60.0)
            slip_rows.append((e, t))
        eng = int(t["engagements"])
        if eng != last_eng:
            snaps_est.append(list(t_est.th))
            snaps_true.append(list(t_true.th))
            last_eng = eng
    snaps_est.append(list(t_est.th))
    snaps_true.append(list(t_true.th))
    return t_est, t_true, snaps_est, snaps_true, slip_rows, temps, last_eng


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tcsim", default=binary("tcsim"))
    ap.add_argument("--tcestd", default=binary("tcestd"))
    ap.add_argument("--config", default=EXAMPLE)
    ap.add_argument("--scenario", default="wear-50")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--torque-config", default=CALIBRATED)
    ap.add_argument("--no-torque-calibration", action="store_true")
    ap.add_argument("--keep")
    a = ap.parse_args()
    work = a.keep or tempfile.mkdtemp(prefix="friction-report-")
    os.makedirs(work, exist_ok=True)
    text = absolute_dbc(open(a.config).read(), a.config)
    cal = [] if a.no_torque_calibration else calibration_sets(a.torque_config)
    try:
        text = yaml_keys.set_values(text, cal)
    except LookupError as e:
        sys.exit(f"friction-report: {a.torque_config}: {e} in {a.config}")
    text = set_keys(text, a.set)
    cfg = os.path.join(work, "vehicle.yaml")
    open(cfg, "w").write(text)
    log, truth, est = (os.path.join(work, n) for n in ("drive.log", "truth.csv", "est.csv"))
    state = os.path.join(work, "learned.state")
    if os.path.exists(state):
        os.remove(state)
    subprocess.run([a.tcsim, "--scenario", a.scenario, "--seed", str(a.seed), "--config", a.config,
                    "--out", log, "--truth", truth], check=True, stdout=subprocess.DEVNULL)
    out = subprocess.run([a.tcestd, "replay", log, "-c", cfg, "--csv", est, "--state", state],
                         check=True, capture_output=True, text=True).stdout
    daemon_table = next((l for l in out.splitlines() if l.startswith("  table")), "")

    arm, nodes, tp = table_setup(text)  # arm: n_c R_ceff, (6.1)-(6.2)

    with open(truth, newline="") as f:
        tr = {r["t_s"]: r for r in csv.DictReader(f)}
    with open(est, newline="") as f:
        rows = list(csv.DictReader(f))

    t_est, t_true, snaps_est, snaps_true, slip_rows, temps, last_eng = replay_tables(rows, tr, nodes, tp, arm)

    print("torque calibration: " + (f"{len(cal)} keys from {a.torque_config}" if cal else "none"))
    print(f"friction-report: {a.scenario} seed {a.seed}, {len(rows)} ticks, "
          f"{last_eng} engagements, n_c R_ceff = {arm:.4f} m, nodes {nodes} rpm")
    print(f"daemon's final table: {daemon_table.strip()}")
    print("python replica (pipeline samples): " +
          " ".join(f"{v:.5f}" for v in t_est.th) + f"  counts {t_est.counts}")
    print()
    print("1. Node convergence over engagements (Fig. 6.7): mu at the nodes after engagement k")
    hdr = " ".join(f"{x:>7g}rpm" for x in nodes)
    print(f"   {'k':>4s} | pipeline inputs: {hdr} | true T_c, F_N: {hdr}")
    n_snap = len(snaps_est)
    for k in sorted(set([0, 1, 2, 3, 5, 10, 20, 30, 40, 50, n_snap - 1])):
        if k < n_snap:
            print(f"   {k:4d} | {'':16s} " + " ".join(f"{v:10.5f}" for v in snaps_est[k]) +
                  f" | {'':14s} " + " ".join(f"{v:10.5f}" for v in snaps_true[k]))

    temp = sum(temps) / len(temps) if temps else 60.0
    print()
    print(f"3. Table against the true mu curve at the nodes (true curve at the mean slip-phase "
          f"clutch temperature {temp:.1f} degC)")
    print("   node rpm | true mu | table (pipeline) err % | table (true T_c, F_N) err % | samples (pipeline / truth)")
    for k, x in enumerate(nodes):
        m = true_mu(x, temp)
        pe, te = t_est.th[k], t_true.th[k]
        print(f"   {x:8g} | {m:7.4f} | {pe:8.4f} {100 * (pe - m) / m:+7.2f} | "
              f"{te:8.4f} {100 * (te - m) / m:+7.2f} | {t_est.counts[k]:6d} / {t_true.counts[k]:6d}")

    # 2. Torques over the slip phases (truth clutch_state 3, F_N > 300 N).
    tab, ekf, fus, tab_vs_ekf, tab_true = [], [], [], [], []
    z_in = z_n = 0
    for e, t in slip_rows:
        tc = num(t["t_c_nm"])
        tt, tf, tfu = num(e["t_c_table_nm"]), num(e["t_f_nm"]), num(e["t_c_fused_nm"])
        if tt is not None and tf is not None and tfu is not None:
            tab.append((tt, tc))
            ekf.append((tf, tc))
            fus.append((tfu, tc))
            tab_vs_ekf.append((tt, tf))
            sd = num(e["t_c_fused_sd_nm"])
            if sd:
                z_n += 1
                z_in += abs(tfu - tc) <= sd
        # The truth-fed table's torque with the true F_N at the true slip (after learning).
        tab_true.append((arm * t_true.value(num(t["slip_rpm"])) * num(t["f_n_n"]), tc))
    print()
    print("2. Clutch torque over the slip phases (truth: slipping, F_N > 300 N), AMSE = RMS error")
    print("   (N*m), RMSE % over |T| >= 20 N*m; the text: table vs T_f 14.8 N*m / 2.66 %")
    for name, pairs in [("table n_c mu F_N R_ceff vs truth", tab),
                        ("EKF-UI T_f vs truth", ekf),
                        ("fused vs truth", fus),
                        ("table vs EKF-UI T_f (the text's comparison)", tab_vs_ekf),
                        ("truth-fed table (end state) x true F_N vs truth", tab_true)]:
        am, rm, n = err_stats(pairs)
        print(f"   {name:50s} AMSE {am:8.1f} N*m  RMSE {rm:7.2f} %  n {n}")
    if z_n:
        print(f"   fused |error| <= its SD on {100.0 * z_in / z_n:.1f} % of {z_n} ticks")
    # Each side's SD against its error over the same slip ticks (68 % for an honest SD).
    for name, col, sdcol in [("EKF-UI T_f", "t_f_nm", "t_f_sd_nm"),
                             ("table (SD with the bias term when fusing)", "t_c_table_nm",
                              "t_c_table_sd_nm"),
                             ("fused", "t_c_fused_nm", "t_c_fused_sd_nm")]:
        zs = [abs(num(e[col]) - num(t["t_c_nm"])) <= num(e[sdcol]) for e, t in slip_rows
              if num(e[col]) is not None and num(e[sdcol]) is not None]
        sds = sorted(num(e[sdcol]) for e, _ in slip_rows if num(e[sdcol]) is not None)
        if zs:
            print(f"   {name:50s} within 1 SD {100.0 * sum(zs) / len(zs):5.1f} %  median SD "
                  f"{sds[len(sds) // 2]:7.1f} N*m  n {len(zs)}")
    # Where the fusion ran: the estimated |slip| >= fusion.min_slip_rpm and F_N >= the floor.
    f_slip, f_fn = fusion_gate(text)
    gate = [(e, t) for e, t in slip_rows
            if num(e["slip_rpm"]) is not None and abs(num(e["slip_rpm"])) >= f_slip
            and num(e["f_n_n"]) is not None and num(e["f_n_n"]) >= f_fn]
    own = [(e, t) for e, t in slip_rows if e["clutch_state"] == "3"]
    print(f"   of these slip ticks the estimator's clutch state says slip on {len(own)}, "
          f"the fusion gate (|slip| >= {f_slip:g} rpm, F_N >= {f_fn:g} N) holds on {len(gate)}:")
    for name, col in [("table vs truth", "t_c_table_nm"), ("EKF-UI vs truth", "t_f_nm"),
                      ("fused vs truth", "t_c_fused_nm")]:
        pairs = [(num(e[col]), num(t["t_c_nm"])) for e, t in gate if num(e[col]) is not None]
        am, rm, n = err_stats(pairs)
        print(f"   {name:50s} AMSE {am:8.1f} N*m  RMSE {rm:7.2f} %  n {n}")
    # Second half only: the table has learned.
    half = len(slip_rows) // 2
    print("   second half of the slip ticks (table learned):")
    for name, pairs in [("table vs truth", tab[half:]), ("EKF-UI vs truth", ekf[half:]),
                        ("fused vs truth", fus[half:])]:
        am, rm, n = err_stats(pairs)
        print(f"   {name:50s} AMSE {am:8.1f} N*m  RMSE {rm:7.2f} %  n {n}")
    print(f"\n(files in {work})")
