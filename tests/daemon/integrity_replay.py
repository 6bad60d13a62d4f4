#!/usr/bin/python3
"""Message integrity in replay (docs/configuration.md "Message integrity").

The demo drive is rewritten with a rolling counter and a checksum in two messages, computed
here from the algorithms' definitions (not by tcestd's code): VEH_DYNAMICS (0x0C0) carries a
4-bit counter in bits 52-55 and a CRC-8 SAE J1850 over its data ID 0x00C0 and bytes 0-6 in
byte 7; ENGINE (0x1A0) a counter in bits 40-43 and Toyota's kind of sum, 0x5A + identifier +
length + bytes 0-6, in byte 7. A configuration layered over the example declares them. Then:

- clean: the protected drive replays exactly as the plain drive does without the checks;
- freeze: VEH_DYNAMICS repeats one frame for 2 s (a frozen ECU): accel_x goes stale at its
  50 ms timeout, not later, and stays stale to the end of the freeze; without the checks it
  would stay valid throughout;
- flip: 1 % of the frames of both messages have one bit flipped: each is counted as a failed
  checksum, and the outputs are byte for byte those of the drive with those frames deleted,
  so none of them reached an estimator;
- drop: 1 % of their frames are deleted: each is counted as lost.

usage: integrity_replay.py TCESTD SOURCE_DIR
"""
import os
import random
import re
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True  # nothing written into the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from crc_reference import crc8_sae_j1850  # noqa: E402

TCESTD, SRC = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
EXAMPLE = os.path.join(SRC, "config/examples/example_4wd.yaml")
DEMO = os.path.join(SRC, "data/drives/demo.log")
VEH, ENG = 0x0C0, 0x1A0
ACCEL_X_BIT = 4  # stale_inputs bit of accel_x (estimators/inputs.hpp)
ACCEL_TIMEOUT_S = 0.050  # inputs.accel_x.timeout_ms of the example
TICK_S = 0.010

LAYER = f"""schema_version: 1
base: {EXAMPLE}
integrity:
  - message: VEH_DYNAMICS
    counter: {{start_bit: 52, length: 4}}
    checksum: {{algorithm: crc8_sae_j1850, start_bit: 56, length: 8, data_id: 0x00C0}}
  - message: ENGINE
    counter: {{start_bit: 40, length: 4}}
    checksum: {{algorithm: sum, start_bit: 56, length: 8, init: 0x5A,
               include_id: true, include_length: true}}
"""


def protect(ident, payload, counter):
    d = bytearray(payload)
    if ident == VEH:
        d[6] = (d[6] & 0x0F) | (counter << 4)
        d[7] = crc8_sae_j1850(bytes([0xC0, 0x00]) + bytes(d[:7]))
    else:
        d[5] = (d[5] & 0xF0) | counter
        d[7] = (0x5A + (ident & 0xFF) + (ident >> 8) + len(d) + sum(d[:7])) & 0xFF
    return bytes(d)


LINE = re.compile(r"^\((\d+)\.(\d+)\) (\S+) ([0-9A-F]+)#([0-9A-F]*)$")


def read_log(path):
    frames = []
    for line in open(path):
        m = LINE.match(line.strip())
        assert m, line
        frames.append([m.group(1) + "." + m.group(2), m.group(3), int(m.group(4), 16),
                       bytes.fromhex(m.group(5))])
    return frames


def write_log(path, frames):
    with open(path, "w") as f:
        for t, iface, ident, data in frames:
            f.write(f"({t}) {iface} {ident:03X}#{data.hex().upper()}\n")


def replay(work, name, log, cfg):
    csv = os.path.join(work, name + ".csv")
    run = subprocess.run([TCESTD, "replay", log, "-c", cfg, "--csv", csv],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return open(csv).read(), run.stdout


def integrity_row(summary, message):
    m = re.search(r"^\s+" + message + r"\s+(\d+)\s+(\d+)\s+(\d+)\s+"
                  r"(\d+)\s+(\d+)\s+(\d+)\s+(\d+)$", summary, re.M)
    assert m, summary
    keys = ("checked", "checksum", "counter", "bad_len", "repeated", "jumped", "lost")
    return dict(zip(keys, map(int, m.groups())))


def stale_accel(csv):
    rows = csv.splitlines()
    head = rows[0].split(",")
    ti, si = head.index("t_s"), head.index("stale_inputs")
    return [(float(r.split(",")[ti]), int(r.split(",")[si]) >> ACCEL_X_BIT & 1) for r in rows[1:]]


def main():
    plain = read_log(DEMO)
    counters = {VEH: 0, ENG: 0}
    protected = []
    for t, iface, ident, data in plain:
        if ident in counters:
            data = protect(ident, data, counters[ident])
            counters[ident] = (counters[ident] + 1) % 16
        protected.append([t, iface, ident, data])
    checked = [i for i, f in enumerate(protected) if f[2] in counters]
    n_veh = sum(1 for f in protected if f[2] == VEH)
    n_eng = len(checked) - n_veh

    with tempfile.TemporaryDirectory() as work:
        cfg = os.path.join(work, "protected.yaml")
        open(cfg, "w").write(LAYER)

        def log_of(name, frames):
            p = os.path.join(work, name + ".log")
            write_log(p, frames)
            return p

        # Clean: the checks change nothing on a healthy bus, and every frame is checked.
        base_csv, _ = replay(work, "plain", DEMO, EXAMPLE)
        clean_csv, out = replay(work, "clean", log_of("clean", protected), cfg)
        assert clean_csv == base_csv, "the protected drive replays differently"
        for msg, n in (("VEH_DYNAMICS", n_veh), ("ENGINE", n_eng)):
            row = integrity_row(out, msg)
            assert row == dict(checked=n, checksum=0, counter=0, bad_len=0, repeated=0,
                               jumped=0, lost=0), (msg, row)
        print(f"clean: {n_veh} VEH_DYNAMICS and {n_eng} ENGINE frames checked, none refused; "
              "outputs identical to the plain drive's")

        # Freeze: VEH_DYNAMICS repeats its frame of t0 for 2 s.
        veh = [i for i, f in enumerate(protected) if f[2] == VEH]
        t_first = float(protected[0][0])
        i0 = next(i for i in veh if float(protected[i][0]) - t_first >= 20.0)
        t0 = float(protected[i0][0])
        frozen = [list(f) for f in protected]
        repeats = 0
        for i in veh:
            t = float(frozen[i][0])
            if t0 < t <= t0 + 2.0:
                frozen[i][3] = protected[i0][3]
                repeats += 1
                t_last = t
        frozen_log = log_of("frozen", frozen)
        freeze_csv, out = replay(work, "freeze", frozen_log, cfg)
        row = integrity_row(out, "VEH_DYNAMICS")
        assert row["repeated"] == repeats and row["checksum"] == 0, row
        # The first frame after the freeze continues the sender's counter: a jump.
        assert row["jumped"] == 1, row
        ticks = stale_accel(freeze_csv)
        before = [s for t, s in ticks if t0 - 1.0 < t <= t0]
        assert before and not any(before), "accel_x stale before the freeze"
        first_stale = next(t for t, s in ticks if t > t0 and s)
        assert t0 + ACCEL_TIMEOUT_S < first_stale <= t0 + ACCEL_TIMEOUT_S + TICK_S + 1e-9, (
            t0, first_stale)
        during = [s for t, s in ticks if first_stale <= t <= t_last]
        assert all(during), "accel_x valid again during the freeze"
        after = [s for t, s in ticks if t_last + 2 * TICK_S < t < t_last + 0.5]
        assert after and not any(after), "accel_x still stale after the freeze"
        unchecked_csv, _ = replay(work, "freeze-unchecked", frozen_log, EXAMPLE)
        assert not any(s for t, s in stale_accel(unchecked_csv) if t0 < t <= t_last), (
            "without the checks the frozen frames would have kept accel_x fresh")
        print(f"freeze: {repeats} repeated frames from t0 = {t0 - t_first:.3f} s; accel_x "
              f"stale from {first_stale - t0:.3f} s after t0 (timeout {ACCEL_TIMEOUT_S} s) to "
              f"the end of the freeze; fresh throughout without the checks")

        # Flip: 1 % of the checked frames get one bit flipped; the same frames deleted instead.
        rng = random.Random(1)
        picked = sorted(rng.sample(checked, len(checked) // 100))
        flipped = [list(f) for f in protected]
        for i in picked:
            d = bytearray(flipped[i][3])
            bit = rng.randrange(64)
            d[bit // 8] ^= 1 << (bit % 8)
            flipped[i][3] = bytes(d)
        pset = set(picked)
        deleted = [f for i, f in enumerate(protected) if i not in pset]
        flip_csv, out = replay(work, "flip", log_of("flip", flipped), cfg)
        del_csv, out_del = replay(work, "deleted", log_of("deleted", deleted), cfg)
        n_flip_veh = sum(1 for i in picked if protected[i][2] == VEH)
        for msg, n in (("VEH_DYNAMICS", n_flip_veh), ("ENGINE", len(picked) - n_flip_veh)):
            row = integrity_row(out, msg)
            assert row["checksum"] == n and row["repeated"] == 0, (msg, row, n)
        assert flip_csv == del_csv, "a frame with a flipped bit reached an estimator"
        assert flip_csv != clean_csv, "the flipped frames changed nothing at all"
        print(f"flip: {len(picked)} frames with one bit flipped, each a failed checksum; "
              "outputs identical to the drive without those frames")

        # Drop: the deleted drive's counts, frames apart from each other.
        for msg, ident in (("VEH_DYNAMICS", VEH), ("ENGINE", ENG)):
            gone = [i for i in picked if protected[i][2] == ident]
            row = integrity_row(out_del, msg)
            # Two deletions in a row of one message are one jump of two.
            sequence = [i for i in checked if protected[i][2] == ident]
            pos = {i: k for k, i in enumerate(sequence)}
            runs = sum(1 for i in gone if pos[i] == 0 or sequence[pos[i] - 1] not in pset)
            assert row["lost"] == len(gone) and row["jumped"] == runs, (msg, row, len(gone), runs)
        print(f"drop: {len(picked)} frames deleted, each counted lost")


main()
