#!/usr/bin/python3
"""tools/touchpoint-passages on a hand-made truth: a ball that creeps back at 0.5 mm/s for 1 s
beyond the touchpoint, then releases through it at 5 mm/s and comes back at 2 mm/s, gives one
release and one apply at those speeds, the ticks within 0.1 mm of x_ct that the positions
imply, the creep's ticks as the slow loaded ones, and a row that does not parse is named by
file and line.
usage: touchpoint_passages.py SOURCE_DIR"""
import csv
import os
import re
import subprocess
import sys
import tempfile

COLS = ["t_s", "x_b_mm", "x_ct_mm", "motor_v", "slip_rpm", "f_n_n"]


def profile():
    """(x_b, slip) per 10 ms tick; x_ct is 1.013 mm (no tick lands on it)."""
    xs = []
    x = 1.6
    for _ in range(100):          # creep back at 0.5 mm/s, slipping at 20 rpm
        xs.append((x, 20.0))
        x -= 0.005
    for _ in range(40):           # release at 5 mm/s to 0.8 mm
        xs.append((x, 0.0))
        x = max(0.8, x - 0.05)
    for _ in range(60):           # apply at 2 mm/s
        xs.append((x, 0.0))
        x = min(1.3, x + 0.02)
    return xs


def main():
    src = sys.argv[1]
    tool = os.path.join(src, "tools", "touchpoint-passages")
    with tempfile.TemporaryDirectory() as d:
        truth = os.path.join(d, "t.csv")
        with open(truth, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(COLS)
            for i, (x, slip) in enumerate(profile()):
                fn = max(0.0, (x - 1.013) * 2e4)
                w.writerow([f"{1765000000 + i / 100:.6f}", f"{x:.5f}", "1.01300", "-3.0",
                            f"{slip:.1f}", f"{fn:.1f}"])
        out = subprocess.run([tool, truth], capture_output=True, text=True, check=True).stdout
        print(out)
        rel = re.search(r"release +ball +(\S+) mm/s .* (\d+) ticks within 0.1 mm", out)
        app = re.search(r"apply +ball +(\S+) mm/s .* (\d+) ticks within 0.1 mm", out)
        assert rel and app, "one release and one apply expected"
        assert abs(float(rel.group(1)) + 5.0) < 1e-6, rel.group(1)
        assert abs(float(app.group(1)) - 2.0) < 1e-6, app.group(1)
        # Within 0.1 mm of 1.013: the creep's last 1.110, 1.105, then 1.10, 1.05, 1.00, 0.95 on
        # the way down (6 ticks); 0.92, 0.94, ..., 1.10 on the way up (10 ticks).
        assert int(rel.group(2)) == 6, rel.group(2)
        assert int(app.group(2)) == 10, app.group(2)
        slow = re.search(r"0\.02-1 mm/s: (\d+), (\d+) of them with \|slip\| above 5 rpm", out)
        # The creep's ticks 1..99 move back at 0.5 mm/s with F_N > 0 (tick 0 has no
        # predecessor; tick 100's centred difference spans the release, 2.75 mm/s).
        assert slow and int(slow.group(1)) == 99 and int(slow.group(2)) == 99, out
        with open(truth, "a") as f:
            f.write("1765000002.000000,1.0,x,0,0,0\n")
        bad = subprocess.run([tool, truth], capture_output=True, text=True)
        assert bad.returncode != 0 and "t.csv:202: expected numbers" in bad.stderr, bad.stderr
    print("touchpoint_passages: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
