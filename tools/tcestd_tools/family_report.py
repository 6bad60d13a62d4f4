"""Accuracy across a family of vehicles: each vehicle calibrated by the workflow with no hand
step, judged on drives the calibration never saw, its design-data configuration beside it.

usage: tools/family-report [--build DIR] [--tuning] [--judging K] [--vehicles N,N,...]
                           [--quick] [--jobs J] [--work DIR] [--out FILE] [--docs]
                           [--per-vehicle FILE] [--layer FILE] [--layer-calibration]

For each vehicle N (tcsim --vehicle N, docs/tcsim.md "The vehicle family"):
  1. tcsim --vehicle N --write-vehicle DIR: the maker's DBC and design-data configuration;
  2. the bench run (scenario actuator-bench) and the calibration drive (scenario calibration,
     with the reference instruments) on that vehicle's bus;
  3. the workflow of docs/configuration.md "Layers":
       tcestd calibrate-actuator bench.log [bench-2.log ...] -c vehicle-N.yaml -o bench.yaml
     (more bench runs, the next seeds, where a refusal on a standard error asks for them, as
     the engineer it tells would record them; MAX_BENCH_RUNS in all)
       tcestd calibrate cal.log -c bench.yaml --speed-ref ... --torque-ref ... \
           --validate val.log -o drive.yaml
     (val.log: a second calibration drive, held back and scored with the fitted and the
     design values; a calibration that does worse there is refused)
     (a step that fits nothing, exit 3, leaves the layer below it as the calibration);
  4. the learned state each configuration's daemon has after the calibration drives (cal.log
     then val.log replayed with --state);
  5. the evaluation drives (other scenarios, other seeds) replayed with the design file and
     with the calibration, each from a copy of that configuration's learned state, each scored
     by tools/compare-truth against tcsim's truth.

Vehicles: --tuning is the fixed tuning set (TUNING below: anything chosen in the project, a
default, a threshold, a noise level, is chosen on these). --judging K draws K vehicles from the
commit (numbers from the hash of `git rev-parse HEAD`, never a list anyone tunes on); the
judging set is the one that counts. Without either, --judging 20. --vehicles lists them by hand.

Output: a markdown table (stdout, or --out FILE) of each figure's median, 90th percentile and
worst over the vehicles, design and calibrated, the number of vehicles where the calibration
beats the design file, and each parameter's refusal rate with the reasons.
--docs: also rewrite the family block of docs/results.md and the README's family rows (the
judging set's 90th percentiles), each between its markers; tools/report keeps the first.
--per-vehicle FILE: also write each vehicle's figures (design and calibrated, the mean over its
evaluation drives) as CSV, one row per vehicle and set.
--layer FILE: a configuration fragment (docs/configuration.md "Layers", without `base`) laid
over each vehicle's design and calibrated files for the learning and evaluation replays (the
calibration steps run without it): a variant of the estimators judged the same way.
--layer-calibration: the layer lies under the calibration steps too (between the design file
and `calibrate-actuator`), so that a variant whose fits differ (a torque model that takes a
relaxation length) is calibrated as it runs.
--quick: one evaluation drive per vehicle (for the CTest smoke run; figures not comparable).
Exit 1 when the workflow could not run on a vehicle (listed in the output).
"""
import argparse
import concurrent.futures
import csv
import hashlib
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import yaml

from . import yaml_keys
from .common import ROOT, binary, default_build, shown_command

PATH_OPTIONS = {"--build": "BUILD", "--work": "DIR", "--out": "FILE", "--per-vehicle": "FILE",
                "--layer": "FILE"}
TUNING = [1, 2, 3, 4, 5]
# Judging vehicles are drawn above this: no tuning vehicle is ever among them.
JUDGING_BASE = 1000
BENCH = ("actuator-bench", 11)
# calibrate-actuator's refusal on a standard error says how many bench runs of the same
# procedure would determine the value ("about N bench runs"); the workflow records them (the
# next seeds) and fits them together, up to this many runs in all (docs/touchpoint.md "The
# bench on the vehicle family").
MAX_BENCH_RUNS = 5
CALIBRATION = ("calibration", 3)
# The held-back drive of `tcestd calibrate --validate`: the same calibration scenario, another
# seed. The tail of the calibration drive is another regime (its only full-load standing start:
# docs/torque.md), so it cannot stand for the drives the fit is for.
VALIDATION = ("calibration", 4)
EVALUATION = [("launches-8", 21), ("launch-slip", 22), ("shifts-under-load", 23),
              ("standing-start-locked", 24)]

# (key, label, unit); lower is better except where HIGHER_BETTER says otherwise.
FIGURES = [
    ("xct_cover", "ticks with an x_ct estimate", "%"),
    ("tf_over", "T_f RMSE, overtaken", "%"),
    ("tf_slip", "T_f RMSE, slipping", "%"),
    ("tf_shift", "T_f RMSE, shifts (apart from the two above)", "%"),
    ("tf_over_nm", "T_f AMSE (5.32), overtaken", "N·m"),
    ("tf_slip_nm", "T_f AMSE (5.32), slipping", "N·m"),
    ("v", "speed RMSE", "m/s"),
    ("xct_mean", "x_ct mean error, absolute", "%"),
    ("xct_rms", "x_ct RMS error", "µm"),
    ("mu", "μ table RMS error", "%"),
    ("xct_conv", "x_ct converged at the ends of engagements 2..", "%"),
    ("xct_eng_mean", "x_ct error at those ends, mean, absolute", "%"),
    ("xct_eng_mean_um", "x_ct error at those ends, mean, absolute", "µm"),
    ("xct_eng_sd", "x_ct error at those ends, SD", "%"),
    ("xct_eng_sd_um", "x_ct error at those ends, SD", "µm"),
    ("tp_release", "x_ct updates in the release slip", "%"),
    ("tp_hold", "x_ct updates in a hold", "%"),
    ("tp_open", "x_ct updates with the clutch open", "%"),
]


HIGHER_BETTER = {"xct_cover", "xct_conv", "tp_release"}
# Figures pooled signed over the drives and reported as the absolute value of the pooled mean.
ABS_FIGURES = {"xct_eng_mean", "xct_eng_mean_um"}


def better(key, calibrated, design):
    return calibrated > design if key in HIGHER_BETTER else calibrated < design


def log(msg):
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def run(cmd, ok=(0,), **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode not in ok:
        raise RuntimeError(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout[-1500:]}\n{r.stderr[-1500:]}")
    return r


def parse_scores(text):
    """The figures of one tools/compare-truth run (None where it has none), each with the
    number of ticks it is taken over (key "n_" + figure)."""
    out = {k: None for k, _, _ in FIGURES}
    out.update({"n_" + k: 0 for k, _, _ in FIGURES})

    def put(key, m, value_group=1, n_group=2):
        if m:
            out[key] = float(m.group(value_group))
            out["n_" + key] = int(m.group(n_group))

    put("tf_over", re.search(r"T_f overtaken: AMSE +[-0-9.]+ N\*m, RMSE +([-0-9.]+) % over (\d+)", text))
    put("tf_slip", re.search(r"T_f slip +: AMSE +[-0-9.]+ N\*m, RMSE +([-0-9.]+) % over (\d+)", text))
    put("tf_shift", re.search(r"T_f shift +: AMSE +[-0-9.]+ N\*m, RMSE +([-0-9.]+) % over (\d+)", text))
    put("tf_over_nm", re.search(r"T_f overtaken: AMSE +([-0-9.]+) N\*m, RMSE +[-0-9.]+ % over (\d+)", text))
    put("tf_slip_nm", re.search(r"T_f slip +: AMSE +([-0-9.]+) N\*m, RMSE +[-0-9.]+ % over (\d+)", text))
    put("v", re.search(r"v +: RMSE ([-0-9.]+) m/s over (\d+)", text))
    m = re.search(r"x_ct +: mean error [-+0-9.]+ um \(([-+0-9.]+) % of [0-9.]+ mm\), RMS ([0-9.]+) um"
                  r" over (\d+)", text)
    if m:
        out["xct_mean"], out["n_xct_mean"] = abs(float(m.group(1))), int(m.group(3))
        out["xct_rms"], out["n_xct_rms"] = float(m.group(2)), int(m.group(3))
    joined = re.search(r"against the truth \((\d+) ticks joined", text)
    m = re.search(r"x_ct +: .* over (\d+) ticks with an estimate", text)
    if joined and int(joined.group(1)) > 0:
        out["xct_cover"] = 100.0 * (int(m.group(1)) if m else 0) / int(joined.group(1))
        out["n_xct_cover"] = int(joined.group(1))
    put("mu", re.search(r"mu table +: mean error [-+0-9.]+ %, RMS ([0-9.]+) % of the true mu over (\d+)", text))
    m = re.search(r"x_ct engaged : (\d+) of (\d+) engagements from the second on converged"
                  r"(?:.*?mean ([-+0-9.]+) um \(([-+0-9.]+) %\), SD ([0-9.]+) um \(([0-9.]+) %\))?", text)
    if m:
        conv, n = int(m.group(1)), int(m.group(2))
        out["xct_conv"], out["n_xct_conv"] = 100.0 * conv / n, n
        if m.group(3):
            for key, g in (("xct_eng_mean_um", 3), ("xct_eng_mean", 4), ("xct_eng_sd_um", 5), ("xct_eng_sd", 6)):
                out[key], out["n_" + key] = float(m.group(g)), conv
    m = re.search(r"x_ct updates : (\d+) ticks: open ([0-9.]+) %, hold ([0-9.]+) %, release ([0-9.]+) %", text)
    if m:
        for key, g in (("tp_open", 2), ("tp_hold", 3), ("tp_release", 4)):
            out[key], out["n_" + key] = float(m.group(g)), int(m.group(1))
    return out


def references(yaml_path):
    """MESSAGE.SIGNAL of the speed and torque references, from the design file's comment."""
    text = open(yaml_path).read()
    s = re.search(r"--speed-ref +(\S+)", text)
    t = re.search(r"--torque-ref +(\S+)", text)
    if not s or not t:
        raise RuntimeError(f"{yaml_path}: no '--speed-ref M.S --torque-ref M.S' comment")
    return s.group(1), t.group(1)


def refusals(fragment):
    """Keys a calibration step refused, with the first words of the reason."""
    out = {}
    if not os.path.exists(fragment):
        return out
    for line in open(fragment):
        m = (re.match(r"^# not fitted: ([A-Za-z0-9_.]+):? *(.*)$", line)
             or re.match(r"^# ([a-z0-9_]+\.[A-Za-z0-9_.]+) refused: *(.*)$", line))
        if m:
            out[m.group(1)] = m.group(2)[:90]
    return out


def fitted_keys(fragment):
    """The dotted keys ("tires.longitudinal_stiffness_front_n") a fragment sets to a number
    (its schema_version and provenance aside)."""
    if not os.path.exists(fragment):
        return []
    text = open(fragment).read()
    return [e.dotted() for e in yaml_keys.entries(text)
            if isinstance(e.value, yaml.ScalarNode) and e.value.style is None and e.is_leaf()
            and re.fullmatch(r"[-+0-9.eE]+", e.value.value)
            and e.path[0] != "provenance" and e.path != ("schema_version",)]


def layered(cfg, layer, name):
    """`cfg` with the fragment `layer` over it (a file beside it), or `cfg` without a layer."""
    if not layer:
        return cfg
    path = os.path.join(os.path.dirname(cfg), name)
    body = open(layer).read()
    with open(path, "w") as f:
        f.write(f"base: \"{os.path.abspath(cfg)}\"\n" + body)
    return path


def one_vehicle(n, build, work, quick, layer=None, layer_calibration=False):
    tcsim, tcestd = binary("tcsim", build), binary("tcestd", build)
    d = os.path.join(work, f"vehicle-{n}")
    os.makedirs(d, exist_ok=True)
    run([tcsim, "--vehicle", str(n), "--write-vehicle", d])
    design = vehicle_file = os.path.join(d, f"vehicle-{n}.yaml")
    speed_ref, torque_ref = references(design)

    def drive(scenario, seed, name):
        log_path = os.path.join(d, name + ".log")
        truth = os.path.join(d, name + "-truth.csv")
        run([tcsim, "--vehicle", str(n), "--scenario", scenario, "--seed", str(seed),
             "--config", vehicle_file, "--out", log_path, "--truth", truth])
        return log_path, truth

    if layer and layer_calibration:
        design = layered(design, layer, "layer-under-calibration.yaml")
        layer = None  # the calibrations lie over it
    bench_logs = [drive(*BENCH, "bench")[0]]
    cal_log, _ = drive(*CALIBRATION, "cal")
    val_log, _ = drive(*VALIDATION, "val")
    res = {"n": n, "steps": {}, "refused": {}, "fitted": [], "scores": {}}
    top = design
    bench = os.path.join(d, "bench.yaml")
    while True:
        if os.path.exists(bench):
            os.remove(bench)
        r = run([tcestd, "calibrate-actuator", *bench_logs, "-c", design, "-o", bench],
                ok=(0, 3))
        said = r.stderr
        if os.path.exists(bench):
            with open(bench) as f:
                said += f.read()
        m = re.search(r"about (\d+) bench runs", said)
        want = int(m.group(1)) if m else 0
        if want <= len(bench_logs) or want > MAX_BENCH_RUNS:
            break
        while len(bench_logs) < want:
            k = len(bench_logs)
            bench_logs.append(drive(BENCH[0], BENCH[1] + k, f"bench-{k + 1}")[0])
    res["bench_runs"] = len(bench_logs)
    res["steps"]["calibrate-actuator"] = r.returncode
    if r.returncode == 0:
        top = bench
        res["fitted"] += fitted_keys(bench)
    else:
        # Nothing fitted: the refusals went to standard error.
        open(bench + ".refused", "w").write(r.stderr)
        res["refused"].update(refusals(bench + ".refused"))
    res["refused"].update(refusals(bench))
    drive_cal = os.path.join(d, "drive.yaml")
    r = run([tcestd, "calibrate", cal_log, "-c", top, "--speed-ref", speed_ref, "--torque-ref",
             torque_ref, "--torque-at", "shaft", "--driven", "both", "--validate", val_log,
             "-o", drive_cal], ok=(0, 3))
    res["steps"]["calibrate"] = r.returncode
    if r.returncode == 0:
        top = drive_cal
        res["fitted"] += fitted_keys(drive_cal)
        res["refused"].update(refusals(drive_cal))
    else:
        open(drive_cal + ".refused", "w").write(r.stderr)
        res["refused"].update(refusals(drive_cal + ".refused"))
    res["calibration"] = top
    # The learned state a vehicle's daemon has after its calibration drives (touchpoint, mu
    # table): those drives replayed with --state, per configuration; every evaluation drive
    # starts from a copy of it, so the drives do not learn from each other.
    learned = {}
    configs = {"design": layered(design, layer, "layer-design.yaml"),
               "calibrated": layered(top, layer, "layer-calibrated.yaml")}
    for which, cfg in configs.items():
        learned[which] = os.path.join(d, f"learned-{which}.state")
        if os.path.exists(learned[which]):
            os.remove(learned[which])
        for log_path in (cal_log, val_log):
            run([tcestd, "replay", log_path, "-c", cfg, "--quiet", "--state", learned[which]])
    for scenario, seed in EVALUATION[:1] if quick else EVALUATION:
        ev_log, truth = drive(scenario, seed, "eval-" + scenario)
        for which, cfg in configs.items():
            est = os.path.join(d, f"est-{scenario}-{which}.csv")
            state = os.path.join(d, f"eval-{which}.state")
            shutil.copyfile(learned[which], state)
            run([tcestd, "replay", ev_log, "-c", cfg, "--quiet", "--csv", est, "--state", state])
            os.remove(state)
            score = run(["/usr/bin/python3", os.path.join(ROOT, "tools/compare-truth"), est, truth]).stdout
            res["scores"][(scenario, which)] = parse_scores(score)
            os.remove(est)
        os.remove(ev_log)
    return res


def judging_vehicles(k):
    head = subprocess.run(["git", "-C", ROOT, "rev-parse", "HEAD"], capture_output=True,
                          text=True).stdout.strip() or "no-commit"
    out, i = [], 0
    while len(out) < k:
        h = int(hashlib.sha256(f"{head}:{i}".encode()).hexdigest()[:8], 16)
        n = JUDGING_BASE + h % 1_000_000
        if n not in out:
            out.append(n)
        i += 1
    return out, head


def percentile(values, q):
    v = sorted(values)
    if not v:
        return None
    i = min(len(v) - 1, max(0, math.ceil(q * len(v)) - 1))
    return v[i]


def fmt(v, unit):
    if v is None:
        return "–"
    return f"{v:.3f}" if unit == "m/s" else f"{v:.1f}" if unit in ("µm",) or v >= 100 else f"{v:.2f}"


# Figures that are a root mean square: pooled over the drives as one RMS over all their ticks.
RMS_FIGURES = {"tf_over", "tf_slip", "tf_shift", "tf_over_nm", "tf_slip_nm", "v", "xct_rms", "mu",
               "xct_eng_sd", "xct_eng_sd_um"}


def vehicle_figure(res, key, which):
    """One vehicle's figure over all the ticks of its evaluation drives that have it: an RMS
    pooled as sqrt(sum n x^2 / sum n), any other figure weighted by its ticks, so that a drive
    with 30 scored ticks weighs a thirtieth of one with 900."""
    got = [(s[key], s["n_" + key]) for (sc, w), s in res["scores"].items()
           if w == which and s[key] is not None and s["n_" + key] > 0]
    n = sum(k for _, k in got)
    if not n:
        return None
    if key in RMS_FIGURES:
        return math.sqrt(sum(k * x * x for x, k in got) / n)
    mean = sum(k * x for x, k in got) / n
    return abs(mean) if key in ABS_FIGURES else mean


FAMILY_BEGIN = "<!-- family-report begin (tools/family-report --docs rewrites this block) -->"
FAMILY_END = "<!-- family-report end -->"
README_BEGIN = "<!-- family-report:headline begin (tools/family-report --docs rewrites this block) -->"
README_END = "<!-- family-report:headline end -->"


def replace_block(text, begin, end, block, before=None):
    """`text` with the block between the markers replaced, or inserted before `before`."""
    if begin in text and end in text:
        return text[:text.index(begin)] + block + text[text.index(end) + len(end):]
    if before and before in text:
        i = text.index(before)
        return text[:i] + block + "\n\n" + text[i:]
    return None


def headline_rows(results, label):
    """The README's rows: the judging set's 90th percentiles, design and calibrated."""
    L = [f"Across the vehicle family ({label}; `tools/family-report`, docs/results.md): the "
         "90th percentile over the vehicles, each calibrated by the workflow of "
         "docs/configuration.md \"Layers\" on its own bench runs (more than one where "
         "calibrate-actuator asks for them) and calibration drive and judged on drives the "
         "calibration never saw. A row counts the vehicles that have its figure (x_ct and μ "
         "only where the touchpoint converged); the text's aims (docs/results.md, one "
         "vehicle) are far from met on the family.", "",
         "| figure | design data, p90 | calibrated, p90 | calibrated better on |",
         "| --- | ---: | ---: | ---: |"]
    for key, name, unit in FIGURES:
        per = {w: [vehicle_figure(r, key, w) for r in results] for w in ("design", "calibrated")}
        both = [(a, b) for a, b in zip(per["design"], per["calibrated"]) if a is not None and b is not None]
        p = {w: percentile([v for v in per[w] if v is not None], 0.9) for w in per}
        L.append(f"| {name} ({unit}) | {fmt(p['design'], unit)} | {fmt(p['calibrated'], unit)} | "
                 f"{sum(1 for a, b in both if better(key, b, a))} of {len(both)} |")
    return "\n".join(L)


def table(results, label):
    lines = [f"### {label}: {len(results)} vehicles "
             f"({', '.join(str(r['n']) for r in results)})", "",
             "| figure | design: median | p90 | worst | calibrated: median | p90 | worst | "
             "calibrated better on |", "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for key, name, unit in FIGURES:
        cells = [f"{name} ({unit})"]
        per = {}
        for which in ("design", "calibrated"):
            vals = [vehicle_figure(r, key, which) for r in results]
            per[which] = vals
            have = [v for v in vals if v is not None]
            cells += [fmt(percentile(have, 0.5), unit), fmt(percentile(have, 0.9), unit),
                      fmt(max(have) if have else None, unit)]
        both = [(a, b) for a, b in zip(per["design"], per["calibrated"]) if a is not None and b is not None]
        wins = sum(1 for a, b in both if better(key, b, a))
        cells.append(f"{wins} of {len(both)}")
        lines.append("| " + " | ".join(cells) + " |")
    # Refusals per parameter.
    counts, reasons = {}, {}
    for r in results:
        for k, why in r["refused"].items():
            counts[k] = counts.get(k, 0) + 1
            reasons.setdefault(k, why)
        for k in r["fitted"]:
            counts.setdefault(k, 0)
    fitted = {}
    for r in results:
        for k in r["fitted"]:
            fitted[k] = fitted.get(k, 0) + 1
    lines += ["", "| parameter | fitted on | refused on | a reason given (first vehicle refusing it) |",
              "| --- | ---: | ---: | --- |"]
    for k in sorted(counts):
        lines.append(f"| {k} | {fitted.get(k, 0)} | {counts[k]} | {reasons.get(k, '')} |")
    steps = {}
    for r in results:
        for s, rc in r["steps"].items():
            steps.setdefault(s, [0, 0])[0 if rc == 0 else 1] += 1
    lines += ["", "Workflow steps: " + "; ".join(f"`{s}` fitted on {a}, nothing fitted on {b}"
                                               for s, (a, b) in steps.items()), ""]
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=default_build())
    ap.add_argument("--tuning", action="store_true")
    ap.add_argument("--judging", type=int)
    ap.add_argument("--vehicles")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work")
    ap.add_argument("--out")
    ap.add_argument("--docs", action="store_true")
    ap.add_argument("--per-vehicle")
    ap.add_argument("--layer")
    ap.add_argument("--layer-calibration", action="store_true")
    a = ap.parse_args()
    sets = []
    if a.vehicles:
        sets.append(("Vehicles by hand", [int(x) for x in a.vehicles.split(",") if x]))
    if a.tuning:
        sets.append(("Tuning vehicles (choices are made on these)", TUNING))
    head = None
    if a.judging or not sets:
        vs, head = judging_vehicles(a.judging or 20)
        sets.append((f"Judging vehicles (drawn from commit {head[:12]}; no choice has seen them)", vs))
    work = a.work or tempfile.mkdtemp(prefix="tcestd-family-")
    os.makedirs(work, exist_ok=True)
    t0 = time.time()
    out = ["# Accuracy across the vehicle family", "",
           f"`{shown_command('tools/family-report', sys.argv[1:], PATH_OPTIONS)}`; evaluation drives: "
           + ", ".join(f"{s} seed {k}" for s, k in (EVALUATION[:1] if a.quick else EVALUATION))
           + f"; bench {BENCH[0]} seed {BENCH[1]} (and the next seeds, up to {MAX_BENCH_RUNS} "
           "runs, where calibrate-actuator's refusal asks for more runs), calibration drive "
           f"{CALIBRATION[0]} seed {CALIBRATION[1]}, held back for validation {VALIDATION[0]} seed {VALIDATION[1]}. "
           "A vehicle's figure is taken over all the ticks of its evaluation drives (an RMS pooled, "
           "sqrt(sum n x^2 / sum n), so a drive weighs by its scored ticks). Each evaluation drive "
           "starts from the learned state (touchpoint, μ table) its configuration's daemon has "
           "after the calibration and validation drives. T_f's overtaken and slipping figures "
           "leave out the ticks from 0.1 s before to 0.5 s after a gear change of the truth, which "
           "the shifts row scores (tools/compare-truth).", ""]
    failed = []
    judged = None
    per_vehicle = []
    for label, vehicles in sets:
        results = []
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
            futs = {ex.submit(one_vehicle, n, a.build, work, a.quick,
                                 a.layer and os.path.abspath(a.layer), a.layer_calibration): n
                    for n in vehicles}
            for f in concurrent.futures.as_completed(futs):
                n = futs[f]
                try:
                    results.append(f.result())
                    log(f"vehicle {n}: done")
                except Exception as e:  # a vehicle the workflow cannot run is a result too
                    failed.append((n, str(e).splitlines()[0][:200]))
                    log(f"vehicle {n}: FAILED {e}")
        results.sort(key=lambda r: r["n"])
        out += table(results, label)
        for r in results:
            row = {"set": label.split(" ")[0].lower(), "vehicle": r["n"]}
            for key, _, _ in FIGURES:
                for which in ("design", "calibrated"):
                    v = vehicle_figure(r, key, which)
                    row[f"{key}_{which}"] = "" if v is None else f"{v:.6g}"
            row["bench_runs"] = r.get("bench_runs", 1)
            per_vehicle.append(row)
        if label.startswith("Judging"):
            judged = (results, label.split(";")[0].replace("(", "").strip())
    if failed:
        out += ["Vehicles the workflow could not run:", ""]
        out += [f"- {n}: {why}" for n, why in failed]
        out.append("")
    out.append(f"Run in {time.time() - t0:.0f} s.")
    text = "\n".join(out) + "\n"
    if a.per_vehicle and per_vehicle:
        with open(a.per_vehicle, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(per_vehicle[0]))
            w.writeheader()
            w.writerows(per_vehicle)
    if a.out:
        open(a.out, "w").write(text)
    else:
        sys.stdout.write(text)
    if a.docs:
        docs = os.path.join(ROOT, "docs/results.md")
        block = FAMILY_BEGIN + "\n## Across the vehicle family\n\n" + "\n".join(out[2:]).strip() + "\n" + FAMILY_END
        text = replace_block(open(docs).read(), FAMILY_BEGIN, FAMILY_END, block,
                             before="## Table 2.2")
        if text is None:
            sys.exit("family-report: docs/results.md has neither the family block nor '## Table 2.2'")
        open(docs, "w").write(text)
        if judged:
            readme = os.path.join(ROOT, "README.md")
            block = README_BEGIN + "\n" + headline_rows(*judged) + "\n" + README_END
            text = replace_block(open(readme).read(), README_BEGIN, README_END, block,
                                 before="## Replaying a log")
            if text is None:
                sys.exit("family-report: README.md has neither the family block nor '## Replaying a log'")
            open(readme, "w").write(text)
    if not a.work:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if failed else 0
