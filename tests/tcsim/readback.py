#!/usr/bin/python3
"""Print every frame of a candump log as python-can's CanutilsLogReader reads it, in the
format tcsim_logdump prints the project's reader's view: `seconds.micros id ext len hex`.
Debian's python3-can (run with /usr/bin/python3) is the independent reader."""
import sys

import can


def main(path):
    n = 0
    for msg in can.CanutilsLogReader(path):
        if msg.is_error_frame:
            continue
        data = bytes(msg.data).hex().upper()
        print(f"{msg.timestamp:.6f} {msg.arbitration_id:X} {int(msg.is_extended_id)} {msg.dlc} {data}")
        n += 1
    return 0 if n else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
