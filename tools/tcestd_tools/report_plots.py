"""tools/report's plots in docs/img/: T_f against the truth, the touchpoint over engagements,
the mu table's nodes and final table, the error histograms."""
import math
import os

from . import friction_report, touchpoint_report
from .common import num as fnum
from .report_common import read_csv
from .scoring import scored_tick


def save(plt, fig, img, name):
    """Lay the figure out, write it as img/NAME and close it; its path."""
    fig.tight_layout()
    p = os.path.join(img, name)
    fig.savefig(p)
    plt.close(fig)
    return p


def plots(a, img, tq, tpr, fr, tools):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    made = []
    dpi = 100

    # 1. T_f estimated against true, clutch state shaded (Fig. 4.13 / 5.8).
    scen = "demo" if "demo" in tq["scenarios"] else tq["scenarios"][-1]
    truth = read_csv(os.path.join(tq["dir"], f"{scen}-1-truth.csv"))
    t0 = float(truth[0]["t_s"])
    tt = [float(r["t_s"]) - t0 for r in truth]
    fig, ax = plt.subplots(figsize=(10, 4.2), dpi=dpi)
    st = [int(r["clutch_state"]) for r in truth]
    for state, colour, label in [(2, "#cfe3f7", "locked (overtaken)"), (3, "#f9d9b5", "slip")]:
        ax.fill_between(tt, 0, 1, where=[s == state for s in st], transform=ax.get_xaxis_transform(),
                        color=colour, step="mid", label=label, linewidth=0)
    ax.plot(tt, [fnum(r["t_f_nm"]) for r in truth], color="k", lw=1.4, label="true T_f (tcsim)", zorder=5)
    for model, colour in [("ctm2", "tab:green"), ("ekf_ui", "tab:red")]:
        est = {r["t_s"]: r for r in read_csv(os.path.join(tq["dir"], f"{scen}-1-{model}.csv"))}
        ys = [fnum(est[r["t_s"]]["t_f_nm"]) if r["t_s"] in est else None for r in truth]
        ax.plot(tt, [y if y is not None else float("nan") for y in ys], color=colour, lw=0.7,
                alpha=0.7, label={"ctm2": "CTM-2", "ekf_ui": "EKF-UI"}[model])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("front shaft torque T_f (N·m)")
    ax.set_title(f"T_f on tcsim's {scen} drive (calibrated configuration), clutch state from the truth")
    ax.set_ylim(-300, 1500)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8, ncol=3)
    made.append(save(plt, fig, img, "results-torque.png"))

    # 2. Touchpoint over engagements (Fig. 2.22).
    tpm = touchpoint_report
    truth = tpm.load(os.path.join(tpr["dir"], "wear-50-truth.csv"))
    fig, ax = plt.subplots(figsize=(9, 4), dpi=dpi)
    first = True
    for scheme, colour in [("adaptive", "tab:blue"), ("backstepping", "tab:orange"), ("direct", "tab:gray")]:
        rows = tpm.per_engagement(tpm.load(os.path.join(tpr["dir"], f"wear-50-{scheme}.csv")), truth)
        k = list(range(1, len(rows) + 1))
        if first:
            ax.plot(k, [r[1] for r in rows], "k-", lw=1.5, label="true x_ct")
            ax.plot(k, [r[2] for r in rows], "k:", lw=1.0, label="true x_ct (linear spring fit)")
            first = False
        ax.plot(k, [r[0] for r in rows], "o-", ms=3, lw=0.8, color=colour, label=scheme)
    ax.set_xlabel("engagement")
    ax.set_ylabel("touchpoint x_ct (mm)")
    ax.set_title("Touchpoint at the end of each engagement, wear-50 (as Fig. 2.22)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    made.append(save(plt, fig, img, "results-touchpoint.png"))

    # 3. Table node convergence (Fig. 6.7) and the final table against the true mu curve: the
    # table re-run with friction-report's own replica of adaptive_table.cpp.
    frm = friction_report
    arm, nodes, tp = frm.table_setup(open(os.path.join(fr["dir"], "vehicle.yaml")).read())
    tr = {r["t_s"]: r for r in read_csv(os.path.join(fr["dir"], "truth.csv"))}
    est_rows = read_csv(os.path.join(fr["dir"], "est.csv"))
    t_est, t_true, snaps_e, snaps_t, slip_rows, _, _ = frm.replay_tables(est_rows, tr, nodes, tp, arm)
    snaps_e, snaps_t = [[tp["theta0"]] * len(nodes)] + snaps_e, [[tp["theta0"]] * len(nodes)] + snaps_t
    errs_table = [fnum(e["t_c_table_nm"]) - fnum(t["t_c_nm"]) for e, t in slip_rows
                  if fnum(e["t_c_table_nm"]) is not None]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4), dpi=dpi)
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    temp = fr.get("temp_c", 60.0)
    for j, x in enumerate(nodes):
        c = colours[j % len(colours)]
        ax1.plot(range(len(snaps_e)), [s[j] for s in snaps_e], "-", color=c, lw=1.2, label=f"{x:g} rpm, pipeline")
        ax1.plot(range(len(snaps_t)), [s[j] for s in snaps_t], "--", color=c, lw=0.9, label=f"{x:g} rpm, true T_c, F_N")
        ax1.axhline(frm.true_mu(x, temp), color=c, lw=0.6, ls=":")
    ax1.set_xlabel("engagement")
    ax1.set_ylabel("μ at the node")
    ax1.set_title("Table nodes over engagements (as Fig. 6.7); dotted: true μ")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=6, ncol=2)
    xs = [i * 0.1 for i in range(0, int(10 * max(nodes) * 1.3) + 1)]
    ax2.plot(xs, [frm.true_mu(x, temp) for x in xs], "k-", lw=1.5, label=f"true μ (tcsim, {temp:.0f} °C)")
    ax2.plot(xs, [t_est.value(x) for x in xs], "-o", color="tab:blue", ms=0, lw=1.2, label="table, pipeline inputs")
    ax2.plot(nodes, snaps_e[-1], "o", color="tab:blue", ms=5)
    ax2.plot(xs, [t_true.value(x) for x in xs], "--", color="tab:orange", lw=1.2, label="table fed true T_c, F_N")
    ax2.plot(nodes, snaps_t[-1], "s", color="tab:orange", ms=4)
    ax2.set_xlabel("slip |Δrpm|")
    ax2.set_ylabel("μ")
    ax2.set_title("Final table against the true μ curve")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    made.append(save(plt, fig, img, "results-friction-table.png"))

    # 4. Error histograms: T_f per model (the torque-report window), table torque, touchpoint.
    fig, axs = plt.subplots(1, 3, figsize=(12, 3.6), dpi=dpi)
    for model, colour in [("ctm1", "tab:gray"), ("ctm2", "tab:green"), ("ctm3", "tab:purple"), ("ekf_ui", "tab:red")]:
        errs = []
        for sc in tq["scenarios"]:
            truth = read_csv(os.path.join(tq["dir"], f"{sc}-1-truth.csv"))
            est = {r["t_s"]: r for r in read_csv(os.path.join(tq["dir"], f"{sc}-1-{model}.csv"))}
            for r in truth:
                e = est.get(r["t_s"])
                if e is None or not scored_tick(r):
                    continue
                te = fnum(e["t_f_nm"])
                if te is not None:
                    errs.append(te - fnum(r["t_f_nm"]))
        axs[0].hist(errs, bins=80, range=(-600, 600), histtype="step", color=colour, label=model, lw=1.1)
    axs[0].set_xlabel("T_f error (N·m), accelerating, engaged")
    axs[0].set_ylabel("ticks")
    axs[0].set_title("torque models, evaluation drives")
    axs[0].legend(fontsize=8)
    axs[1].hist(errs_table, bins=80, range=(-300, 300), color="tab:blue")
    axs[1].set_xlabel("table torque error (N·m), slip phases")
    axs[1].set_title("n_c μ_table F_N R_ceff, wear-50")
    truth = tpm.load(os.path.join(tpr["dir"], "wear-50-truth.csv"))
    for scheme, colour in [("adaptive", "tab:blue"), ("backstepping", "tab:orange"), ("direct", "tab:gray")]:
        rows = tpm.per_engagement(tpm.load(os.path.join(tpr["dir"], f"wear-50-{scheme}.csv")), truth)
        errs = [1e3 * (e - t) for e, t, _ in rows if math.isfinite(e)]
        axs[2].hist(errs, bins=30, range=(-200, 200), histtype="step", color=colour, label=scheme, lw=1.2)
    axs[2].set_xlabel("x_ct error per engagement (µm)")
    axs[2].set_title("touchpoint, wear-50")
    axs[2].legend(fontsize=8)
    for ax in axs:
        ax.grid(alpha=0.3)
    made.append(save(plt, fig, img, "results-errors.png"))
    return made
