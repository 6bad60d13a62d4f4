"""Compare a `tcestd replay --csv` file with a drive's ground-truth CSV.

usage: tools/compare-truth ESTIMATES.csv TRUTH.csv

Rows are joined on t_s (both are written from integer time, so equal instants print equal).
Torque is scored as the dissertation scores it, over the acceleration phases with the clutch
engaged: AMSE (5.32) in N*m and RMSE% (4.30) of the relative error; rows whose true torque is
below 20 N*m are left out of the relative error, which would otherwise divide by ~0. Ticks
within 0.1 s before to 0.5 s after a gear change of the truth are scored apart as "shift"
(the torque and inertia phases and the driveline's ring-out), not as overtaken or slipping.

The touchpoint is scored twice: over every tick with an estimate (not the prior, tp_flags 32),
and per engagement (tcsim's `engagements` counter): the estimate at the last tick of each
engagement against the physical touchpoint `x_ct_mm`, over the engagements from the second on
whose estimate has converged, with the share that has. Where the trigger updated the estimate
(tp_flags 1) each tick is put in one of the phases by the truth: open (the ball at or short
of the true touchpoint), hold (engaged, the true ball speed below 10 um/s either way), release
(engaged, the ball moving back), engaging (engaged, moving out); and the estimate's speed over
the last 0.1 s of each run of updates (docs/touchpoint.md "Where the trigger fires").
"""
import csv
import math
import sys

from .common import num
from .scoring import SHIFT_AFTER_S, SHIFT_BEFORE_S, TorqueErrors, scored_tick, shift_times


def load(path):
    with open(path, newline="") as f:
        return {row["t_s"]: row for row in csv.DictReader(f)}


STILL_MPS = 1.0e-5  # true ball speed below which an engaged tick counts as a hold
RUN_TAIL = 10       # ticks at the end of a run of updates over which the estimate's speed is taken


def trigger_phases(est, truth):
    """Counts of updating ticks per phase (open, hold, release, engaging), and the estimate's
    speed (um/s) over the last RUN_TAIL ticks of each run of updates that long."""
    rows = list(truth.values())
    phases = {"open": 0, "hold": 0, "release": 0, "engaging": 0}
    tails, run = [], []
    for i, tr in enumerate(rows):
        e = est.get(tr["t_s"])
        active = e is not None and int(num(e.get("tp_flags")) or 0) & 1
        if active:
            run.append(num(e.get("x_ct_mm")))
        elif run:
            if len(run) > RUN_TAIL and None not in run[-RUN_TAIL - 1:]:
                tails.append(1e3 * (run[-1] - run[-RUN_TAIL - 1]) / (RUN_TAIL * 0.01))
            run = []
        if not active or i == 0 or i + 1 == len(rows):
            continue
        xb, xct = num(tr.get("x_b_mm")), num(tr.get("x_ct_mm"))
        before, after = num(rows[i - 1].get("x_b_mm")), num(rows[i + 1].get("x_b_mm"))
        t0, t1 = num(rows[i - 1]["t_s"]), num(rows[i + 1]["t_s"])
        if None in (xb, xct, before, after, t0, t1) or t1 <= t0:
            continue
        v = 1e-3 * (after - before) / (t1 - t0)
        if xb <= xct:
            phases["open"] += 1
        elif abs(v) < STILL_MPS:
            phases["hold"] += 1
        else:
            phases["release" if v < 0 else "engaging"] += 1
    return phases, tails


def engagement_ends(est, truth):
    """(engagement number, estimate or None where it is the prior, true x_ct) in mm at the last
    tick of each engagement the truth counts."""
    out, prev = [], None
    for tr in list(truth.values()) + [None]:
        if prev is not None and int(prev["engagements"]) > 0 and (
                tr is None or int(tr["engagements"]) != int(prev["engagements"])):
            e = est.get(prev["t_s"])
            if e is not None:
                x = num(e.get("x_ct_mm"))
                if int(num(e.get("tp_flags")) or 0) & 32:
                    x = None
                out.append((int(prev["engagements"]), x, num(prev["x_ct_mm"])))
        prev = tr
    return out


def touchpoint_lines(est, truth):
    lines = []
    if "engagements" not in next(iter(truth.values()), {}):
        return lines
    ends = [r for r in engagement_ends(est, truth) if r[0] >= 2 and r[2] is not None]
    conv = [(x - t, t) for _, x, t in ends if x is not None]
    if ends:
        line = (f"  x_ct engaged : {len(conv)} of {len(ends)} engagements from the second on "
                f"converged ({100.0 * len(conv) / len(ends):.1f} %)")
        if len(conv) >= 2:
            err = [1e3 * d for d, _ in conv]
            mean_t = 1e3 * sum(t for _, t in conv) / len(conv)
            m = sum(err) / len(err)
            sd = math.sqrt(sum((x - m) ** 2 for x in err) / (len(err) - 1))
            line += (f"; error at their ends: mean {m:+.1f} um ({100.0 * m / mean_t:+.2f} %), "
                     f"SD {sd:.1f} um ({100.0 * sd / mean_t:.2f} %) of {mean_t / 1e3:.3f} mm")
        lines.append(line)
    phases, tails = trigger_phases(est, truth)
    n = sum(phases.values())
    if n:
        lines.append(f"  x_ct updates : {n} ticks: " + ", ".join(
            f"{k} {100.0 * v / n:.1f} %" for k, v in phases.items()))
    if tails:
        m = sum(tails) / len(tails)
        sd = math.sqrt(sum((x - m) ** 2 for x in tails) / (len(tails) - 1)) if len(tails) > 1 else 0.0
        mabs = sum(abs(x) for x in tails) / len(tails)
        lines.append(f"  x_ct run end : estimate moving {m:+.1f} +- {sd:.1f} um/s (mean |.| "
                     f"{mabs:.1f}) over the last {RUN_TAIL} ticks of {len(tails)} update runs")
    return lines


def main(argv=None):
    argv = sys.argv if argv is None else argv
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    est, truth = load(argv[1]), load(argv[2])
    phases = {"overtaken": 2, "slip": 3}
    acc = {name: TorqueErrors() for name in list(phases) + ["shift"]}
    shifting = shift_times(truth.values())
    v_err2, v_n, v_missing = 0.0, 0, 0
    rf_err = []
    xct_err, xct_true = [], []  # touchpoint where the estimate is valid (mm)
    mu_err = []  # the table's mu where the clutch truly slips with a load on it
    joined = 0
    for t, tr in truth.items():
        e = est.get(t)
        if e is None:
            continue
        joined += 1
        v_true, v_est = num(tr["v_mps"]), num(e["v_mps"])
        if v_true is not None and v_true > 1.0:
            if v_est is None:
                v_missing += 1
            else:
                v_err2 += (v_est - v_true) ** 2
                v_n += 1
        r_true, r_est = num(tr["r_ef_m"]), num(e["r_ef_m"])
        if r_true is not None and r_est is not None:
            rf_err.append(r_est - r_true)
        x_true, x_est = num(tr.get("x_ct_mm")), num(e.get("x_ct_mm"))
        if int(num(e.get("tp_flags")) or 0) & 32:
            x_est = None  # the prior (tp_flags 32, docs/outputs.md): nothing estimated yet
        if x_true is not None and x_est is not None:
            xct_err.append(x_est - x_true)
            xct_true.append(x_true)
        mu_true, mu_est = num(tr.get("mu_c")), num(e.get("mu_table"))
        if (mu_true is not None and mu_est is not None and int(tr["clutch_state"]) == 3
                and (num(tr.get("f_n_n")) or 0.0) > 300.0):
            mu_err.append((mu_est - mu_true) / mu_true)
        state = int(tr["clutch_state"])
        if scored_tick(tr):
            name = "shift" if t in shifting else "overtaken" if state == 2 else "slip"
            acc[name].add(num(e["t_f_nm"]), num(tr["t_f_nm"]))
    print(f"against the truth ({joined} ticks joined with {argv[2]}):")
    for name, s in acc.items():
        if s.n == 0:
            print(f"  T_f {name:9s}: no accelerating ticks")
            continue
        print(f"  T_f {name:9s}: AMSE {s.amse():7.2f} N*m, RMSE {s.rmse_pct():6.2f} % over {s.n} "
              f"accelerating ticks ({s.missing} without an estimate)"
              + (f", from {SHIFT_BEFORE_S} s before to {SHIFT_AFTER_S} s after a gear change"
                 if name == "shift" else ""))
    if v_n:
        print(f"  v            : RMSE {math.sqrt(v_err2 / v_n):.4f} m/s over {v_n} ticks above 1 m/s"
              f" ({v_missing} without an estimate)")
    if rf_err:
        worst = max(rf_err, key=abs)
        print(f"  r_ef         : mean error {1e3 * sum(rf_err) / len(rf_err):+.3f} mm, "
              f"worst {1e3 * worst:+.3f} mm")
    if xct_err:
        mean_true = sum(xct_true) / len(xct_true)
        mean = sum(xct_err) / len(xct_err)
        print(f"  x_ct         : mean error {1e3 * mean:+.1f} um ({100.0 * mean / mean_true:+.2f} % of "
              f"{mean_true:.3f} mm), RMS {1e3 * math.sqrt(sum(x * x for x in xct_err) / len(xct_err)):.1f} um"
              f" over {len(xct_err)} ticks with an estimate")
    else:
        print("  x_ct         : no estimate on this drive")
    for line in touchpoint_lines(est, truth):
        print(line)
    learned = any((int(num(e.get("table_flags")) or 0) & 1) for e in est.values())
    if mu_err and not learned:
        print("  mu table     : never updated on this drive (the prior), not scored")
    elif mu_err:
        print(f"  mu table     : mean error {100.0 * sum(mu_err) / len(mu_err):+.2f} %, RMS "
              f"{100.0 * math.sqrt(sum(x * x for x in mu_err) / len(mu_err)):.2f} % of the true mu over "
              f"{len(mu_err)} slipping ticks with F_N > 300 N")
    return 0
