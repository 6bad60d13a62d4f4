#!/usr/bin/python3
"""tools/compare-truth scores the torque of a gear change's window apart: a hand-made truth and
estimate where the estimate is off by 100 N*m only from 0.1 s before to 0.5 s after a gear
change give overtaken and slip errors of 0 and the shift error the window's, and the ticks
counted in each phase add up to the scored ticks; tools/torque-report's score and
tools/tune-ekf-noise's sigma check leave out the same window.
usage: shift_scoring.py SOURCE_DIR"""
import csv
import os
import re
import subprocess
import sys
import tempfile

TRUTH_COLS = ["t_s", "t_f_nm", "clutch_state", "a_mps2", "v_mps", "gear", "x_ct_mm", "mu_c",
              "f_n_n", "r_ef_m", "engagements"]
EST_COLS = ["t_s", "t_f_nm", "v_mps", "r_ef_m", "x_ct_mm", "tp_flags", "mu_table", "table_flags",
            "t_f_sd_nm"]


def main():
    src = sys.argv[1]
    with tempfile.TemporaryDirectory() as d:
        truth, est = os.path.join(d, "t.csv"), os.path.join(d, "e.csv")
        with open(truth, "w", newline="") as ft, open(est, "w", newline="") as fe:
            wt, we = csv.writer(ft), csv.writer(fe)
            wt.writerow(TRUTH_COLS)
            we.writerow(EST_COLS)
            for i in range(400):  # 4 s at 100 Hz, a gear change at 2.00 s
                t = f"{1765000000 + i / 100:.6f}"
                state = 2 if i < 300 else 3
                gear = 1 if i < 200 else 2
                true_t = 300.0
                in_window = 190 <= i <= 250
                wt.writerow([t, true_t, state, 1.0, 5.0, gear, "", "", "", 0.4, 1])
                we.writerow([t, true_t + (100.0 if in_window else 0.0), 5.0, 0.4, "", 0, "", 0, 50.0])
        out = subprocess.run(["/usr/bin/python3", os.path.join(src, "tools/compare-truth"), est,
                              truth], capture_output=True, text=True, check=True).stdout
        print(out)
        got = {m.group(1): (float(m.group(2)), int(m.group(3))) for m in re.finditer(
            r"T_f (\w+) *: AMSE +([0-9.]+) N\*m, RMSE +[0-9.]+ % over (\d+)", out)}
        assert got["overtaken"] == (0.0, 300 - 61), got
        assert got["slip"] == (0.0, 100), got
        assert got["shift"] == (100.0, 61), got
        assert "0.5 s after a gear change" in out
        sys.path.insert(0, os.path.join(src, "tools"))
        from tcestd_tools import torque_report, tune_ekf_noise
        res, _, _ = torque_report.score(est, truth)
        assert (res[2].amse(), res[2].n) == (0.0, 300 - 61), (res[2].amse(), res[2].n)
        assert (res[3].amse(), res[3].n) == (0.0, 100), (res[3].amse(), res[3].n)
        errs = tune_ekf_noise.sigma_errors(est, truth)
        assert len(errs) == 400 - 61 and all(e == 0.0 for e, _, _ in errs), len(errs)


if __name__ == "__main__":
    main()
