"""Plot the Ford Fusion's own wheel torque against tcestd's tire-force wheel torque.

usage: tools/plot-ford-torque LOG ESTIMATES.csv OUT.png [I_FD]

LOG is the car's candump log; ESTIMATES.csv comes from
`tcestd replay LOG -c config/vehicles/ford_fusion_2017.yaml --csv ESTIMATES.csv`.
The reference, PrplWhlTot2_Tq_Actl (message 0x167, 15|16@0+ (4,-131072) N*m), is decoded here
by hand so the plot does not depend on tcestd's own DBC reader. Needs python3-matplotlib.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv=None):
    argv = sys.argv if argv is None else argv
    if len(argv) < 4:
        sys.stderr.write(__doc__)
        return 2
    log, est_csv, out = argv[1], argv[2], argv[3]
    ifd = float(argv[4]) if len(argv) > 4 else 3.07
    ref_t, ref_v = [], []
    with open(log) as f:
        for line in f:
            parts = line.split()
            if len(parts) < 3 or not parts[2].startswith("167#"):
                continue
            d = bytes.fromhex(parts[2][4:])
            ref_t.append(float(parts[0][1:-1]))
            ref_v.append(((d[1] << 8) | d[2]) * 4 - 131072)
    est_t, est_v, state = [], [], []
    with open(est_csv, newline="") as f:
        for row in csv.DictReader(f):
            est_t.append(float(row["t_s"]))
            tf = float(row["t_f_nm"])
            est_v.append(ifd * tf)
    t0 = ref_t[0]
    fig, ax = plt.subplots(figsize=(9, 4.2), dpi=110)
    ax.plot([t - t0 for t in ref_t], ref_v, lw=1.2, label="car's own PrplWhlTot2_Tq_Actl")
    ax.plot([t - t0 for t in est_t], est_v, lw=1.0, label="tcestd CTM-2: i_fd T_f (calibrated)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("wheel torque (N*m)")
    ax.set_title("Ford Fusion 2017, 30 -> 80 km/h with ACC: front-axle wheel torque")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(out)
    print(f"wrote {out}: {len(ref_v)} reference frames, {len(est_v)} ticks")
    return 0
