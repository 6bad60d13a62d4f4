"""How a drive's ball passes its touchpoint: the ticks an actuator estimator has to see it.

usage: tools/touchpoint-passages [--band MM] [--slow MM_PER_S] TRUTH.csv [TRUTH.csv ...]

Reads tcsim truth CSVs (t_s, x_b_mm, x_ct_mm, motor_v, slip_rpm, f_n_n) and finds every
passage of the true ball through the true touchpoint x_ct (the tick where x_b - x_ct changes
sign). For each it prints the direction (apply or release), the ball's speed at the passage
(centred difference over one tick either side), the motor voltage, the |slip| there, and the
number of ticks the ball spends within --band (default 0.1 mm) of x_ct around the passage.
Per file it prints the medians and how many passages are at most --slow (default 1 mm/s, the
example configuration's ball-velocity band of Table 2.1's trigger) fast, and the ticks the
trigger's quasi-static model is made for: the ball beyond the touchpoint (F_N > 0) moving back
at 0.02 mm/s (the release_slip trigger's least speed) to --slow, with |slip| above 5 rpm (the release slip) and without that condition.

Why (docs/touchpoint.md "Fast releases: the ticks at the touchpoint"): the adaptive and the
backstepping schemes extrapolate the loaded spring (2.11) from slow back-driven ticks beyond
the touchpoint and need no tick at it; a detector of the touchpoint itself (the kink of the
load where F_N starts) needs the ticks near it, and a passage at 5 mm/s gives about 4 ticks
within 0.1 mm at 100 Hz, one tick being 50 um of travel.
"""
import csv
import statistics
import sys

from .scoring import time_ns

COLS = ("t_s", "x_b_mm", "x_ct_mm", "motor_v", "slip_rpm", "f_n_n")


def read(path):
    """Rows of the columns above, t_s as integer ns (scoring.time_ns), the rest as floats; a
    row that does not parse names file:line."""
    rows = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in COLS if c not in (reader.fieldnames or [])]
        if missing:
            raise SystemExit(f"{path}:1: expected the truth columns {', '.join(missing)}")
        for line, r in enumerate(reader, start=2):
            try:
                rows.append((time_ns(r[COLS[0]]),) + tuple(float(r[c]) for c in COLS[1:]))
            except (TypeError, ValueError, ArithmeticError):
                raise SystemExit(f"{path}:{line}: expected numbers in {', '.join(COLS)}")
    return rows


def passages(rows, band_mm):
    """One dict per change of the sign of x_b - x_ct (a tick exactly at x_ct keeps the side it
    came from): the passage's tick is the first on the new side."""
    out = []
    side = 0
    for k in range(len(rows) - 1):
        e = rows[k][1] - rows[k][2]
        new = (e > 0.0) - (e < 0.0)
        if new == 0 or new == side or side == 0 or k == 0:
            side = new or side
            continue
        side = new
        dt = (rows[k + 1][0] - rows[k - 1][0]) * 1e-9
        speed = (rows[k + 1][1] - rows[k - 1][1]) / dt if dt > 0 else float("nan")
        near, j = 0, k - 1
        while j >= 0 and abs(rows[j][1] - rows[j][2]) <= band_mm:
            near, j = near + 1, j - 1
        j = k
        while j < len(rows) and abs(rows[j][1] - rows[j][2]) <= band_mm:
            near, j = near + 1, j + 1
        out.append({"t": rows[k][0], "dir": "apply" if new > 0 else "release", "speed": speed,
                    "u": rows[k][3], "slip": abs(rows[k][4]), "near": near})
    return out


def slow_loaded_ticks(rows, slow):
    """(ticks beyond the touchpoint moving back at 0.02 (the release_slip trigger's least speed)
    to `slow` mm/s, those of them with |slip| > 5 rpm)."""
    n = n_slip = 0
    for k in range(1, len(rows) - 1):
        dt = (rows[k + 1][0] - rows[k - 1][0]) * 1e-9
        if dt <= 0 or rows[k][5] <= 0.0:
            continue
        v = (rows[k + 1][1] - rows[k - 1][1]) / dt
        if -slow <= v <= -0.02:
            n += 1
            n_slip += abs(rows[k][4]) > 5.0
    return n, n_slip


def main(argv=None):
    args = list(sys.argv[1:] if argv is None else argv)
    band, slow = 0.1, 1.0
    files = []
    while args:
        a = args.pop(0)
        if a in ("--band", "--slow") and args:
            v = float(args.pop(0))
            band, slow = (v, slow) if a == "--band" else (band, v)
        elif a.startswith("-"):
            raise SystemExit(__doc__)
        else:
            files.append(a)
    if not files:
        raise SystemExit(__doc__)
    for path in files:
        rows = read(path)
        ps = passages(rows, band)
        print(f"{path}: {len(ps)} passages through the true touchpoint (t from the first row)")
        for p in ps:
            print(f"  t {(p['t'] - rows[0][0]) * 1e-9:7.2f} s  {p['dir']:7s}  ball {p['speed']:+7.2f} mm/s  "
                  f"motor {p['u']:+6.2f} V  |slip| {p['slip']:7.1f} rpm  "
                  f"{p['near']} ticks within {band:g} mm")
        for d in ("apply", "release"):
            sel = [p for p in ps if p["dir"] == d]
            if not sel:
                continue
            speeds = [abs(p["speed"]) for p in sel]
            print(f"  {d}: {len(sel)}, median |speed| {statistics.median(speeds):.2f} mm/s, "
                  f"median {statistics.median(p['near'] for p in sel):g} ticks within {band:g} mm, "
                  f"{sum(s <= slow for s in speeds)} at most {slow:g} mm/s, "
                  f"{sum(p['slip'] > 5.0 for p in sel)} with |slip| above 5 rpm")
        n, n_slip = slow_loaded_ticks(rows, slow)
        print(f"  ticks with F_N > 0 and the ball moving back at 0.02-{slow:g} mm/s: {n}, "
              f"{n_slip} of them with |slip| above 5 rpm")
    return 0
