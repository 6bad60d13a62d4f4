"""tools/report's robustness table: each fault scenario scored inside its fault window, beside
the same drive without the fault."""
import math
import os
import re

import yaml

from . import yaml_keys
from .common import ROOT
from .common import SCENARIOS as SCEN
from .common import num as fnum
from .report_common import read_csv, run
from .scoring import scored_tick


# Fault bits of status_bits (docs/outputs.md). Re-initialisation (bit 10) is listed among the
# flags seen but not counted as flagged time: the EKF-UI re-initialises at every new window.
FAULT_MASK = (1 << 0) | (1 << 1) | (1 << 9) | (1 << 11) | (1 << 12)
STATUS_NAMES = {0: "wheel speed stale", 1: "accel stale", 9: "speed innovation rejected",
                10: "EKF re-initialised", 11: "numerical guard", 12: "non-finite input"}
TP_NAMES = {8: "x_ct at a bound", 16: "actuator inputs rejected"}


def robust_metrics(est_csv, truth_csv, in_window):
    """T_f error inside the fault window against outside (accelerating, engaged, v > 1 m/s as
    torque-report scores), and the time the outputs flagged a fault inside it."""
    est = {r["t_s"]: r for r in read_csv(est_csv)}
    truth = read_csv(truth_csv)
    t0 = float(truth[0]["t_s"])
    acc = {True: [0.0, 0, 0.0, 0], False: [0.0, 0, 0.0, 0]}  # sum e^2, n, max |e|, withheld
    flagged = run_len = longest = 0
    win_ticks = 0
    bits = set()
    tp_flag_ticks = 0
    xs = []
    for tr in truth:
        e = est.get(tr["t_s"])
        if e is None:
            continue
        t = float(tr["t_s"]) - t0
        w = bool(in_window(t, tr))
        st = int(e["status_bits"] or 0)
        stale = int(e["stale_inputs"] or 0)
        tpf = int(e.get("tp_flags") or 0)
        if w:
            win_ticks += 1
            f = (st & FAULT_MASK) or stale
            for b in STATUS_NAMES:
                if st & (1 << b):
                    bits.add(STATUS_NAMES[b])
            if stale:
                bits.add("stale inputs 0x%x" % stale)
            for b, n in TP_NAMES.items():
                if tpf & b:
                    bits.add(n)
                    tp_flag_ticks += 1
            if f:
                flagged += 1
                run_len += 1
                longest = max(longest, run_len)
            else:
                run_len = 0
        if scored_tick(tr):
            s = acc[w]
            te, tt = fnum(e["t_f_nm"]), fnum(tr["t_f_nm"])
            if te is None:
                s[3] += 1
            else:
                s[0] += (te - tt) ** 2
                s[1] += 1
                s[2] = max(s[2], abs(te - tt))
        xe, xt = fnum(e["x_ct_mm"]), fnum(tr["x_ct_mm"])
        if int(fnum(e.get("tp_flags")) or 0) & 32:
            xe = None  # the prior (tp_flags 32): nothing estimated yet
        if xe is not None:
            xs.append((t, xe, xt))
    rms = {k: (math.sqrt(s[0] / s[1]) if s[1] else None) for k, s in acc.items()}
    return {"win_s": win_ticks * 0.01, "rms_in": rms[True], "rms_out": rms[False],
            "max_in": acc[True][2] if acc[True][1] else None,
            "withheld_s": acc[True][3] * 0.01, "scored_in": acc[True][1],
            "flagged_s": flagged * 0.01, "longest_s": longest * 0.01, "bits": sorted(bits),
            "x_ct_end_err_mm": (xs[-1][1] - xs[-1][2]) if xs else None}


def drop_frames(src, dst, can_id, t_from, t_to):
    """Copy a candump log without the frames of one identifier between two offsets (s)."""
    n = 0
    ident = "%03X" % can_id
    with open(src) as f, open(dst, "w") as g:
        t0 = None
        for line in f:
            if line.startswith("("):
                t = float(line[1:line.index(")")])
                t0 = t if t0 is None else t0
                p = line.split()
                if p[2].split("#")[0].upper() == ident and t_from <= t - t0 < t_to:
                    n += 1
                    continue
            g.write(line)
    return n


def robustness(a, work, tools, pcfg):
    out = os.path.join(work, "robust")
    os.makedirs(out, exist_ok=True)
    rows = []

    def sim(name, seed=1):
        logp, truth = os.path.join(out, name + ".log"), os.path.join(out, name + "-truth.csv")
        path = name if os.path.isabs(name) else os.path.join(SCEN, name + ".yaml")
        base = os.path.splitext(os.path.basename(path))[0]
        logp, truth = os.path.join(out, base + ".log"), os.path.join(out, base + "-truth.csv")
        run([tools["tcsim"], "--scenario", path, "--seed", str(seed), "--config", pcfg, "--out", logp,
             "--truth", truth])
        return logp, truth

    def replay(logp, name):
        est = os.path.join(out, name + "-est.csv")
        run([tools["tcestd"], "replay", logp, "-c", pcfg, "--quiet", "--csv", est])
        return est

    # Each fault beside a reference: the same drive without the fault, scored over the same
    # window (None where there is no such drive: shifts are part of the drive).
    def variant(name, fn):
        text = fn(open(os.path.join(SCEN, name + ".yaml")).read())
        path = os.path.join(out, name + "-nofault.yaml")
        open(path, "w").write(text)
        return path

    # Pothole: the window is the second after each event.
    text = open(os.path.join(SCEN, "pothole.yaml")).read()
    events = [float(e["at_s"]) for e in yaml.safe_load(text)["events"]]
    win = lambda t, tr: any(e <= t < e + 1.0 for e in events)
    logp, truth = sim("pothole")
    m = robust_metrics(replay(logp, "pothole"), truth, win)
    logp, truth = sim(variant("pothole", lambda x: x[:x.index("events:")]))
    ref = robust_metrics(replay(logp, "pothole-nofault"), truth, win)
    rows.append(("pothole", "FL then RR wheel into a pothole at " + ", ".join("%g s" % e for e in events),
                 "1 s after each", m, ref))

    # Stale wheel speed: WHEEL_SPEEDS removed for 0.5 s in the first accelerating, engaged
    # stretch of launch-slip (tcsim has no sensor drop-out of its own).
    dbc = open(os.path.join(ROOT, "config/examples/example_4wd.dbc")).read()
    ws_id = int(re.search(r"^BO_ (\d+) WHEEL_SPEEDS:", dbc, re.M).group(1))
    logp, truth = sim("launch-slip")
    rows_t = read_csv(truth)
    t0 = float(rows_t[0]["t_s"])
    start = next((float(r["t_s"]) - t0 for r in rows_t if int(r["clutch_state"]) in (2, 3)
                  and (fnum(r["a_mps2"]) or 0) > 0.5 and (fnum(r["v_mps"]) or 0) > 3.0), 5.0)
    dropped = os.path.join(out, "stale-wheel.log")
    n = drop_frames(logp, dropped, ws_id, start, start + 0.5)
    win = lambda t, tr: start <= t < start + 1.5
    m = robust_metrics(replay(dropped, "stale-wheel"), truth, win)
    ref = robust_metrics(replay(logp, "launch-slip"), truth, win)
    rows.append(("stale wheel speed", "launch-slip with WHEEL_SPEEDS (0x%X) removed for 0.5 s at %.1f s (%d frames)"
                 % (ws_id, start, n), "the gap + 1 s", m, ref))

    if not a.quick:
        # Low mu: the ticks where a tire slips past 0.1; the reference is the dry road (mu 1)
        # over the same ticks.
        logp, truth = sim("low-mu")
        slipping = {round(float(r["t_s"]) - float(rt0), 2) for rt0 in [read_csv(truth)[0]["t_s"]]
                    for r in read_csv(truth)
                    if max(abs(fnum(r["kappa_front"]) or 0), abs(fnum(r["kappa_rear"]) or 0)) > 0.1}
        win = lambda t, tr: round(t, 2) in slipping
        m = robust_metrics(replay(logp, "low-mu"), truth, win)
        logp, truth = sim(variant("low-mu", lambda x: yaml_keys.set_value(x, ("road", "mu"), "1.0")))
        ref = robust_metrics(replay(logp, "low-mu-nofault"), truth, win)
        rows.append(("low-mu", "snow, μ 0.3: launches in 2WD and locked 4WD (reference: μ 1)",
                     "tire slip κ beyond ±0.1", m, ref))

        logp, truth = sim("shifts-under-load")
        rt = read_csv(truth)
        t0 = float(rt[0]["t_s"])
        shifts = [float(rt[i]["t_s"]) - t0 for i in range(1, len(rt)) if rt[i]["gear"] != rt[i - 1]["gear"]]
        m = robust_metrics(replay(logp, "shifts-under-load"), truth,
                           lambda t, tr: any(s <= t < s + 0.6 for s in shifts))
        rows.append(("shifts-under-load", "full-pedal launch, %d gear changes, locked" % len(shifts),
                     "0.6 s after each", m, None))

        text = open(os.path.join(SCEN, "cam-drift.yaml")).read()
        ds = float(yaml.safe_load(text)["sensors"]["cam_drift_start_s"])
        win = lambda t, tr: t >= ds
        logp, truth = sim("cam-drift")
        m = robust_metrics(replay(logp, "cam-drift"), truth, win)
        logp, truth = sim(variant("cam-drift", lambda x: yaml_keys.set_value(x, ("sensors", "cam_drift_v"), "0.0")))
        ref = robust_metrics(replay(logp, "cam-drift-nofault"), truth, win)
        rows.append(("cam-drift", "0.12 V cam-sensor drift ramped in from %g s" % ds, "from the drift on", m, ref))
    return rows
