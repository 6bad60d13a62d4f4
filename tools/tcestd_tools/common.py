"""What every tool of tools/ shares: the tree's root, number parsing, the built binaries and
running a command."""
import math
import os
import subprocess
import sys

import yaml

from . import yaml_keys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENARIOS = os.path.join(ROOT, "tools/tcsim/scenarios")
EXAMPLE = os.path.join(ROOT, "config/examples/example_4wd.yaml")
CALIBRATED = os.path.join(ROOT, "config/examples/example_4wd_calibrated.yaml")

# Each binary below a build folder.
BINARIES = {"tcsim": "tools/tcsim/tcsim", "tcestd": "daemon/tcestd",
            "bench_pipeline": "bench/bench_pipeline", "gendrive": "tools/gendrive/tcestd-gendrive"}


def num(s):
    """A finite float from a CSV cell or text, None for an empty, non-numeric or non-finite one."""
    try:
        v = float(s)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def default_build():
    return os.path.join(ROOT, "build")


def binary(name, build=None):
    """The path of a built binary (BINARIES) below `build` (default: this tree's build/)."""
    return os.path.join(build or default_build(), BINARIES[name])


def binaries(build=None):
    return {name: binary(name, build) for name in BINARIES}


def require(tool, paths):
    """Exit with a message naming `tool` unless every path is an executable."""
    for p in paths:
        if not os.access(p, os.X_OK):
            sys.exit(f"{tool}: {p} is not an executable (build it, or pass its path)")


def run(tool, cmd, **kw):
    """Run cmd, its output captured as text; exit naming `tool` with the output's tail when it
    fails. Returns its standard output."""
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"{tool}: {' '.join(cmd)} failed ({r.returncode}):\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return r.stdout


def absolute_dbc(text, config_path):
    """A configuration's text with its top-level `dbc:` path made absolute (for a copy written
    elsewhere): the path is relative to the configuration's own folder."""
    e = yaml_keys.entry(text, ("dbc",))
    if e is None or not isinstance(e.value, yaml.ScalarNode):
        return text
    rel = yaml_keys.value_text(text, e)
    return yaml_keys.set_value(text, ("dbc",), os.path.join(os.path.dirname(os.path.abspath(config_path)), rel))


def shown_path(path, placeholder):
    """A path as a document may print it: relative to the tree where it lies inside it, else
    the placeholder (BUILD, DIR, FILE): never a path of the machine that ran the tool."""
    rel = os.path.relpath(os.path.abspath(path), ROOT)
    return placeholder if rel == ".." or rel.startswith("../") else rel


def shown_command(tool, argv, path_options):
    """`tool` and its arguments as a document may print them: the value of each option in
    path_options ({"--work": "DIR", ...}) through shown_path."""
    out, i = [tool], 0
    while i < len(argv):
        arg = argv[i]
        opt, eq, value = arg.partition("=")
        if opt in path_options and eq:
            out.append(f"{opt}={shown_path(value, path_options[opt])}")
        elif arg in path_options and i + 1 < len(argv):
            out += [arg, shown_path(argv[i + 1], path_options[arg])]
            i += 1
        else:
            out.append(arg)
        i += 1
    return " ".join(out)
