#!/usr/bin/python3
"""Writes the seeds of fuzz_asc_log and fuzz_blf_log with python-can's ASCWriter and
BLFWriter: the first frames of the golden drive, and one frame of each kind (extended,
remote, CAN FD with BRS and ESI, error). usage: make_vector_seeds.py SOURCE_DIR"""
import os
import sys

import can

src = sys.argv[1]
corpus = os.path.join(src, "tests", "fuzz", "corpus")
drive = list(can.LogReader(os.path.join(src, "tests", "data", "golden", "short.log")))[:40]
t = 1765000000.0
kinds = [
    can.Message(timestamp=t + 0.001, arbitration_id=0x1ABCDEF0, is_extended_id=True, data=b"\x01\x02"),
    can.Message(timestamp=t + 0.002, arbitration_id=0x123, is_extended_id=False, is_remote_frame=True, dlc=4),
    can.Message(timestamp=t + 0.003, arbitration_id=0x456, is_extended_id=False, is_fd=True,
                bitrate_switch=True, error_state_indicator=True, data=bytes(range(12))),
    can.Message(timestamp=t + 0.004, arbitration_id=0x4, is_error_frame=True, data=b"\x00\x04" + bytes(6)),
    can.Message(timestamp=t + 0.005, arbitration_id=0x7FF, is_extended_id=False, data=bytes(8), channel=1),
]
for name, msgs in (("drive", drive), ("kinds", kinds)):
    for kind, writer in (("asc", can.ASCWriter), ("blf", can.BLFWriter)):
        os.makedirs(os.path.join(corpus, f"{kind}_log"), exist_ok=True)
        path = os.path.join(corpus, f"{kind}_log", f"{name}.{kind}")
        with writer(path) as w:
            for m in msgs:
                w.on_message_received(m)
        print(path, os.path.getsize(path))
