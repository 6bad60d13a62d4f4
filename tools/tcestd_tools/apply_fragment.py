"""Write the values of a `tcestd calibrate` fragment into a copy of a vehicle configuration.

usage: tools/apply-fragment BASE.yaml FRAGMENT.yaml OUT.yaml

A configuration takes a calibration as a layer (docs/configuration.md "Layers": the fragment
names its base and lies over it); this tool writes the same values into one file instead, to
compare the two (tests/daemon/calibration_layers.sh replays both).

Every value of the fragment below a section (a number, a bare word such as an input model, a
flow list) replaces the value of the key at the same section path in BASE, on that key's own
line: the rest of BASE, its comments included, stays as it is, and the line's comment becomes
"# calibrated; " and the comment it had. The fragment's top-level keys (schema_version, base)
and its provenance are not values of the vehicle; refused parameters are comment lines in the
fragment and leave BASE's value alone. A fragment key BASE does not have is written after the
fragment's previous key of the same section (a key the base leaves to its default, such as the
speed's own stiffness pair); one with no such key before it is an error.
"""
import sys

from . import yaml_keys

NOTE = "calibrated"


def fragment_values(text):
    """(path, value as written) of each value a fragment sets, in its order."""
    return [(e.path, yaml_keys.value_text(text, e)) for e in yaml_keys.entries(text)
            if len(e.path) >= 2 and e.path[0] != "provenance" and e.is_leaf()]


def apply(base_text, values, where="the base"):
    """`base_text` with each (path, value) written in, in order (see the module's text)."""
    prev = None
    for path, value in values:
        if yaml_keys.entry(base_text, path) is not None:
            base_text = yaml_keys.set_value(base_text, path, value, note=NOTE)
        elif prev is not None and prev[:-1] == path[:-1]:
            base_text = yaml_keys.insert_after(base_text, prev, path[-1], value, note=NOTE)
        else:
            sys.exit(f"apply-fragment: no key '{'.'.join(str(p) for p in path)}' in {where}")
        prev = path
    return base_text


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    base, frag, out = sys.argv[1:4]
    values = fragment_values(open(frag).read())
    text = apply(open(base).read(), values, base)
    open(out, "w").write(text)
    print(f"apply-fragment: {len(values)} values from {frag} into {out}")
