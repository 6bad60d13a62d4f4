"""Touchpoint figures in the manner of Table 2.2, on tcsim drives, for each scheme.

usage: tools/touchpoint-report [--tcsim PATH] [--tcestd PATH] [--config VEHICLE.yaml]
                               [--sim-config VEHICLE.yaml] [--out DIR] [--seed N[,N...]]
                               [--set KEY=VALUE ...]

Generates tcsim's repeated-engagement scenario (wear-50: 60 slipping launches with slow wear)
and the cam-drift-long scenario (0.12 V offset on the cam sensor, ramped in from 240 s, after
the estimators have converged; cam-drift starts at 60 s, before they have), replays each with tcestd once
per scheme (adaptive, backstepping, direct: `estimators.touchpoint.scheme` replaced in a copy
of the configuration), and prints per scheme:
  - mean error of x_ct against truth at the end of each engagement, in % of the mean true
    x_ct, and the SD of that error across engagements in % (Table 2.2's robustness metric;
    the truth drifts with wear, so the SD is taken of the error, not of the estimate);
  - the same against x_ct_lin (tcsim's touchpoint as the linear spring (2.11) sees it);
  - the same in % of the touchpoint in cam-sensor volts, Table 2.2's own unit (3.02 V there):
    the error converted by the configuration's cam calibration, divided by the mean true
    touchpoint in volts (which includes the sensor's offset, so these are smaller);
  - engagements with a valid estimate;
  - for cam-drift-long: the shift of the estimate across the drift minus the true shift, against
    what the geometry implies (k_br k_cam 0.12 V / sensor gain).
--seed 1,2,3,4,5 runs each seed (output in DIR/seed-N) and prints, after the per-seed tables,
the mean of the per-seed figures and the drift's mean and SD across the seeds: the stated
tolerance of the drift case.
--set KEY=VALUE replaces `KEY: ...` in the estimators.touchpoint section (the first line whose
key is KEY below `touchpoint:`), e.g. --set motor_voltage_max_v=12; write SECTION.KEY
(e.g. direct.min_vehicle_speed_mps=0) for a key that occurs in several subsections.
--scenario-dir DIR takes wear-50.yaml and cam-drift-long.yaml from DIR (tools/report --quick
gives it shortened copies).
Defaults: tcsim at build/tools/tcsim/tcsim, tcestd at build/daemon/tcestd, the example
configuration, output in /tmp/touchpoint-report.
"""
import csv
import functools
import math
import os
import subprocess
import sys

import yaml

from . import yaml_keys
from .common import EXAMPLE, SCENARIOS, binary

TOUCHPOINT = ("estimators", "touchpoint")


def args():
    a = {"tcsim": binary("tcsim"), "tcestd": binary("tcestd"), "config": EXAMPLE,
         "sim-config": None, "out": "/tmp/touchpoint-report", "seed": "1", "set": [],
         "scenario-dir": SCENARIOS}
    argv = sys.argv[1:]
    i = 0
    while i < len(argv):
        k = argv[i].lstrip("-")
        if k in ("h", "help"):
            print(__doc__)
            sys.exit(0)
        if k not in a or i + 1 >= len(argv):
            sys.exit("touchpoint-report: bad option %s (see --help)" % argv[i])
        if k == "set":
            a["set"].append(argv[i + 1])
        else:
            a[k] = argv[i + 1]
        i += 2
    a["sim-config"] = a["sim-config"] or a["config"]
    return a


def variant(text, scheme, sets):
    """The configuration with estimators.touchpoint.scheme and each KEY=VALUE below
    estimators.touchpoint replaced."""
    todo = dict(s.split("=", 1) for s in sets)
    todo["scheme"] = scheme
    try:
        changes = [(yaml_keys.find(text, key, scope=TOUCHPOINT).path, value) for key, value in todo.items()]
    except LookupError as e:
        sys.exit(f"touchpoint-report: {e}")
    return yaml_keys.set_values(text, changes)


@functools.lru_cache(maxsize=8)
def actuator(text):
    """The configuration's actuator section."""
    return yaml.safe_load(text)["actuator"]


def num(text, key):
    """A number of the configuration's actuator section."""
    return float(actuator(text)[key])


def cam(text):
    """(g, g') of the configured cam: the cubic actuator.cam_poly_m (3.3) if given, else the
    affine (2.6)."""
    poly = actuator(text).get("cam_poly_m")
    if poly:
        h = [float(x) for x in poly]
    else:
        h = [num(text, "cam_intercept_m"), num(text, "cam_slope_m_per_rad"), 0.0, 0.0]
    return (lambda t: h[0] + t * (h[1] + t * (h[2] + t * h[3])),
            lambda t: h[1] + t * (2 * h[2] + t * 3 * h[3]))


def ball(text, t):
    return num(text, "ball_ramp_gain") * cam(text)[0](t) + num(text, "ball_ramp_offset_m")


def angle_at_ball(text, x_m):
    """theta_2 where the configured cam puts the ball at x_m (Newton)."""
    g, dg = cam(text)
    t = 0.7
    for _ in range(30):
        t -= (ball(text, t) - x_m) / (num(text, "ball_ramp_gain") * dg(t))
    return t


def operating_angle(text):
    op = actuator(text).get("operating_cam_rad")
    return float(op) if op is not None else angle_at_ball(text, num(text, "nominal_touchpoint_m"))


def geometry(text):
    """(m/V) ball travel per cam-sensor volt at the operating angle: k_br g'(theta_op) / gain."""
    return (num(text, "ball_ramp_gain") * cam(text)[1](operating_angle(text))
            / num(text, "cam_sensor_gain_v_per_rad"))


def stats_volts(rows, text):
    """Mean and SD of the error in % of the mean true touchpoint in cam-sensor volts (Table
    2.2 reports volts), both converted by the configuration's cam and sensor calibration."""
    ok = [(r[0], r[1]) for r in rows if math.isfinite(r[0])]
    if len(ok) < 2:
        return None
    off = num(text, "cam_sensor_offset_v")
    gain = num(text, "cam_sensor_gain_v_per_rad")
    volts = lambda x_mm: off + gain * angle_at_ball(text, x_mm * 1e-3)
    err_v = [volts(e) - volts(t) for e, t in ok]
    mean_t_v = volts(sum(t for _, t in ok) / len(ok))
    m = sum(err_v) / len(err_v)
    sd = math.sqrt(sum((x - m) ** 2 for x in err_v) / (len(err_v) - 1))
    return 100 * m / mean_t_v, 100 * sd / mean_t_v


def load(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


TP_PRIOR = 32  # tp_flags: x_ct is the prior, not yet an estimate (docs/outputs.md)


def estimate_mm(row):
    """x_ct of an estimates row in mm; NaN where it is only the prior (nothing estimated)."""
    flags = int(float(row.get("tp_flags") or 0))
    return float("nan") if flags & TP_PRIOR else float(row["x_ct_mm"])


def per_engagement(est, truth):
    """(estimate, truth x_ct, truth x_ct_lin) in mm at the end of each engagement: the last
    tick before the engagement counter moves on (the estimate then holds what it learned)."""
    by_t = {r["t_s"]: r for r in est}
    out = []
    prev = None
    for r in truth:
        n = int(r["engagements"])
        if prev is not None and n != int(prev["engagements"]) and int(prev["engagements"]) > 0:
            e = by_t.get(prev["t_s"])
            if e:
                out.append((estimate_mm(e), float(prev["x_ct_mm"]), float(prev["x_ct_lin_mm"])))
        prev = r
    if prev is not None:
        e = by_t.get(prev["t_s"])
        if e:
            out.append((estimate_mm(e), float(prev["x_ct_mm"]), float(prev["x_ct_lin_mm"])))
    return out


DRIFT_SCENARIO = "cam-drift-long"
SCENARIO_DIR = [SCENARIOS]


def drift_start_s():
    text = open(os.path.join(SCENARIO_DIR[0], DRIFT_SCENARIO + ".yaml")).read()
    return float(yaml.safe_load(text)["sensors"]["cam_drift_start_s"])


def drift_shift(est, truth):
    """Estimate at the end minus the estimate held when the drift starts, minus the true
    touchpoint's own change over the same time (mm); None without a valid estimate then."""
    t0 = float(truth[0]["t_s"])
    by_t = {r["t_s"]: r for r in est}
    start = next((r for r in truth if float(r["t_s"]) >= t0 + drift_start_s()), None)
    end = next((r for r in reversed(truth) if r["t_s"] in by_t), None)
    if end is None or start is None or start["t_s"] not in by_t or end["t_s"] not in by_t:
        return None
    e0, e1 = estimate_mm(by_t[start["t_s"]]), estimate_mm(by_t[end["t_s"]])
    if not (math.isfinite(e0) and math.isfinite(e1)):
        return None
    return (e1 - e0) - (float(end["x_ct_mm"]) - float(start["x_ct_mm"]))


def stats(rows, idx):
    ok = [(e, t[idx]) for e, *t in [(r[0], r[1], r[2]) for r in rows] if math.isfinite(e)]
    if len(ok) < 2:
        return None
    err = [e - t for e, t in ok]
    mean_t = sum(t for _, t in ok) / len(ok)
    m = sum(err) / len(err)
    sd = math.sqrt(sum((x - m) ** 2 for x in err) / (len(err) - 1))
    return 100 * m / mean_t, 100 * sd / mean_t, len(ok)


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("touchpoint-report: %s failed:\n%s" % (" ".join(cmd), r.stderr))


def main():
    a = args()
    for tool in ("tcsim", "tcestd"):
        if not os.access(a[tool], os.X_OK):
            sys.exit("touchpoint-report: no %s at %s (build it, or pass --%s PATH)" % (tool, a[tool], tool))
    seeds = [x for x in a["seed"].split(",") if x]
    if len(seeds) == 1:
        report(a)
        return
    summary = {}
    base = a["out"]
    for sd in seeds:
        a["seed"], a["out"] = sd, os.path.join(base, "seed-" + sd)
        for scheme, row in report(a).items():
            summary.setdefault(scheme, []).append(row)
        print()
    # Across the seeds: mean of the per-seed figures, and the drift's mean and SD (the stated
    # tolerance of the drift case).
    msd = lambda v: (sum(v) / len(v), math.sqrt(sum((x - sum(v) / len(v)) ** 2 for x in v) / (len(v) - 1))
                     if len(v) > 1 else 0.0)
    print("over seeds %s:" % ",".join(seeds))
    for scheme, rows in summary.items():
        st = [r["stats"] for r in rows if r["stats"]]
        dr = [r["drift"] for r in rows if r["drift"] is not None]
        line = "%-13s" % scheme
        if st:
            line += " mean%% %.2f (lin %.2f), SD%% %.2f;" % (
                sum(x[0] for x in st) / len(st), sum(x[0] for x in (r["lin"] for r in rows if r["lin"])) / len(st),
                sum(x[1] for x in st) / len(st))
        if dr:
            m, sdv = msd(dr)
            exp = rows[0]["expected"]
            line += " drift %.3f +- %.3f mm over %d seeds (%+.0f %% +- %.0f %% of %.3f mm)" % (
                m, sdv, len(dr), 100 * (m / exp - 1), 100 * sdv / exp, exp)
        else:
            line += " drift: no estimate"
        print(line)


def report(a):
    os.makedirs(a["out"], exist_ok=True)
    SCENARIO_DIR[0] = a["scenario-dir"]
    text = open(a["config"]).read()
    out = {}
    drives = {}
    for scen in ("wear-50", DRIFT_SCENARIO):
        log = os.path.join(a["out"], scen + ".log")
        truth = os.path.join(a["out"], scen + "-truth.csv")
        # By path, so a tcsim built elsewhere runs this tree's scenarios.
        path = os.path.join(a["scenario-dir"], scen + ".yaml")
        run([a["tcsim"], "--scenario", path, "--config", a["sim-config"], "--out", log,
             "--truth", truth, "--seed", a["seed"]])
        drives[scen] = (log, truth)
    shift_mm = 0.12 * geometry(text) * 1e3
    print("touchpoint-report: tcsim seed %s; overrides: %s" % (a["seed"], ", ".join(a["set"]) or "none"))
    print("%-13s %8s %8s %8s %8s %8s %8s %6s  %s" % ("scheme", "mean%", "SD%", "mean%lin", "SD%lin",
                                                   "mean%V", "SD%V", "n",
                                            "cam drift: shift - true shift (expected %.3f mm)" % shift_mm))
    for scheme in ("adaptive", "backstepping", "direct"):
        cfg = os.path.join(a["out"], "config-%s.yaml" % scheme)
        # Next to the example so its DBC path resolves.
        cfg = os.path.join(os.path.dirname(os.path.abspath(a["config"])), ".touchpoint-report-%s-%d-%s.yaml"
                           % (os.path.splitext(os.path.basename(a["config"]))[0], os.getpid(), scheme))
        with open(cfg, "w") as f:
            f.write(variant(text, scheme, a["set"]))
        res = {}
        try:
            for scen, (log, truth) in drives.items():
                csv_out = os.path.join(a["out"], "%s-%s.csv" % (scen, scheme))
                run([a["tcestd"], "replay", log, "-c", cfg, "--quiet", "--csv", csv_out])
                est_rows, truth_rows = load(csv_out), load(truth)
                res[scen] = per_engagement(est_rows, truth_rows)
                if scen == DRIFT_SCENARIO:
                    res["drift"] = drift_shift(est_rows, truth_rows)
        finally:
            os.remove(cfg)
        s = stats(res["wear-50"], 0)
        sl = stats(res["wear-50"], 1)
        if res["drift"] is not None:
            de = res["drift"]
            drift = "%.3f mm (%+.0f %% of expected)" % (de, 100 * (de / shift_mm - 1))
        else:
            drift = "no valid estimate before the drift starts"
        fmt = lambda v: ("%8.2f %8.2f" % (v[0], v[1])) if v else "%8s %8s" % ("-", "-")
        sv = stats_volts(res["wear-50"], text)
        print("%-13s %s %s %s %6s  %s" % (scheme, fmt(s), fmt(sl), fmt(sv), s[2] if s else 0, drift))
        out[scheme] = {"stats": s, "lin": sl, "drift": res["drift"], "expected": shift_mm}
    print("engagements in wear-50: %d" % len(res["wear-50"]))
    return out
