#!/usr/bin/python3
"""tools/report --quick into a temporary folder: results.md has every table, each with finite
figures where this run must produce them, no nan/inf anywhere, and the four plots exist.
Timings are never asserted. usage: report_quick.py BUILD_DIR SOURCE_DIR"""
import math
import os
import re
import subprocess
import sys
import tempfile


def tables(md):
    """{heading: [rows of the first table below it]}, rows as lists of cells."""
    out, head, rows, seen = {}, None, None, False
    for line in md.splitlines() + [""]:
        if line.startswith("## "):
            head, rows, seen = line[3:].strip(), None, False
            continue
        if head and line.startswith("|") and not seen:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if rows is None:
                rows = []  # header
            elif not all(re.fullmatch(r"-+", c) for c in cells):
                rows.append(cells)
        elif rows is not None and not seen:
            out[head], seen = rows, True
    return out


def finite(cell):
    m = re.match(r"^[+-]?[0-9]+(\.[0-9]+)?", cell)
    return m is not None and math.isfinite(float(m.group(0)))


def main():
    build, src = sys.argv[1], sys.argv[2]
    fails = []
    with tempfile.TemporaryDirectory(prefix="report-quick-") as tmp:
        r = subprocess.run([os.path.join(src, "tools/report"), "--build", build, "--quick", "--out", tmp,
                            "--work", os.path.join(tmp, "work"), "--no-readme"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit("tools/report failed:\n" + r.stdout[-3000:] + r.stderr[-3000:])
        md = open(os.path.join(tmp, "results.md")).read()
        t = tables(md)

        def need(prefix, check, what):
            key = next((k for k in t if k.startswith(prefix)), None)
            if key is None:
                fails.append(f"no table under a heading '{prefix}...'")
                return
            if not t[key]:
                fails.append(f"'{key}': empty table")
                return
            if not check(t[key]):
                fails.append(f"'{key}': {what}")

        need("Headline", lambda rows: len(rows) >= 4 and all(finite(r[1]) for r in rows), "a headline figure is not a number")
        need("Table 2.2", lambda rows: len(rows) == 3 and any(finite(r[1]) and finite(r[2]) for r in rows),
             "no scheme with a finite mean and SD")
        need("Tables 4.2", lambda rows: len(rows) == 4 and all(finite(r[1]) and finite(r[3]) for r in rows),
             "a model without a finite overtaken RMSE % and AMSE")
        need("6.4", lambda rows: finite(rows[0][1]) and finite(rows[0][2]), "the table-vs-T_f AMSE/RMSE is not finite")
        need("Robustness", lambda rows: len(rows) >= 2 and all(finite(r[1]) and finite(r[5]) and finite(r[6]) for r in rows),
             "a fault row without a finite error, withheld or flagged time")
        need("Performance", lambda rows: all(finite(r[1]) for r in rows if r[0].startswith(("whole", "heap", "peak RSS of tcestd replay", "tcestd replay", "ratio"))),
             "a performance figure is not a number")
        for k in t:
            for row in t[k]:
                for c in row:
                    if re.search(r"\b(nan|inf)\b", c, re.I):
                        fails.append(f"'{k}': cell '{c}'")
        for png in ("results-torque.png", "results-touchpoint.png", "results-friction-table.png", "results-errors.png"):
            p = os.path.join(tmp, "img", png)
            if not os.path.exists(p) or os.path.getsize(p) < 1000:
                fails.append(f"plot {png} missing or empty")
    for f in fails:
        print("FAIL:", f)
    print("report_quick: %s (%d tables)" % ("FAILED" if fails else "ok", len(t)))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
