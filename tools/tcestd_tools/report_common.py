"""What the parts of tools/report share: its log line, running a command, number formatting,
CSV reading and the scenario copies its drives come from."""
import csv
import math
import os
import time

from . import common, yaml_keys
from .common import SCENARIOS as SCEN


def log(msg):
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


def run(cmd, **kw):
    return common.run("report", cmd, **kw)


def fmt(v, f="%.2f"):
    return f % v if v is not None and math.isfinite(v) else "–"


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def scenario_copy(name, dst, repl):
    """A shipped scenario with top-level `key: value` entries replaced, or appended where it
    lacks them (quick mode, memory)."""
    text = open(os.path.join(SCEN, name + ".yaml")).read()
    for k, v in repl.items():
        if yaml_keys.entry(text, (k,)) is not None:
            text = yaml_keys.set_value(text, (k,), str(v))
        else:
            text = text.rstrip("\n") + f"\n{k}: {v}\n"
    open(dst, "w").write(text)
    return dst
