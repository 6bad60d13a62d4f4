#!/usr/bin/python3
"""Outputs on an integrator's DBC (docs/outputs.md "Outputs on the integrator's DBC").

tests/data/integrator/gateway.yaml places the example vehicle's estimates in the messages of
tests/data/integrator/gateway.dbc: other identifiers (one extended), Motorola and Intel
signals, a 6-byte message, other scalings, periods of 20, 40, 100 ms and one message sent on
change, a CRC-8 SAE J1850 with a data ID and a CRC-8H2F with a data-ID list, each with its
counter. The demo drive is replayed with it, and the frames written are read back by
python3-can and decoded by python3-canmatrix from the fixture DBC (not by tcestd):

- only the four messages are sent, each at its period (the on-change one: never more often
  than its minimum interval, never less often than its period, and between the two only
  when its content changed);
- the counters count 0, 1, ... and wrap at their declared value; every CRC matches the CRC
  computed here from its definition (tests/support/crc_reference.py);
- every decoded value is the CSV's value of that tick within half a step of its signal, a
  validity signal is 1 exactly where the CSV has a value, and a value the CSV has as `nan`
  is the signal's not-available raw value;
- `tcestd dbc -c` prints the fixture's messages with the same layouts, as canmatrix reads
  both;
- configurations that cannot work are refused at file:line:col with exit 2: a signal that
  cannot carry its quantity's range or resolution, an unknown quantity, a counter on a
  mapped signal's bits, a period that is not a whole number of ticks, a bus load above the
  limit.

usage: output_mapping.py TCESTD SOURCE_DIR
"""
import csv
import io
import math
import os
import subprocess
import sys
import tempfile

import can
import canmatrix.formats

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from crc_reference import crc8_h2f, crc8_sae_j1850  # noqa: E402

TCESTD, SRC = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
FIX = os.path.join(SRC, "tests/data/integrator")
CFG = os.path.join(FIX, "gateway.yaml")
DBC = os.path.join(FIX, "gateway.dbc")
DEMO = os.path.join(SRC, "data/drives/demo.log")
TICK = 0.010
P2_IDS = [0x10, 0x13, 0x16, 0x19, 0x1C, 0x1F, 0x22, 0x25, 0x28, 0x2B, 0x2E, 0x31, 0x34, 0x37,
          0x3A, 0x3D]
failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL:", msg)


def load_db(path):
    dbs = canmatrix.formats.loadp(path)
    return next(iter(dbs.values()))


def frame_of(db, arb_id, ext):
    for f in db.frames:
        if f.arbitration_id.id == arb_id and f.arbitration_id.extended == ext:
            return f
    return None


with tempfile.TemporaryDirectory() as tmp:
    out_log, out_csv = os.path.join(tmp, "gw.log"), os.path.join(tmp, "gw.csv")
    r = subprocess.run([TCESTD, "check-config", CFG], capture_output=True, text=True)
    if r.returncode != 0 or "bus load" not in r.stdout:
        fail(f"check-config of the fixture: rc {r.returncode}: {r.stdout} {r.stderr}")
    r = subprocess.run([TCESTD, "replay", DEMO, "-c", CFG, "--out", out_log, "--csv", out_csv,
                        "--quiet"], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"replay failed: {r.stderr}")
    rows = {}
    with open(out_csv) as f:
        for row in csv.DictReader(f):
            rows[round(float(row["t_s"]) * 100)] = row
    db = load_db(DBC)
    frames = list(can.CanutilsLogReader(out_log))
    by_id = {}
    for m in frames:
        by_id.setdefault((m.arbitration_id, m.is_extended_id), []).append(m)
    expected_ids = {(0x3E1, False), (0x18FF1234, True), (0x3E3, False), (0x3E5, False)}
    if set(by_id) != expected_ids:
        fail(f"identifiers sent {sorted(by_id)} != {sorted(expected_ids)}")
    ticks = len(rows)

    # Periods, in ticks.
    def tick_of(m):
        return round(m.timestamp * 100)

    for key, period in (((0x3E1, False), 2), ((0x18FF1234, True), 10), ((0x3E3, False), 4)):
        t = [tick_of(m) for m in by_id.get(key, [])]
        gaps = {b - a for a, b in zip(t, t[1:])}
        if gaps != {period}:
            fail(f"{key[0]:X}: gaps {sorted(gaps)[:5]} ticks, expected every {period}")
        if abs(len(t) - ticks / period) > 1:
            fail(f"{key[0]:X}: {len(t)} frames over {ticks} ticks, expected every {period}")
    health = by_id.get((0x3E5, False), [])
    changed_sends = 0
    for a, b in zip(health, health[1:]):
        gap = tick_of(b) - tick_of(a)
        if gap < 5 or gap > 50:
            fail(f"3E5 sent {gap} ticks after the last (expected 5..50)")
        if gap < 50:
            changed_sends += 1
            if bytes(a.data) == bytes(b.data):
                fail(f"3E5 at {b.timestamp}: sent before its period with unchanged content")
    if changed_sends == 0:
        fail("3E5 was never sent on a change (only heartbeats)")

    # Counters and CRCs.
    def check_seal(key, counter_sig, crc_sig, wrap, crc_of):
        fr = frame_of(db, key[0], key[1])
        expect = 0
        for m in by_id.get(key, []):
            data = bytes(m.data)
            dec = fr.decode(data)
            c, crc = dec[counter_sig].raw_value, dec[crc_sig].raw_value
            if c != expect:
                fail(f"{key[0]:X} at {m.timestamp}: counter {c}, expected {expect}")
                return
            expect = 0 if c == wrap else c + 1
            if crc != crc_of(data, c):
                fail(f"{key[0]:X} at {m.timestamp}: CRC {crc:#x} != {crc_of(data, c):#x}")
                return

    check_seal((0x3E1, False), "GwTorqueCounter", "GwTorqueCrc", 14,
               lambda d, c: crc8_sae_j1850(bytes([0xA1, 0x01]) + d[0:7]))
    check_seal((0x18FF1234, True), "GwClutchCounter", "GwClutchCrc", 15,
               lambda d, c: crc8_h2f(d[0:7] + bytes([P2_IDS[c]])))

    # Values against the CSV of the same tick.
    mapping = {
        "GwClutchTorque": ("t_f_nm", None), "GwClutchTorqueSd": ("t_f_sd_nm", None),
        "GwClutchTorqueValid": ("t_f_nm", "valid"), "GwRearTorque": ("t_r_nm", None),
        "GwTouchpoint": ("x_ct_mm", None), "GwTouchpointValid": ("x_ct_mm", "valid"),
        "GwClutchState": ("clutch_state", None), "GwFrictionCoeff": ("mu_c", None),
        "GwMuTable": ("mu_table", None), "GwTableTorque": ("t_c_table_nm", None),
        "GwVehicleSpeed": ("v_mps", None), "GwSlipSpeed": ("slip_rpm", None),
        "GwRadiusFront": ("r_ef_m", None), "GwValidBits": ("valid_bits", None),
        "GwStatusBits": ("status_bits", None), "GwBadFrames": ("valid_bits", "zero"),
    }
    checked = {k: 0 for k in mapping}
    nan_checked = 0
    for m in frames:
        fr = frame_of(db, m.arbitration_id, m.is_extended_id)
        row = rows.get(tick_of(m))
        if fr is None or row is None:
            fail(f"frame {m} has no DBC message or no CSV row")
            continue
        data = bytes(m.data)
        if len(data) != fr.size:
            fail(f"{fr.name}: {len(data)} bytes, the DBC says {fr.size}")
        decoded = fr.decode(data)
        for sig in fr.signals:
            if sig.name not in mapping:
                continue
            col, kind = mapping[sig.name]
            csv_v = float(row[col]) if row[col] != "nan" else math.nan
            phys = float(decoded[sig.name].phys_value)
            step = float(sig.factor)
            if kind == "valid":
                if phys != (0.0 if math.isnan(csv_v) else 1.0):
                    fail(f"{fr.name}.{sig.name} at {m.timestamp}: {phys} for CSV {row[col]}")
            elif kind == "zero":
                if phys != 0.0:
                    fail(f"{fr.name}.{sig.name}: {phys}, the drive has no bad frame")
            elif math.isnan(csv_v):
                raw = decoded[sig.name].raw_value
                na = -(1 << (sig.size - 1)) if sig.is_signed else (1 << sig.size) - 1
                if raw != na:
                    fail(f"{fr.name}.{sig.name} at {m.timestamp}: raw {raw:#x} for nan, "
                         f"expected not-available {na:#x}")
                nan_checked += 1
            else:
                hi = float(sig.max) if sig.max is not None else math.inf
                lo = float(sig.min) if sig.min is not None else -math.inf
                target = min(max(csv_v, lo), hi)
                # The CSV has fewer decimals than some signals' steps: allow its rounding too.
                tol = step / 2 + 10 ** -(len(row[col].split(".")[1]) if "." in row[col] else 0)
                if abs(phys - target) > tol + 1e-9:
                    fail(f"{fr.name}.{sig.name} at {m.timestamp}: {phys} vs CSV {row[col]}")
            checked[sig.name] += 1
    for k, n in checked.items():
        if n == 0:
            fail(f"signal {k} never checked")
    if nan_checked == 0:
        fail("no not-available value checked")

    # tcestd dbc -c prints the fixture's messages, as canmatrix reads both.
    printed = os.path.join(tmp, "printed.dbc")
    r = subprocess.run([TCESTD, "dbc", "-c", CFG], capture_output=True, text=True)
    with open(printed, "w") as f:
        f.write(r.stdout)
    pdb = load_db(printed)
    for fr in db.frames:
        pf = frame_of(pdb, fr.arbitration_id.id, fr.arbitration_id.extended)
        if pf is None:
            fail(f"tcestd dbc lacks {fr.name}")
            continue
        for sig in fr.signals:
            ps = pf.signal_by_name(sig.name)
            a = (sig.start_bit, sig.size, sig.is_little_endian, sig.is_signed, float(sig.factor),
                 float(sig.offset))
            b = None if ps is None else (ps.start_bit, ps.size, ps.is_little_endian,
                                         ps.is_signed, float(ps.factor), float(ps.offset))
            if a != b:
                fail(f"tcestd dbc: {fr.name}.{sig.name} {b} != fixture {a}")
    if "Rolling counter" not in r.stdout or "crc8_h2f" not in r.stdout:
        fail("tcestd dbc does not say how the counter and the CRC are filled")

    # Refusals, each at the line and column of the offending text.
    base_text = open(CFG).read()
    base_text = base_text.replace("base: ../../../config/examples/example_4wd.yaml",
                                  f"base: {SRC}/config/examples/example_4wd.yaml")
    base_text = base_text.replace("dbc: [../../../config/examples/example_4wd.dbc, gateway.dbc]",
                                  f"dbc: [{SRC}/config/examples/example_4wd.dbc, {DBC}]")
    base_text = base_text.replace("  dbc: gateway.dbc", f"  dbc: {DBC}")
    cases = [
        ("GwClutchTorqueSd: TcTorqueFrontSd", "GwClutchTorqueSd: TcTorqueFront", "TcTorqueFront",
         "cannot carry 'TcTorqueFront'"),
        ("GwFrictionCoeff: TcFrictionCoeff", "GwFrictionCoeff: TcTouchpoint", "TcTouchpoint",
         "cannot carry 'TcTouchpoint'"),
        ("GwMuTable: TcMuTable", "GwMuTable: TcMuTabel", "TcMuTabel", "unknown quantity"),
        ("counter: {signal: GwTorqueCounter, wrap: 14}", "counter: {signal: GwRearTorque}",
         "{signal: GwRearTorque}", "overlaps signal 'GwRearTorque'"),
        ("period_ms: 40 ", "period_ms: 45 ", "45", "whole number of ticks"),
        ("      period_ms: 500", "      period_ms: 30", "30", "must not be below its 'min_interval_ms'"),
        # At the first of the keys that set the load: the fixture's bitrate.
        ("bus_load_limit_percent: 10", "bus_load_limit_percent: 1", "500000",
         "bus_load_limit_percent", "bitrate: 500000"),
    ]
    for old, new, at, want, *anchor in cases:
        if old not in base_text:
            fail(f"fixture lacks {old!r}")
            continue
        text = base_text.replace(old, new, 1)
        path = os.path.join(tmp, "bad.yaml")
        with open(path, "w") as f:
            f.write(text)
        r = subprocess.run([TCESTD, "check-config", path], capture_output=True, text=True)
        if r.returncode != 2 or want not in r.stderr:
            fail(f"{new!r}: rc {r.returncode}, stderr {r.stderr.strip()!r}, expected {want!r}")
            continue
        where = anchor[0] if anchor else new
        line_no = next(i + 1 for i, ln in enumerate(text.splitlines()) if where in ln)
        line = text.splitlines()[line_no - 1]
        col = line.index(at, line.index(where)) + 1
        if f"{path}:{line_no}:{col}: " not in r.stderr:
            fail(f"{new!r}: expected at {path}:{line_no}:{col}, got {r.stderr.strip()!r}")
        r2 = subprocess.run([TCESTD, "replay", DEMO, "-c", path, "--quiet"], capture_output=True)
        if r2.returncode != 2:
            fail(f"{new!r}: replay ran with the refused configuration (rc {r2.returncode})")

    # tcestd's own layout with periods of its own: TCESTD_FRICTION every 100 ms, TCESTD_HEALTH
    # on change; the others every tick, as without the list.
    own = os.path.join(tmp, "own.yaml")
    with open(own, "w") as f:
        f.write(f"""schema_version: 1
base: {SRC}/config/examples/example_4wd.yaml
outputs:
  messages:
    - {{message: TCESTD_FRICTION, period_ms: 100}}
    - {{message: TCESTD_HEALTH, on_change: true, min_interval_ms: 20}}
""")
    own_log = os.path.join(tmp, "own.log")
    r = subprocess.run([TCESTD, "replay", DEMO, "-c", own, "--out", own_log, "--quiet"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"replay with own periods: {r.stderr}")
    else:
        count = {}
        for m in can.CanutilsLogReader(own_log):
            count[m.arbitration_id] = count.get(m.arbitration_id, 0) + 1
        for arb in (0x6A0, 0x6A1, 0x6A2, 0x6A4):
            if count.get(arb) != ticks:
                fail(f"own layout: {arb:X} sent {count.get(arb)} times over {ticks} ticks")
        if abs(count.get(0x6A5, 0) - ticks / 10) > 1:
            fail(f"own layout: TCESTD_FRICTION sent {count.get(0x6A5)} times, expected every 10")
        # The HEALTH frame holds the tick counter, which changes every tick: on change at a
        # minimum interval of 2 ticks, it goes out every second tick.
        if abs(count.get(0x6A3, 0) - ticks / 2) > 1:
            fail(f"own layout: TCESTD_HEALTH sent {count.get(0x6A3)} times, expected every 2")
    r = subprocess.run([TCESTD, "dbc", "-c", own], capture_output=True, text=True)
    if 'BA_ "GenMsgCycleTime" BO_ 1701 100;' not in r.stdout:
        fail("tcestd dbc does not give TCESTD_FRICTION's 100 ms")

    # tcestd's own frames protected (outputs.protection): the same identifiers, every
    # quantity in 52 bits, a counter in bits 52-55 and a CRC-8 SAE J1850 over the frame's own
    # data ID (0x6A0 + k) and bytes 0-6 in byte 7. Decoded by canmatrix from `tcestd dbc`'s
    # print, as a receiver would; the CSV is unchanged by the layout.
    prot = os.path.join(tmp, "prot.yaml")
    with open(prot, "w") as f:
        f.write(f"""schema_version: 1
base: {SRC}/config/examples/example_4wd.yaml
outputs:
  protection: {{algorithm: crc8_sae_j1850, data_id: 0x6A0, wrap: 14}}
  messages:
    - {{message: TCESTD_FRICTION, period_ms: 100}}
""")
    prot_log, prot_csv = os.path.join(tmp, "prot.log"), os.path.join(tmp, "prot.csv")
    r = subprocess.run([TCESTD, "replay", DEMO, "-c", prot, "--out", prot_log, "--csv",
                        prot_csv, "--quiet"], capture_output=True, text=True)
    prot_checked = 0
    if r.returncode != 0:
        fail(f"replay with protection: {r.stderr}")
    else:
        if open(prot_csv).read() != open(out_csv).read():
            fail("the protected layout changed the CSV")
        printed = os.path.join(tmp, "prot.dbc")
        with open(printed, "w") as f:
            f.write(subprocess.run([TCESTD, "dbc", "-c", prot], capture_output=True,
                                   text=True).stdout)
        pdb = load_db(printed)
        column = {"TcTorqueFront": "t_f_nm", "TcTorqueFrontSd": "t_f_sd_nm",
                  "TcTorqueRear": "t_r_nm", "TcTorqueTransOut": "t_to_nm",
                  "TcVehicleSpeed": "v_mps", "TcRadiusFront": "r_ef_m", "TcRadiusRear": "r_er_m",
                  "TcSlipSpeed": "slip_rpm", "TcTouchpoint": "x_ct_mm",
                  "TcTouchpointOffset": "x_0_mm", "TcFrictionCoeff": "mu_c",
                  "TcClutchState": "clutch_state", "TcTouchpointFlags": "tp_flags",
                  "TcValidBits": "valid_bits", "TcStatusBits": "status_bits",
                  "TcStaleInputs": "stale_inputs", "TcMuTable": "mu_table",
                  "TcMuTableSd": "mu_table_sd", "TcTorqueTable": "t_c_table_nm",
                  "TcTorqueFused": "t_c_fused_nm"}
        counters, seen_ids = {}, {}
        for m in can.CanutilsLogReader(prot_log):
            fr = frame_of(pdb, m.arbitration_id, False)
            row = rows.get(tick_of(m))
            if fr is None or row is None:
                fail(f"protected: frame {m} has no message or no CSV row")
                continue
            seen_ids[m.arbitration_id] = seen_ids.get(m.arbitration_id, 0) + 1
            data = bytes(m.data)
            dec = fr.decode(data)
            c = dec["TcFrameCounter"].raw_value
            want = counters.get(m.arbitration_id, 0)
            if c != want:
                fail(f"protected {m.arbitration_id:X} at {m.timestamp}: counter {c} != {want}")
            counters[m.arbitration_id] = 0 if c == 14 else c + 1
            did = m.arbitration_id  # data ID 0x6A0 + k: the identifier here
            crc = crc8_sae_j1850(bytes([did & 0xFF, did >> 8]) + data[0:7])
            if dec["TcFrameCrc"].raw_value != crc:
                fail(f"protected {m.arbitration_id:X} at {m.timestamp}: CRC mismatch")
            for sig in fr.signals:
                col = column.get(sig.name)
                if col is None:
                    continue
                phys = float(dec[sig.name].phys_value)
                # T_to shares T_r's validity bit (5) in the frames (docs/outputs.md).
                invalid = row[col] == "nan" or (sig.name == "TcTorqueTransOut" and
                                                not int(row["valid_bits"]) >> 5 & 1)
                if invalid:
                    na = -(1 << (sig.size - 1)) if sig.is_signed else (1 << sig.size) - 1
                    if dec[sig.name].raw_value != na:
                        fail(f"protected {fr.name}.{sig.name}: raw {dec[sig.name].raw_value} "
                             f"for nan")
                else:
                    v = float(row[col])
                    if sig.name == "TcStaleInputs":
                        v = float(int(v) & 0xFFFF)
                    target = min(max(v, float(sig.min)), float(sig.max))
                    dec_places = len(row[col].split(".")[1]) if "." in row[col] else 0
                    tol = float(sig.factor) / 2 + 10 ** -dec_places + 1e-9
                    if abs(phys - target) > tol:
                        fail(f"protected {fr.name}.{sig.name} at {m.timestamp}: {phys} vs "
                             f"CSV {row[col]}")
                prot_checked += 1
        if {k: v for k, v in seen_ids.items() if k != 0x6A5} != {k: ticks for k in
                                                                  (0x6A0, 0x6A1, 0x6A2, 0x6A3,
                                                                   0x6A4)}:
            fail(f"protected: frames per id {seen_ids}, expected {ticks} each")
        if abs(seen_ids.get(0x6A5, 0) - ticks / 10) > 1:
            fail(f"protected: TCESTD_FRICTION {seen_ids.get(0x6A5)} frames, expected every 10")
        if prot_checked < 10 * ticks:
            fail(f"protected: only {prot_checked} values checked")

    # A 16-bit CRC has no room in the protected frames: refused at its value.
    with open(prot, "w") as f:
        f.write(f"""schema_version: 1
base: {SRC}/config/examples/example_4wd.yaml
outputs:
  protection: {{algorithm: crc16_ccitt}}
""")
    r = subprocess.run([TCESTD, "check-config", prot], capture_output=True, text=True)
    if r.returncode != 2 or f"{prot}:4:27: " not in r.stderr:
        fail(f"protection with crc16_ccitt: rc {r.returncode}, {r.stderr.strip()!r}")

print(f"output_mapping: {prot_checked} protected values, {len(frames)} frames of {len(by_id)} messages over {ticks} ticks, "
      f"{sum(checked.values())} values and {nan_checked} not-available values checked, "
      f"{len(cases)} refusals")
if failures:
    raise SystemExit(f"{len(failures)} failure(s)")
