#!/usr/bin/python3
"""tools/tcestd_tools/scoring.py's gear-change window at a realistic epoch (1.7e9 s): every
tick from 0.1 s before to 0.5 s after a change is in it, edges included, where floats of the
times drop an edge; gears that are not numbers (empty, "N", "R") neither crash it nor count as
changes, and "2" and "2.0" are one gear.
usage: shift_window.py SOURCE_DIR"""
import os
import sys

sys.path.insert(0, os.path.join(sys.argv[1], "tools"))
from tcestd_tools.scoring import shift_times, time_ns  # noqa: E402


def rows_at(base_ns, dt_ns, gears):
    out = []
    for i, g in enumerate(gears):
        t = base_ns + i * dt_ns
        out.append({"t_s": f"{t // 10**9}.{t % 10**9:09d}"[:-3], "gear": g})
    return out


def main():
    # 100 Hz from 1765000846.885253 s, the change at tick 60: ticks 50..110 are in the window
    # (61); as floats the 0.1 s edge falls outside.
    base, dt = 1765000846885253000, 10_000_000
    rows = rows_at(base, dt, [1] * 60 + [2] * 60)
    assert time_ns(rows[60]["t_s"]) == base + 60 * dt
    got = shift_times(rows)
    want = {rows[i]["t_s"] for i in range(50, 111)}
    assert got == want, (sorted(got - want), sorted(want - got))
    # Not numbers: no crash, no change of their own. 1, N, 2: one change, at the 2.
    gears = ["1"] * 40 + ["N"] * 20 + ["2"] * 60
    got = shift_times(rows_at(base, dt, gears))
    assert got == {rows[i]["t_s"] for i in range(50, 111)}, sorted(got)
    # 1, "", R, 1: none; "2" and "2.0" are one gear.
    assert shift_times(rows_at(base, dt, ["1"] * 40 + [""] * 10 + ["R"] * 10 + ["1"] * 60)) == set()
    assert shift_times(rows_at(base, dt, ["2"] * 60 + ["2.0"] * 60)) == set()
    assert shift_times(rows_at(base, dt, [None] * 10 + ["nan"] * 10 + ["3"] * 10)) == set()
    print("shift window: 61 ticks at 1.7e9 s, non-numeric gears pass over")


if __name__ == "__main__":
    main()
