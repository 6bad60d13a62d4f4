#!/usr/bin/python3
"""Independent reader check: python3-can's CanutilsLogReader reads tcestd's candump output
and the input drive frame for frame, with the same identifiers, lengths and payloads as the
line text says (parsed here by a regular expression of our own, not by tcestd)."""
import re
import sys

import can

LINE = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-F]{3}|[0-9A-F]{8})#([0-9A-F]*)$")


def check(path):
    expected = []
    with open(path) as f:
        for line in f:
            m = LINE.match(line.rstrip("\n"))
            if not m:
                raise SystemExit(f"{path}: line not in candump -l form: {line!r}")
            expected.append((int(m.group(4), 16), len(m.group(4)) == 8, bytes.fromhex(m.group(5)),
                             int(m.group(1)) + int(m.group(2)) / 1e6))
    got = list(can.CanutilsLogReader(path))
    if len(got) != len(expected):
        raise SystemExit(f"{path}: python-can read {len(got)} frames, file has {len(expected)}")
    for k, (msg, (cid, ext, data, ts)) in enumerate(zip(got, expected)):
        if (msg.arbitration_id, msg.is_extended_id, bytes(msg.data)) != (cid, ext, data):
            raise SystemExit(f"{path}: frame {k + 1} differs: {msg} vs {cid:X} {data.hex()}")
        if abs(msg.timestamp - ts) > 1e-6:
            raise SystemExit(f"{path}: frame {k + 1} time {msg.timestamp} vs {ts}")
    print(f"{path}: {len(got)} frames read identically by python-can")


for p in sys.argv[1:]:
    check(p)
