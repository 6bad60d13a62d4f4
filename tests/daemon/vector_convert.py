#!/usr/bin/python3
"""Converts a candump log into a Vector ASC or BLF file with python-can (its candump reader,
can.CanutilsLogReader, the one can.LogReader picks for a .log, whatever the file's name; into
can.ASCWriter or can.BLFWriter): the independent writer that tests/daemon/vector_logs.sh holds
tcestd's readers against. usage: vector_convert.py asc|blf IN.log OUT

Both formats keep the measurement start to the millisecond (ASC's `Begin Triggerblock` date,
BLF's SYSTEMTIME, both in local time) and every frame's time from it. The start here is the
millisecond at or before the first frame, as a Vector logger's measurement start precedes
its first frame, so that start plus offset is the candump log's time exactly.

python-can's BLFWriter takes each offset as int((time - start) * 1e9) from floats, and floats
of today's epoch are 238 ns apart: so the script hands it each frame's time as the offset in
microseconds (the candump log's resolution) from a start of 0, a tenth of a nanosecond late so
that int() does not truncate it to the nanosecond below, and puts the real start and stop in
the writer before it writes the file header.

ASCWriter writes the file's creation time in its `date` line; the script sets that clock to
the measurement start, so the same log always gives the same file."""
import datetime
import math
import sys

import can
import can.io.asc


def pin_asc_clock(start):
    """ASCWriter reads datetime.now() from its module for the `date` line."""

    class Clock(datetime.datetime):
        @classmethod
        def now(cls, tz=None):
            return datetime.datetime.fromtimestamp(start, tz)

    can.io.asc.datetime = Clock


def main():
    kind, src, dst = sys.argv[1:4]
    frames = list(can.CanutilsLogReader(src))
    if not frames:
        raise SystemExit(f"{src}: no frames")
    start = math.floor(frames[0].timestamp * 1000) / 1000
    if kind == "asc":
        pin_asc_clock(start)
        with can.ASCWriter(dst) as w:
            # The first event sets the writer's measurement start (its Triggerblock date).
            w.log_event("tcestd cross-check: measurement start", start)
            for m in frames:
                w.on_message_received(m)
    elif kind == "blf":
        with can.BLFWriter(dst) as w:
            w.start_timestamp = 0.0
            last = 0.0
            for m in frames:
                offset_us = round((m.timestamp - start) * 1e6)
                m.timestamp = offset_us / 1e6 + 1e-10
                last = m.timestamp
                w.on_message_received(m)
            w.start_timestamp = start
            w.stop_timestamp = start + last
    else:
        raise SystemExit("usage: vector_convert.py asc|blf IN.log OUT")
    print(f"{dst}: {len(frames)} frames from {src} by python-can {can.__version__}")


main()
