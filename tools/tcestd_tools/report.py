"""The evidence: every figure the dissertation reports, on tcsim drives, beside its own figure;
robustness on the fault scenarios; performance side by side in one run. Writes
docs/results.md, the plots in docs/img/, and the README's headline table.

usage: tools/report [--build DIR] [--quick] [--out DIR] [--work DIR] [--no-perf] [--no-readme]

From scratch: generates every drive with tcsim and replays it with `tcestd replay`. The
accuracy figures come from the existing tools, run here and parsed, never re-implemented:
  tools/touchpoint-report   Table 2.2 (wear-50, cam-drift-long; the example configuration)
  tools/torque-report       Tables 4.2 / 5.1 (the four evaluation drives; the calibrated
                            configuration config/examples/example_4wd_calibrated.yaml, as
                            docs/torque.md's "after")
  tools/friction-report     6.4 and Fig. 6.7 (wear-50; the example configuration)
Robustness and performance run "the pipeline configuration": config/examples/example_4wd.yaml
with the calibrated values of example_4wd_calibrated.yaml written in by tools/apply-fragment
(every estimator on: EKF-UI, adaptive touchpoint, μ and the table).
Performance: build/bench/bench_pipeline (Google Benchmark; callgrind; allocations after
warm-up), bench/replay_vs_log2asc.sh (tcestd replay against log2asc and python3-can on a
million-frame log), peak RSS of `tcestd replay` on tcsim's mixed-hour drive and on a tenth of
it (GNU time's maximum resident set size). Aims are shown beside, never asserted.

--quick: shortened drives (6 launches instead of 60, two torque drives, two fault cases, a
30 s throughput log, a 30 s / 3 s memory pair): for the CTest test, figures not comparable.
--out DIR: where results.md and img/ go (default docs/); the README's headline block is
rewritten only when DIR is this tree's docs/ (and not with --no-readme).
Needs /usr/bin/python3 with python3-matplotlib (and python3-can for its throughput column),
valgrind for the instruction count (the row says so when it is missing).
"""
import argparse
import os
import re
import shutil
import sys
import tempfile
import time

from . import apply_fragment, common, yaml_keys
from .common import CALIBRATED, EXAMPLE, ROOT
from .common import SCENARIOS as SCEN
from .common import num as fnum
from .report_common import fmt, log, run, scenario_copy
from .report_performance import performance
from .report_plots import plots
from .report_results import headline, update_readme, write_results
from .report_robustness import robustness


# ---------------------------------------------------------------- configurations, drives

def pipeline_config(work):
    """The example configuration with the values the calibrated example marks "# calibrated"
    written in (as tools/apply-fragment writes a fragment), DBC path made absolute."""
    values = yaml_keys.marked(open(CALIBRATED).read(), r"^calibrated|# calibrated")
    text = apply_fragment.apply(open(EXAMPLE).read(), values, EXAMPLE)
    out = os.path.join(work, "pipeline.yaml")
    open(out, "w").write(common.absolute_dbc(text, EXAMPLE))
    return out


# ---------------------------------------------------------------- accuracy (existing tools)

def touchpoint(a, work, tools):
    out = os.path.join(work, "touchpoint")
    os.makedirs(out, exist_ok=True)
    cmd = [os.path.join(ROOT, "tools/touchpoint-report"), "--tcsim", tools["tcsim"], "--tcestd",
           tools["tcestd"], "--out", out, "--seed", "1"]
    if a.quick:
        sd = os.path.join(work, "quick-scenarios")
        os.makedirs(sd, exist_ok=True)
        scenario_copy("wear-50", os.path.join(sd, "wear-50.yaml"), {"repeat": 6})
        text = open(os.path.join(SCEN, "cam-drift-long.yaml")).read()
        text = yaml_keys.set_values(text, [(("sensors", "cam_drift_start_s"), "60"),
                                           (("sensors", "cam_drift_ramp_s"), "20"), (("repeat",), "5")])
        open(os.path.join(sd, "cam-drift-long.yaml"), "w").write(text)
        cmd += ["--scenario-dir", sd]
    text = run(cmd)
    res = {"raw": text, "dir": out}
    for line in text.splitlines():
        m = re.match(r"^(adaptive|backstepping|direct)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(.*)$", line)
        if m:
            v = [fnum(x) for x in m.groups()[1:8]]
            res[m.group(1)] = {"mean": v[0], "sd": v[1], "mean_lin": v[2], "sd_lin": v[3],
                               "mean_v": v[4], "sd_v": v[5], "n": v[6], "drift": m.group(9).strip()}
        m = re.match(r"^engagements in wear-50: (\d+)", line)
        if m:
            res["engagements"] = int(m.group(1))
    m = re.search(r"expected ([0-9.]+) mm", text)
    res["drift_expected"] = float(m.group(1)) if m else None
    return res


def torque(a, work, tools):
    out = os.path.join(work, "torque")
    cmd = [os.path.join(ROOT, "tools/torque-report"), "--tcsim", tools["tcsim"], "--tcestd",
           tools["tcestd"], "--config", CALIBRATED, "--keep", out]
    scen = ["standing-start-locked", "launch-slip"] if a.quick else None
    for s in scen or []:
        cmd += ["--scenario", s]
    text = run(cmd)
    res = {"raw": text, "dir": out, "rows": [], "total": {}}
    cell = r"\s*(?:([0-9.]+)(?: N\*m)?\s+([0-9.]+|nan)%\s+(\d+)|-\s+-\s+-)\s*"
    for line in text.splitlines():
        m = re.match(r"^(\S+(?: #\d+)?)\s+(ctm1|ctm2|ctm3|ekf_ui)\s+\|" + cell + r"\|" + cell +
                     r"\|\s*(\S+)\s+(\S+)mm\s*\|\s*(\S+)", line)
        if m:
            g = m.groups()
            res["rows"].append({"scenario": g[0], "model": g[1],
                                "over": (fnum(g[2]), fnum(g[3]), int(g[4]) if g[4] else 0),
                                "slip": (fnum(g[5]), fnum(g[6]), int(g[7]) if g[7] else 0),
                                "v_rmse": fnum(g[8]), "r_err_mm": fnum(g[9]), "z": g[10]})
        m = re.match(r"^\s+(ctm1|ctm2|ctm3|ekf_ui)\s+overtaken\s+(.*?)\s+slip\s+(.*)$", line)
        if m:
            def part(s):
                mm = re.match(r"\s*([0-9.]+) N\*m\s+([0-9.]+|nan)%", s)
                return (fnum(mm.group(1)), fnum(mm.group(2))) if mm else (None, None)
            res["total"][m.group(1)] = {"over": part(m.group(2)), "slip": part(m.group(3))}
    res["scenarios"] = sorted({r["scenario"] for r in res["rows"]}, key=[r["scenario"] for r in res["rows"]].index)
    return res


def friction(a, work, tools):
    out = os.path.join(work, "friction")
    cmd = [os.path.join(ROOT, "tools/friction-report"), "--tcsim", tools["tcsim"], "--tcestd",
           tools["tcestd"], "--config", EXAMPLE, "--keep", out]
    if a.quick:
        cmd += ["--scenario", scenario_copy("wear-50", os.path.join(work, "wear-6.yaml"), {"repeat": 6})]
    text = run(cmd, cwd=ROOT)
    # The raw output names the quick scenario copy by its file name, not by the work folder.
    res = {"raw": text.replace(work + "/", ""), "dir": out, "torque": {}, "nodes": []}
    names = {"table n_c mu F_N R_ceff vs truth": "table", "EKF-UI T_f vs truth": "ekf",
             "fused vs truth": "fused", "table vs EKF-UI T_f (the text's comparison)": "table_vs_ekf",
             "truth-fed table (end state) x true F_N vs truth": "truth_fed"}
    sec = 0
    for line in text.splitlines():
        if line.startswith("2. Clutch torque"):
            sec = 2
        elif re.match(r"^\s+fused \|error\|", line):
            sec = 0
        elif line.startswith("3. Table against"):
            sec = 3
            m = re.search(r"temperature ([0-9.]+) degC", line)
            res["temp_c"] = float(m.group(1)) if m else 60.0
        m = re.match(r"^\s+(EKF-UI T_f|table \(SD[^)]*\)|fused)\s+within 1 SD\s+(\S+) %", line)
        if m:
            res.setdefault("within", {})[m.group(1).split(" (")[0]] = fnum(m.group(2))
        m = re.match(r"^\s+(.+?)\s+AMSE\s+(\S+) N\*m\s+RMSE\s+(\S+) %\s+n (\d+)", line)
        if m and sec == 2 and m.group(1) in names:
            res["torque"][names[m.group(1)]] = (fnum(m.group(2)), fnum(m.group(3)), int(m.group(4)))
        m = re.match(r"^\s+([0-9.]+) \|\s+(\S+) \|\s+(\S+)\s+(\S+) \|\s+(\S+)\s+(\S+) \|\s+(\d+) /\s+(\d+)", line)
        if m and sec == 3:
            g = m.groups()
            res["nodes"].append({"rpm": float(g[0]), "true": fnum(g[1]), "pipe": fnum(g[2]),
                                 "pipe_err": fnum(g[3]), "fed": fnum(g[4]), "fed_err": fnum(g[5]),
                                 "n_pipe": int(g[6]), "n_fed": int(g[7])})
        m = re.match(r"^daemon's final table:\s*(.*)$", line)
        if m:
            res["daemon_table"] = m.group(1)
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=common.default_build())
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    ap.add_argument("--work", default=None, help="keep drives and CSVs here (default: a temporary folder, removed)")
    ap.add_argument("--no-perf", action="store_true")
    ap.add_argument("--no-readme", action="store_true")
    a = ap.parse_args()
    a.build = os.path.abspath(a.build)
    t_start = time.time()
    tools = common.binaries(a.build)
    need = ["tcsim", "tcestd"] + ([] if a.no_perf else ["bench_pipeline", "gendrive"])
    for k in need:
        if not os.access(tools[k], os.X_OK):
            sys.exit(f"report: no {tools[k]} (build it: cmake --build {a.build} --target {os.path.basename(tools[k])})")
    work = a.work or tempfile.mkdtemp(prefix="tcestd-report-")
    os.makedirs(work, exist_ok=True)
    img = os.path.join(a.out, "img")
    os.makedirs(img, exist_ok=True)
    pcfg = pipeline_config(work)

    log("touchpoint-report (Table 2.2)")
    tpr = touchpoint(a, work, tools)
    log("torque-report (Tables 4.2, 5.1)")
    tq = torque(a, work, tools)
    log("friction-report (6.4, Fig. 6.7)")
    fr = friction(a, work, tools)
    log("robustness")
    rob = robustness(a, work, tools, pcfg)
    log("plots")
    made = plots(a, img, tq, tpr, fr, tools)
    perf = None
    if not a.no_perf:
        log("performance")
        perf = performance(a, work, tools, pcfg)
    elapsed = time.time() - t_start
    cmdline = "tools/report" + ("" if a.build == common.default_build() else
                                f" --build {common.shown_path(a.build, 'BUILD')}") + (" --quick" if a.quick else "")
    out_md = os.path.join(a.out, "results.md")
    write_results(out_md, a, tpr, tq, fr, rob, perf, made, elapsed, cmdline)
    readme = False
    if not a.no_readme and os.path.realpath(a.out) == os.path.realpath(os.path.join(ROOT, "docs")) and not a.quick:
        readme = update_readme(tpr, tq, fr, perf)
    print()
    print(headline(tpr, tq, fr, perf))
    print()
    if perf:
        m = perf["machine_before"]
        print(f"machine: {m['cpu']}, {m['nproc']} cores, load {' '.join(m['load'])}")
        print(f"pipeline per tick {perf['pipeline'][0]:.0f} ns CPU ({perf['pipeline'][1]:.0f} ns wall), "
              f"{fmt(perf['ir_per_tick'], '%.0f')} instructions per tick; "
              f"peak RSS " + ", ".join(f"{s} s: {r / 1024:.2f} MiB" for s, _, r, _ in perf["memory"]))
    print(f"wrote {out_md} and {len(made)} plots in {img}" + ("; README headline updated" if readme else "")
          + f" in {elapsed / 60:.1f} min")
    if not a.work:
        shutil.rmtree(work, ignore_errors=True)
    return 0
