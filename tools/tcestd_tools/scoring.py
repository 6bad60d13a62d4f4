"""The torque score of the dissertation, shared by the tools that score T_f against the truth:
AMSE (5.32), the RMS error in N*m, and RMSE % (4.30)/(5.33) of the relative error, over the
accelerating ticks with the clutch engaged."""
import decimal
import math

from .common import num

REL_MIN_NM = 20.0  # ticks whose true torque is below this are left out of the relative error
# A gear change's window (s before, s after the truth's gear changes): the torque phase before
# it, the inertia phase (0.25-0.40 s on the family, docs/tcsim.md) and the driveline's ring-out
# after. Torque in it is scored apart ("shift"), not as overtaken or slipping.
SHIFT_BEFORE_S = 0.1
SHIFT_AFTER_S = 0.5


def scored_tick(truth_row):
    """A tick the torque is scored on: the clutch engaged (state 2 overtaken or 3 slip), the
    true acceleration above 0.2 m/s^2 and the true speed at least 1 m/s."""
    a, v = num(truth_row["a_mps2"]), num(truth_row["v_mps"])
    return int(truth_row["clutch_state"]) in (2, 3) and a is not None and a > 0.2 and (v or 0.0) >= 1.0


def time_ns(t_s):
    """A CSV's t_s text (seconds, as the truth and the estimates write them) as integer ns,
    exactly: a float of 1.7e9 s keeps only about 0.2 us, so window edges compared as floats
    fall either side of a tick at them."""
    return int(decimal.Decimal(t_s.strip()) * 1_000_000_000)


def gear_number(value):
    """The truth's gear as a number, or None where it is not one (empty, "N", "R", "nan"):
    such a row carries no gear, and neither starts nor ends a gear change."""
    try:
        g = float(value)
    except (TypeError, ValueError):
        return None
    return g if math.isfinite(g) else None


def shift_times(truth_rows):
    """The t_s keys of the truth rows (in time order) inside a gear change's window, from
    SHIFT_BEFORE_S before to SHIFT_AFTER_S after it, edges included, compared in integer ns.
    A gear change is a row whose gear differs from the last numbered gear before it; rows
    without a numbered gear (gear_number) are passed over: 1, N, 2 is one change, at the 2,
    and 1, N, 1 none."""
    rows = list(truth_rows)
    before_ns, after_ns = round(SHIFT_BEFORE_S * 1e9), round(SHIFT_AFTER_S * 1e9)
    changes, last = [], None
    for r in rows:
        g = gear_number(r.get("gear"))
        if g is None:
            continue
        if last is not None and g != last:
            changes.append(time_ns(r["t_s"]))
        last = g
    out, i = set(), 0
    for r in rows:
        t = time_ns(r["t_s"])
        while i < len(changes) and changes[i] + after_ns < t:
            i += 1
        if i < len(changes) and changes[i] - before_ns <= t:
            out.add(r["t_s"])
    return out


class TorqueErrors:
    """The errors of one torque estimate against the truth, accumulated tick by tick."""

    def __init__(self):
        self.abs2 = self.rel2 = 0.0
        self.n = self.nrel = self.missing = 0
        self.z1 = self.nz = 0  # errors within the published sigma, ticks with a sigma

    def add(self, t_est, t_true, sd=None):
        """One tick: the estimate (None where it is not valid), the truth and the estimate's
        published sigma (None where it has none)."""
        if t_est is None:
            self.missing += 1
            return
        self.abs2 += (t_est - t_true) ** 2
        self.n += 1
        if abs(t_true) >= REL_MIN_NM:
            self.rel2 += ((t_est - t_true) / t_true) ** 2
            self.nrel += 1
        if sd is not None and sd > 0:
            self.nz += 1
            self.z1 += abs(t_est - t_true) <= sd

    def amse(self):
        return math.sqrt(self.abs2 / self.n) if self.n else float("nan")

    def rmse_pct(self):
        return 100.0 * math.sqrt(self.rel2 / self.nrel) if self.nrel else float("nan")

    def within_sd(self):
        return self.z1 / self.nz if self.nz else None


def err_stats(pairs):
    """AMSE (N*m), RMSE % and the count over (estimate, truth) pairs."""
    acc = TorqueErrors()
    for e, t in pairs:
        acc.add(e, t)
    return acc.amse(), acc.rmse_pct(), acc.n
