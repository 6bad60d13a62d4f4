#!/usr/bin/python3
"""Figures of the touchpoint prior and the following open threshold, from one drive.

usage: prior_metrics.py ESTIMATES.csv TRUTH.csv

ESTIMATES.csv is `tcestd replay --csv`, TRUTH.csv is `tcsim --truth`; rows are joined on t_s
(both print integer nanoseconds, so equal instants print equal). Prints one `key value` line
per figure:
  first_valid_bits, first_tp_flags    the first estimate row's valid_bits and tp_flags
  first_slip_t_s                      the first tick the truth slips with F_N above 300 N
  first_slip_f_n_valid                1 when F_N is valid at that tick
  first_slip_mu_valid                 1 when a fresh mu_c comes while the truth slips in the
                                      first engagement (up to the truth's next open tick)
  slip_ticks, mu_valid_ticks          truth slip ticks with F_N > 300 N, and of them those with
                                      a fresh mu_c (mu_flags 1)
  mu_mae                              mean |mu_c - truth mu_c| over those (nan when none)
  prior_ticks_learned                 ticks where the table learned (table_flags 1) while the
                                      touchpoint was the prior (tp_flags 32)
  open_misclassified                  ticks where exactly one of the estimate and the truth
                                      says open (clutch_state 1), among those the estimate
                                      classifies (clutch_state not 0)
  open_missed, open_false             of them: truth open and estimate not / the reverse
"""
import csv
import math
import sys

PRIOR = 32  # touchpoint_health::kPrior
VALID_NORMAL_FORCE = 1 << 8
FRESH = 1  # mu_direct_health::kFresh
LEARNED = 1  # adaptive_table_health::kUpdated
MIN_F_N = 300.0  # estimators.friction.min_normal_force_n of the example


def num(s):
    try:
        v = float(s)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    with open(argv[1], newline="") as f:
        est = list(csv.DictReader(f))
    with open(argv[2], newline="") as f:
        truth = {row["t_s"]: row for row in csv.DictReader(f)}
    if not est:
        print("no estimate rows")
        return 1
    out = {"first_valid_bits": int(est[0]["valid_bits"]), "first_tp_flags": int(est[0]["tp_flags"])}
    slip_ticks = mu_ticks = prior_learned = 0
    mu_err = []
    missed = false_open = 0
    first_slip = None  # t_s of the first tick of the first true slip phase
    first_slip_f_n = 0
    first_slip_mu = 0
    in_first = None  # None: not reached, True: inside the first phase, False: past it
    for e in est:
        tp_flags = int(e["tp_flags"])
        if int(e["table_flags"]) & LEARNED and tp_flags & PRIOR:
            prior_learned += 1
        tr = truth.get(e["t_s"])
        if tr is None:
            continue
        c_est, c_true = int(e["clutch_state"]), int(tr["clutch_state"])
        if c_est != 0:
            if c_true == 1 and c_est != 1:
                missed += 1
            elif c_true != 1 and c_est == 1:
                false_open += 1
        slipping = c_true == 3 and (num(tr["f_n_n"]) or 0.0) > MIN_F_N
        if in_first is None and slipping:
            in_first = True
            first_slip = e["t_s"]
            first_slip_f_n = 1 if int(e["valid_bits"]) & VALID_NORMAL_FORCE else 0
        elif in_first and c_true == 1:
            in_first = False
        if not slipping:
            continue
        slip_ticks += 1
        fresh = int(e["mu_flags"]) & FRESH
        mu_est, mu_true = num(e["mu_c"]), num(tr["mu_c"])
        if fresh and mu_est is not None and mu_true is not None:
            mu_ticks += 1
            mu_err.append(abs(mu_est - mu_true))
            if in_first:
                first_slip_mu = 1
    out["first_slip_t_s"] = first_slip if first_slip is not None else "nan"
    out["first_slip_f_n_valid"] = first_slip_f_n
    out["first_slip_mu_valid"] = first_slip_mu
    out["slip_ticks"] = slip_ticks
    out["mu_valid_ticks"] = mu_ticks
    out["mu_mae"] = f"{sum(mu_err) / len(mu_err):.5f}" if mu_err else "nan"
    out["prior_ticks_learned"] = prior_learned
    out["open_misclassified"] = missed + false_open
    out["open_missed"] = missed
    out["open_false"] = false_open
    for k, v in out.items():
        print(k, v)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
