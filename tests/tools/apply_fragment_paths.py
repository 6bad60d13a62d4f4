#!/usr/bin/python3
"""tools/apply-fragment writes each fragment value at its section path: a key that occurs in
several sections of the example (forgetting, min_slip_rpm, model) changes only where the
fragment puts it, every other line of the base stays byte for byte, the changed line keeps its
comment after the note, and a key the base lacks is written after its sibling.
usage: apply_fragment_paths.py SOURCE_DIR"""
import os
import subprocess
import sys
import tempfile

import yaml

FRAGMENT = """schema_version: 1
base: "example_4wd.yaml"
provenance:
  command: "tcestd calibrate"
  tcestd_version: "0.1.0"
estimators:
  friction:
    fusion:
      min_slip_rpm: 2.5   # fitted
    table:
      forgetting: 0.9995   # fitted
  touchpoint:
    friction:
      model: gkf
# stiction_n refused: a comment line, nothing to apply
tires:
  undeformed_radius_rear_m: 0.4061
  speed_stiffness_rear_n: 123456   # not in the base: written after the radius
"""


def main():
    src = sys.argv[1]
    base = os.path.join(src, "config/examples/example_4wd.yaml")
    fails = []
    with tempfile.TemporaryDirectory(prefix="apply-fragment-") as tmp:
        frag, out = os.path.join(tmp, "frag.yaml"), os.path.join(tmp, "out.yaml")
        open(frag, "w").write(FRAGMENT)
        subprocess.run([os.path.join(src, "tools/apply-fragment"), base, frag, out], check=True,
                       stdout=subprocess.DEVNULL)
        before, after = yaml.safe_load(open(base)), yaml.safe_load(open(out))
        base_lines, out_lines = open(base).read().split("\n"), open(out).read().split("\n")
    want = {("estimators", "friction", "fusion", "min_slip_rpm"): 2.5,
            ("estimators", "friction", "table", "forgetting"): 0.9995,
            ("estimators", "touchpoint", "friction", "model"): "gkf",
            ("tires", "undeformed_radius_rear_m"): 0.4061,
            ("tires", "speed_stiffness_rear_n"): 123456}
    same = {("estimators", "friction", "min_slip_rpm"), ("estimators", "touchpoint", "backstepping", "forgetting"),
            ("estimators", "torque", "model")}

    def at(data, path):
        for p in path:
            data = data[p]
        return data

    for path, value in want.items():
        if at(after, path) != value:
            fails.append(f"{'.'.join(path)}: {at(after, path)!r}, expected {value!r}")
    for path in same:
        if at(after, path) != at(before, path):
            fails.append(f"{'.'.join(path)} changed: {at(after, path)!r}")
    if len(out_lines) != len(base_lines) + 1:
        fails.append(f"{len(out_lines)} lines, expected {len(base_lines) + 1}")
    changed = [line for line in out_lines if line not in base_lines]
    if len(changed) != len(want):
        fails.append(f"{len(changed)} lines differ from the base, expected {len(want)}: {changed}")
    for line in changed:
        if "# calibrated" not in line:
            fails.append(f"no note on '{line}'")
    if not any(line.strip().startswith("forgetting: 0.9995   # calibrated; ") for line in changed):
        fails.append("the table's forgetting line lost its comment")
    for f in fails:
        print("FAIL:", f)
    print("apply-fragment paths: " + ("FAILED" if fails else "ok"))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
