#!/usr/bin/python3
"""Every signal's layout of every DBC file named, as `tcestd dbc-dump --json` reads it, against
Debian's python3-canmatrix (run with /usr/bin/python3): start bit in DBC notation, length,
byte order, sign, factor and offset must agree exactly. Prints the figures; exits 1 on any
difference.

Where the two readers do not read the same signals, each case must be explained, or it is a
difference:
- a signal canmatrix reads and tcestd drops is named by a tcestd warning ("'X' is dropped");
- a BO_ line canmatrix refuses (it prints the line; an id above 0x7FF without the extended
  flag) is kept by tcestd; canmatrix then reads that message's SG_ lines into the message above
  it, and those are compared with tcestd's reading of them;
- an SG_ line canmatrix refuses is one tcestd reads with a warning at the same line.

usage: compare_canmatrix.py TCESTD FILE.dbc|FOLDER... (a folder: every *.dbc in it)"""
import ast
import collections
import contextlib
import io
import json
import logging
import os
import re
import subprocess
import sys

import canmatrix.formats

logging.disable(logging.CRITICAL)

INDEPENDENT = "VECTOR__INDEPENDENT_SIG_MSG"


def theirs(path):
    """({message: {signal: layout}}, the text of each line canmatrix refused)."""
    report = io.StringIO()
    with contextlib.redirect_stdout(report):
        dbs = canmatrix.formats.loadp(path)
    # It prints "error with line no: N" (N does not count every line) and then the line itself
    # as a bytes literal: the text is what identifies the line.
    refused = {ast.literal_eval(t).decode("latin-1").strip()
               for t in re.findall(r"^error with line no: \d+\n(b.*)$", report.getvalue(), re.M)}
    out = {}
    for db in dbs.values():
        for frame in db.frames:
            if frame.name == INDEPENDENT:
                continue
            out[frame.name] = {
                s.name: (s.get_startbit(bit_numbering=1), int(s.size),
                         "intel" if s.is_little_endian else "motorola", bool(s.is_signed),
                         float(s.factor), float(s.offset))
                for s in frame.signals}
    return out, refused


def ours(tcestd, path):
    """({message: {signal: layout}}, {line: [warning]})."""
    dump = subprocess.run([tcestd, "dbc-dump", "--json", path], check=True,
                          capture_output=True).stdout
    d = json.loads(dump)
    out = {m["name"]: {s["name"]: (s["start_bit"], s["length"], s["byte_order"], s["signed"],
                                   float(s["factor"]), float(s["offset"]))
                       for s in m["signals"]}
           for m in d["messages"]}
    warnings = collections.defaultdict(list)
    for w in d["warnings"]:
        warnings[w["line"]].append(w["message"])
    return out, warnings


def lines_of(path):
    """(line, text) of each BO_ by message name and of each SG_ by (message, signal)."""
    bo, sg = {}, {}
    current = None
    with open(path, "rb") as f:
        for n, raw in enumerate(f, 1):
            text = raw.decode("latin-1").strip()
            m = re.match(r"BO_\s+\d+\s+(\w+)\s*:", text)
            if m:
                current = m.group(1)
                bo.setdefault(current, (n, text))
                continue
            m = re.match(r"SG_\s+(\w+)", text)
            if m and current:
                sg.setdefault((current, m.group(1)), (n, text))
    return bo, sg


def main():
    tcestd, files = sys.argv[1], []
    for arg in sys.argv[2:]:
        if os.path.isdir(arg):
            files += sorted(os.path.join(arg, f) for f in os.listdir(arg) if f.endswith(".dbc"))
        else:
            files.append(arg)
    if not files:
        print("compare_canmatrix.py: no DBC files given")
        return 1
    count = collections.Counter()
    differences = []
    for path in files:
        name = path.rsplit("/", 1)[-1]
        mine, warnings = ours(tcestd, path)
        other, refused = theirs(path)
        bo_line, sg_line = lines_of(path)
        all_warnings = [w for ws in warnings.values() for w in ws]

        def compare(where, a, b):
            count["compared"] += 1
            if a != b:
                differences.append(f"{name}: {where}: tcestd {a} != canmatrix {b}")

        # Messages canmatrix refused: their signals, by name, as tcestd reads them.
        pool = collections.defaultdict(list)
        for msg, sigs in mine.items():
            if msg in other:
                continue
            if bo_line.get(msg, (0, None))[1] in refused:
                count["messages canmatrix refuses"] += 1
                for sig, layout in sigs.items():
                    pool[sig].append((msg, layout))
            else:
                differences.append(f"{name}: message {msg} only in tcestd")
        for msg, their_sigs in other.items():
            if msg not in mine:
                if not any(f"'{msg}'" in w for w in all_warnings):
                    differences.append(f"{name}: message {msg} only in canmatrix")
                continue
            my_sigs = mine[msg]
            for sig, layout in their_sigs.items():
                if sig in my_sigs:
                    compare(f"{msg}.{sig}", my_sigs[sig], layout)
                elif pool.get(sig):
                    owner, mine_layout = pool[sig].pop(0)
                    count["read by canmatrix into the message above"] += 1
                    compare(f"{owner}.{sig}", mine_layout, layout)
                elif any(f"'{sig}' is dropped" in w for w in all_warnings):
                    count["dropped by tcestd with a warning"] += 1
                else:
                    differences.append(f"{name}: {msg}.{sig} only in canmatrix")
            for sig in my_sigs:
                if sig in their_sigs:
                    continue
                line, text = sg_line.get((msg, sig), (0, None))
                if text in refused and warnings.get(line):
                    count["SG_ lines canmatrix refuses, read by tcestd with a warning"] += 1
                else:
                    differences.append(f"{name}: {msg}.{sig} only in tcestd")
        # SG_ lines of a refused message that canmatrix refused too: it has no layout of them.
        count["signals of refused messages canmatrix does not read"] += sum(
            len(v) for v in pool.values())
    for d in differences:
        print(d)
    details = ", ".join(f"{v} {k}" for k, v in sorted(count.items()) if k != "compared")
    print(f"canmatrix comparison: {len(files)} files, {count['compared']} signals compared, "
          f"{len(differences)} differences ({details})")
    return 1 if differences else 0


if __name__ == "__main__":
    sys.exit(main())
