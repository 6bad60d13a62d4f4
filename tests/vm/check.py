#!/usr/bin/env python3
"""Host side of the vm scenarios: reads what the guest wrote and asserts on it.

usage: check.py SCENARIO RUN_DIR BUILD_DIR SOURCE_DIR
Output frames are decoded by the layout of daemon/src/output_frames.cpp (base_id 0x6A0).
"""
import json
import os
import re
import shutil
import subprocess
import sys

sys.dont_write_bytecode = True  # nothing written into the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from crc_reference import crc8_sae_j1850  # noqa: E402
import check_status  # noqa: E402

BASE = 0x6A0
HEALTH, BUS, SPEED = BASE + 3, BASE + 4, BASE + 1
INTEGRITY = BASE + 7  # TCESTD_INTEGRITY, with an integrity list (faults.sh)
# est::output_valid::kSlipSpeed: needs the four wheel speeds, and is valid from the first second
# of the drive (the vehicle speed only once the drive is under way: canplayer restarts the
# drive from its beginning after each fault).
V_OK = 1 << 3
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def frames(path):
    """(time_s, id, bytes) of each candump -L line."""
    out = []
    if not os.path.exists(path):
        return out
    for line in open(path):
        m = re.match(r"\((\d+\.\d+)\) \S+ ([0-9A-F]+)#([0-9A-F]*)$", line.strip())
        if m:
            out.append((float(m.group(1)), int(m.group(2), 16), bytes.fromhex(m.group(3))))
    return out


# The 0x3F0 frames of faults.sh: (counter, CRC low bit flipped) and the CRC byte each carries.
FAULTS_3F0 = [(c, 0) for c in range(5)] + [(c, 1) for c in range(5, 10)] + [(4, 0)] * 3 + [(7, 0)]
FAULTS_3F0_CRC = [0xDA, 0xC7, 0xE0, 0xFD, 0xAE, 0xB2, 0x95, 0x88, 0x33, 0x2E, 0xAE, 0xAE, 0xAE,
                  0x89]


def health(d):
    return {"valid": d[0] | d[1] << 8, "tick": d[6], "bad": d[7]}


def bus(d):
    return {"state": d[0] & 15, "learned": d[0] >> 4, "events": d[1],
            "rx_drops": d[2] | d[3] << 8, "tx_drops": d[4], "latency_max_us": d[5] * 20,
            "overruns": d[6], "latency_p99_us": d[7] * 20}


def marks(run):
    m = {}
    for line in open(os.path.join(run, "marks")):
        k, v = line.split()
        m[k] = float(v)
    return m


def text(run, name):
    p = os.path.join(run, name)
    return open(p, errors="replace").read() if os.path.exists(p) else ""


def between(fs, fid, t0, t1):
    return [f for f in fs if f[1] == fid and t0 <= f[0] < t1]


def equals_replay(run, build, src, drive=None, per_tick=6, state=None, mask_learned=False):
    """Every frame tcestd run sent equals what tcestd replay writes for the same drive.

    state: a learned-state file the live daemon started from (replay loads a copy of it);
    mask_learned: TcLearnedState (BUS frame byte 0, high nibble) not compared, for a live
    daemon that started with an empty state directory ("defaulted") where replay without a
    file says "none"."""
    drive = drive or os.path.join(src, "tests/data/golden/short.log")
    cfg = os.path.join(run, "cfg.yaml")
    host_cfg = os.path.join(run, "replay.yaml")
    with open(cfg) as f:
        body = f.read().replace("[vcan0]", "[can0]").replace("interface: vcan0", "interface: can0")
    with open(host_cfg, "w") as f:
        f.write(body.replace("dbc: example_4wd.dbc",
                             "dbc: " + os.path.join(src, "config/examples/example_4wd.dbc")))
    replay_log = os.path.join(run, "replay.log")
    extra = []
    if state:
        extra = ["--state", os.path.join(run, "replay.state")]
        shutil.copyfile(state, extra[1])
    subprocess.run([os.path.join(build, "daemon/tcestd"), "replay", drive, "-c", host_cfg,
                    "--quiet", "--out", replay_log] + extra, check=True)
    live = [line.split()[2] for line in open(os.path.join(run, "live.log")) if line.startswith("(")]
    ref = [line.split()[2] for line in open(replay_log) if line.startswith("(")]
    err = text(run, "daemon.err")
    sent = re.search(r"summary vcan0: .*tx_frames=(\d+)", err)
    print(f"live {len(live)} output frames recorded ({sent.group(1) if sent else '?'} sent by "
          f"tcestd), replay {len(ref)} ({len(ref) // per_tick} ticks of {per_tick} frames)")
    check(len(ref) > 1000, "replay produced the drive's ticks")
    check("DROPCOUNT" not in text(run, "live.log"), "candump recorded every frame (no DROPCOUNT)")
    check(len(live) == len(ref), "same number of output frames live and in replay")

    # Three fields cannot be equal: TcLatencyMax, TcOverruns and TcLatencyP99 (BUS frame
    # bytes 5, 6 and 7) measure the live loop (its tick latency, the periods its timer
    # missed), which replay does not have (it publishes 0). Every other byte of every frame
    # must be equal.
    def masked(f):
        if not f.startswith("6A4#"):
            return f
        return ("?" + f[5:4 + 10] if mask_learned else f[4:4 + 10]).join(["6A4#", "??????"])

    buses = [bus(bytes.fromhex(f[4:4 + 16])) for f in live if f.startswith("6A4#")]
    print(f"TcOverruns live: up to {max((b['overruns'] for b in buses), default=0)}, "
          f"TcLatencyMax up to {max((b['latency_max_us'] for b in buses), default=0)} us "
          "(replay: 0); not compared")
    diff = [i for i in range(min(len(live), len(ref))) if masked(live[i]) != masked(ref[i])]
    if diff:
        i = diff[0]
        print(f"first difference at frame {i}: live {live[i]} replay {ref[i]}; {len(diff)} differ")
    check(not diff, "every output frame's identifier and payload bytes equal the replay's "
          "(TcLatencyMax, TcOverruns, TcLatencyP99 excepted)")
    check("rx_drops=0 " in err, "no frame dropped by the socket during the drive")
    return live


def control(run, build, src):
    """Control mode: TCESTD_COMMAND on every tick live, equal to the replay's."""
    live = equals_replay(run, build, src, os.path.join(run, "drive.log"), 7)
    cmd = [f for f in live if f.startswith("6A6#")]
    ticks = [f for f in live if f.startswith("6A3#")]
    # TcCmdFlags (byte 2): 1 issued. TcCmdVoltage (bytes 0-1, signed, mV), 0x8000 refused.
    issued = [f for f in cmd if int(f[4 + 4:4 + 6], 16) & 1]
    volts = [int.from_bytes(bytes.fromhex(f[4:8]), "little", signed=True) / 1000.0 for f in issued]
    print(f"control: {len(cmd)} TCESTD_COMMAND frames over {len(ticks)} ticks, {len(issued)} "
          f"issued, |u| up to {max(map(abs, volts)) if volts else 0:.3f} V")
    check(len(ticks) > 1000 and len(cmd) == len(ticks), "a command frame on every tick")
    check(len(issued) > 0.8 * len(cmd), "the law commanded on most ticks")
    check(all(abs(v) <= 12.0 for v in volts), "every command within the supply voltage")
    check(all(f[4:8] == "0080" for f in cmd if not int(f[4 + 4:4 + 6], 16) & 1),
          "a refused tick carries the not-available value")


def faults(run, build, src):
    m = marks(run)
    f1, f2 = frames(os.path.join(run, "out1.log")), frames(os.path.join(run, "out2.log"))
    err = text(run, "daemon.err")
    # Down and up. The emulated guest runs `ip` seconds after the script's mark, so the
    # outage is found in the data: the longest silence of the HEALTH frame between the marks.
    h1 = between(f1, HEALTH, m["down"], m["del"])
    gaps = [(h1[i + 1][0] - h1[i][0], i) for i in range(len(h1) - 1)]
    gap, gi = max(gaps) if gaps else (0.0, 0)
    check(gap >= 0.5, f"an outage of {gap:.2f} s in the output frames while the interface was down")
    if gaps:
        before, after = h1[:gi + 1], h1[gi + 1:]
        jump = (health(after[0][2])["tick"] - health(before[-1][2])["tick"]) % 256
        # Frames held during the outage would come out as a burst continuing the count;
        # the loop kept ticking instead, and dropped what it could not send.
        check(jump > 1, f"first tick after the outage is a current one (tick counter +{jump}), not one held back")
        t0 = after[0][0]
        burst = len([f for f in after if f[0] < t0 + 0.1])
        check(burst <= 15, f"no burst of late frames after the outage ({burst} HEALTH frames in 100 ms)")
        b_up = between(f1, BUS, t0, m["del"])
        check(bool(b_up) and bus(b_up[0][2])["events"] >= 1, "BUS frame counts the outage")
        check(bool(b_up) and bus(b_up[0][2])["tx_drops"] > 0, "BUS frame counts the frames dropped during it")
        check(any(health(f[2])["valid"] & V_OK for f in after), "valid outputs resume after down/up")
    for line in ("vcan0: up -> down", "vcan0: down -> up", "-> absent: interface removed",
                 "interface back: socket re-created and re-bound",
                 "bus error-active -> error-passive", "error-passive -> bus-off",
                 "bus-off -> error-active"):
        check(line in err, f"logged: {line}")
    # Deleted and re-created.
    h2 = between(f2, HEALTH, m["readd"], m["malformed"])
    check(len(h2) > 50, f"outputs again after the interface was re-created ({len(h2)})")
    check(any(health(f[2])["valid"] & V_OK for f in h2), "valid outputs resume after re-creation")
    b2 = between(f2, BUS, m["readd"], m["malformed"])
    check(bool(b2) and bus(b2[-1][2])["events"] >= 2, "BUS frame counts both outages")
    # Malformed frames.
    hb = between(f2, HEALTH, 0, m["malformed"])
    ha = between(f2, HEALTH, m["passive"], m["end"])
    if hb and ha:
        d = health(ha[-1][2])["bad"] - health(hb[-1][2])["bad"]
        check(d >= 5, f"the 5 wrong-length frames counted as bad input frames (+{d})")
    # The kernel filters match exact identifiers with the RTR bit in the mask: the remote
    # requests and the unknown identifier never reach the daemon.
    # The 14 frames of 0x3F0, checked for integrity only, are the only ones no role reads.
    check("rx_remote=0 " in err and "frames_unknown=14 " in err,
          "remote requests and the unknown identifier stopped by the kernel filters")
    # Bad checksums: the frames faults.sh sends, their CRCs recomputed here.
    check([crc8_sae_j1850(bytes([0x11, 0x22, 0x33, 0x44, 0x55, 0x66, c])) ^ bad
           for c, bad in FAULTS_3F0] == [b for b in FAULTS_3F0_CRC],
          "faults.sh's 0x3F0 frames carry the CRCs they mean to (good, or low bit flipped)")
    check("summary integrity 0x3F0: checked=14 failed_checksum=5 bad_counter=0 wrong_length=0 "
          "repeated=3 jumped=1 lost=2" in err,
          "bad checksums, a repeated counter and a jump counted per message in the stop summary")
    hi = between(f2, INTEGRITY, m["passive"], m["end"])
    check(bool(hi) and (hi[-1][2][3] | hi[-1][2][4] << 8, hi[-1][2][5], hi[-1][2][6],
                        hi[-1][2][7]) == (5, 3, 1, 2),
          "TCESTD_INTEGRITY counts 5 failures, 3 repeats, 1 jump, 2 lost"
          + (f" ({hi[-1][2].hex()})" if hi else " (no frame)"))
    check("error_frames=3 " in err, "the 3 error frames seen")
    states = lambda t0, t1: {bus(f[2])["state"] for f in between(f2, BUS, t0, t1)}
    check(2 in states(m["passive"], m["end"]), "BUS frame reports error-passive")
    check(3 in states(m["busoff"], m["end"]), "BUS frame reports bus-off")
    # The emulated guest runs the daemon late against the script's marks: the last frames,
    # not a time window, show the state after the restart.
    last = [bus(f[2])["state"] for f in between(f2, BUS, m["restarted"], m["end"])][-5:]
    check(len(last) == 5 and set(last) == {0}, f"BUS frame reports error-active after the restart ({last})")
    check(any(health(f[2])["valid"] & V_OK for f in between(f2, HEALTH, m["restarted"] + 1.0, m["end"])),
          "valid outputs after the error frames")
    # Full transmit queue.
    check("transmit queue full: output frame dropped" in err, "logged: transmit queue full")
    hq = between(f2, HEALTH, m["txfull"], m["end"])
    gq = max(((hq[i + 1][0] - hq[i][0], i) for i in range(len(hq) - 1)), default=(0.0, 0))
    if gq[0] > 0:
        before, after = hq[:gq[1] + 1], hq[gq[1] + 1:]
        jump = (health(after[0][2])["tick"] - health(before[-1][2])["tick"]) % 256
        check(jump > 1, f"ticks went on while the queue was full ({gq[0]:.2f} s without a frame, "
                        f"tick counter +{jump}): the loop did not block")
    bq = [bus(f[2])["tx_drops"] for f in between(f2, BUS, m["txfree"], m["end"])]
    bb = [bus(f[2])["tx_drops"] for f in between(f2, BUS, m["restarted"], m["txfull"])]
    # TcTxDrops saturates at 255 (docs/live.md): it grows across the full queue unless the
    # earlier faults saturated it already, and its last value is the daemon's own count.
    check(bool(bq) and bool(bb) and (bq[-1] > bb[-1] or bb[-1] == 255),
          f"BUS frame counts the dropped output frames ({bb[-1] if bb else '?'} -> {bq[-1] if bq else '?'})")
    txd = re.search(r"summary vcan0: .*tx_drops=(\d+)", text(run, "daemon.err"))
    check(bool(txd) and bool(bq) and bq[-1] == min(int(txd.group(1)), 255),
          f"last TcTxDrops {bq[-1] if bq else '?'} = the daemon's tx_drops "
          f"{txd.group(1) if txd else '?'}, saturated at 255")
    check(any(health(f[2])["valid"] & V_OK for f in between(f2, HEALTH, m["txfree"], m["end"])),
          "valid outputs after the queue drained")
    a = re.search(r"allocations in the loop after warm-up: (\d+) over (\d+) ticks", err)
    check(bool(a), "allocation count reported")
    if a:
        check(int(a.group(2)) > 500, f"allocations counted over {a.group(2)} ticks, faults included")
        check(int(a.group(1)) == 0, f"no allocation in the loop after warm-up ({a.group(1)})")
    saves = re.search(r"summary learned state: saves=(\d+) save_failures=(\d+)", err)
    print(f"learned state during the faults: {saves.group(0) if saves else 'no summary'}")
    check(bool(saves) and int(saves.group(1)) >= 5 and saves.group(2) == "0",
          "the learned state was saved (writer thread) during the counted window, none failed")


def flood(run, build, src):
    m = marks(run)
    fs = frames(os.path.join(run, "out.log"))
    err = text(run, "daemon.err")
    fig = dict(kv.split("=") for kv in text(run, "figure").split())
    tck = float(fig["clk_tck"])
    drops_d = re.search(r"summary vcan0: rx_frames=(\d+) rx_drops=(\d+)", err)
    # candump -d: "DROPCOUNT: dropped N CAN frames on 'vcan0' socket (total drops T)"
    drops_c = [int(x) for x in re.findall(r"\(total drops (\d+)\)", text(run, "candump-flood.txt"))]
    ticks_in = len(between(fs, HEALTH, m["flood"], m["flood-end"]))
    dur = m["flood-end"] - m["flood"]
    lines = [
        f"flood: {fig['flood_frames']} frames crossed vcan0 in {dur:.1f} s of guest time "
        f"(cangen -g 0 beside the drive and the daemon's own frames; one vCPU, TCG)",
        f"  tcestd  CPU {int(fig['daemon_cpu_ticks']) / tck:.2f} s, socket drops "
        f"{drops_d.group(2) if drops_d else '?'} (frames it received over the whole run: {drops_d.group(1) if drops_d else '?'})",
        f"  candump CPU {int(fig['candump_cpu_ticks']) / tck:.2f} s, socket drops {max(drops_c) if drops_c else 0}",
        f"  tcestd published {ticks_in} ticks during the flood ({ticks_in / dur:.0f} per s of 100 nominal)",
    ]
    rss = re.search(r"summary: .*max_rss_kib=(\d+)", err)
    if rss:
        lines.append(f"  tcestd peak RSS {int(rss.group(1)) / 1024.0:.2f} MiB over the whole run "
                     f"(getrusage ru_maxrss at its clean stop)")
    print("\n".join(lines))
    # Kept for scripts/test to print: ctest shows nothing of a test that passes.
    with open(os.path.join(run, "figure.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    check(int(fig["flood_frames"]) > 1000, "the flood reached the interface")
    check(bool(drops_d), "daemon summary with its drop count")
    check(bool(rss) and int(rss.group(1)) > 0, "daemon summary with its peak resident set size")
    check(any(health(f[2])["valid"] & V_OK for f in between(fs, HEALTH, m["flood-end"] + 1.0, m["end"])),
          "valid outputs after the flood")
    b = between(fs, BUS, m["flood-end"] + 0.5, m["end"])
    if drops_d and b:
        check(bus(b[-1][2])["rx_drops"] == min(int(drops_d.group(2)), 0xFFFF),
              "BUS frame's TcRxDrops equals the daemon's drop count")
    a = re.search(r"allocations in the loop after warm-up: (\d+) over (\d+) ticks", err)
    check(bool(a) and int(a.group(1)) == 0, "no allocation in the loop under the flood")
    latency(err, [bus(f[2]) for f in fs if f[1] == BUS])


def latency(err, buses):
    """The tick latency's fields exist and agree (values are emulated time: not asserted)."""
    lat = re.search(r"summary latency: ticks=(\d+) max_us=(\d+) p99_us=(\d+) histogram_us=(\S+)", err)
    tick = re.search(r"summary: ticks=(\d+)", err)
    check(bool(lat), "stop summary with the tick latency and its histogram")
    if not lat:
        return
    counts = [int(kv.split(":")[1]) for kv in lat.group(4).split(",")]
    check(sum(counts) == int(lat.group(1)), f"latency histogram holds every tick ({sum(counts)} of {lat.group(1)})")
    check(bool(tick) and int(lat.group(1)) == int(tick.group(1)), "a latency per tick the loop ran")
    check(int(lat.group(3)) <= int(lat.group(2)), "latency p99 <= max over the run")
    published = [b for b in buses if b["latency_max_us"] > 0]
    check(bool(published), "BUS frames publish TcLatencyMax once a window has completed")
    check(all(b["latency_p99_us"] <= b["latency_max_us"] for b in buses), "TcLatencyP99 <= TcLatencyMax in every BUS frame")


def lifecycle(run, build, src):
    m = marks(run)
    err, second, third = text(run, "daemon.err"), text(run, "second.err"), text(run, "third.err")
    check("reloading: restarting the loop" in err, "SIGHUP with a valid configuration restarts the loop")
    check(err.count("ready: ") >= 2, "READY again after the reload")
    check("SCHED_FIFO priority 10" in err and "mlockall:" not in err,
          "the reloaded configuration's real-time settings applied (SCHED_FIFO, mlockall)")
    # libsocketcan on vcan: no CAN netlink attributes, a normal answer (logged once per
    # start as information), not a start-up failure nor an error line.
    check(err.count("no controller state from libsocketcan (vcan") == err.count("ready: ") and
          "start-up failed" not in err,
          "libsocketcan's 'not supported' on vcan: one information line per start, no failure")
    rcv = re.findall(r"vcan0: bound, .*receive buffer (-?\d+) bytes \(asked (\d+)", err)
    print(f"receive buffers (granted, asked): {rcv}")
    check(len(rcv) >= 2 and rcv[0][1] == "0" and rcv[1] == ("131072", "65536"),
          "live.rx_buffer_bytes: the kernel default first, 65536 asked (131072 granted) after the reload")
    check("reload refused" in err and "expected a positive number for 'vehicle.mass_kg'" in err,
          "SIGHUP with an invalid configuration refused, with the reason")
    fs = frames(os.path.join(run, "out.log"))
    check(len(between(fs, HEALTH, m["hup-bad"] + 0.2, m["after-bad"])) > 20,
          "outputs continue after the refused reload")
    # No state directory here (the state scenario has one): the load and the save still run
    # at their moments and say that nothing is kept.
    check(err.count("learned state: not saved") == 2, "save step on reload and on SIGTERM")
    check("learned state: none" in second and "not saved" not in second,
          "SIGKILL: no save ran")
    check("learned state: none" in third and "learned state: not saved" in third,
          "restart after SIGKILL runs the load step")


def state_file(build, path, cfg):
    """Load a state file (a copy of it) the way the daemon does, through `tcestd replay
    --state` of an empty log: (its load message, its table line, its sequence)."""
    if not os.path.exists(path):
        return "", "", -1
    work = path + ".check"
    with open(path, "rb") as f:
        data = f.read()
    with open(work, "wb") as f:
        f.write(data)
    empty = path + ".empty.log"
    open(empty, "w").close()
    r = subprocess.run([os.path.join(build, "daemon/tcestd"), "replay", empty, "-c", cfg,
                        "--state", work], capture_output=True, text=True)
    state = re.search(r"^  state     (.*)$", r.stdout, re.M)
    table = re.search(r"^  table     (.*)$", r.stdout, re.M)
    return (state.group(1) if state else r.stderr.strip()), (table.group(1) if table else ""), \
        int.from_bytes(data[16:24], "little") if len(data) >= 24 else -1


def counts(table_line):
    return [int(n) for n in re.findall(r"\(n (\d+)\)", table_line)]


def state(run, build, src):
    cfg = os.path.join(run, "replay.yaml")
    with open(os.path.join(run, "cfg.yaml")) as f:
        body = f.read().replace("[vcan0]", "[can0]").replace("interface: vcan0", "interface: can0")
    with open(cfg, "w") as f:
        f.write(body.replace("dbc: example_4wd.dbc",
                             "dbc: " + os.path.join(src, "config/examples/example_4wd.dbc")))
    first, second = text(run, "first.err"), text(run, "second.err")
    # The drive taught the table: what an uninterrupted replay of it learns, and after how
    # many completed engagements (replay saves after each, and once at the end).
    ref_state = os.path.join(run, "replay.state")
    if os.path.exists(ref_state):
        os.remove(ref_state)
    ref = subprocess.run([os.path.join(build, "daemon/tcestd"), "replay",
                          os.path.join(run, "drive.log"), "-c", cfg, "--state", ref_state],
                         capture_output=True, text=True).stdout
    ref_table = re.search(r"^  table     (.*)$", ref, re.M)
    ref_counts = counts(ref_table.group(1)) if ref_table else []
    saved = re.search(r"saved (\d+) times", ref)
    engagements = int(saved.group(1)) - 1 if saved else -1
    print(f"replay of the drive: {engagements} engagements; {ref_table.group(1) if ref_table else '?'}")
    check(sum(ref_counts) > 0 and engagements >= 1, "the drive teaches the table (replay)")
    check("learned state: defaulted" in first, "first start: no file, defaults")
    # 1. SIGKILL after the engagement saves: the file it left is whole, is the last of them
    # (one save per completed engagement, no periodic save within the scenario), and holds
    # the table.
    k_state, k_table, k_seq = state_file(build, os.path.join(run, "killed.state"), cfg)
    print(f"after SIGKILL: sequence {k_seq}; {k_state}; table {k_table}")
    check("learned state restored" in k_state, "the file left by SIGKILL loads")
    check(sum(counts(k_table)) > 0, "it holds a learned table (excitation counts > 0)")
    check(k_seq == engagements, f"one save after each of the {engagements} completed engagements")
    check(counts(k_table) == ref_counts,
          "its excitation counts are those the replay learned over the same engagements")
    check("summary" not in first, "SIGKILL: no clean-stop save or summary ran")
    # 2. The restart loaded that file, not the defaults, and says so in log and BUS frame.
    check(f"learned state: restored (" in second and f"(sequence {k_seq})" in second,
          f"restart: restored the killed daemon's last file (sequence {k_seq})")
    learned = [bus(f[2])["learned"] for f in frames(os.path.join(run, "restart.log")) if f[1] == BUS]
    print(f"restart: {len(learned)} BUS frames, TcLearnedState values {sorted(set(learned))}")
    check(len(learned) > 10 and set(learned) == {1}, "every BUS frame after the restart says restored (1)")
    # 3. SIGTERM saved: a new file (no engagement in the restart's few frames), whole, with
    # the learned table.
    s_state, s_table, s_seq = state_file(build, os.path.join(run, "stopped.state"), cfg)
    print(f"after SIGTERM: sequence {s_seq}; {s_state}; table {s_table}")
    check(s_seq == k_seq + 1, "SIGTERM wrote exactly one new file (sequence +1)")
    check(re.search(r"learned state: .*saved \(sequence %d" % s_seq, second) is not None,
          "the stop save is logged")
    check("learned state restored" in s_state and sum(counts(s_table)) > 0,
          "the file SIGTERM left loads and holds the learned table")
    check(".tmp" not in text(run, "state-dir-after-stop") and
          ".bad-" not in text(run, "state-dir-after-stop"),
          "no temporary or moved-aside file left in the state directory")
    # 4. `tcestd state` beside the running daemon and on the file it wrote.
    refusal = text(run, "reset-running.err")
    print(f"state reset while running: exit {text(run, 'reset-running.rc').strip()}: {refusal.strip()}")
    check(text(run, "reset-running.rc").strip() == "1" and
          "refused: a running tcestd holds this state folder's lock" in refusal,
          "state reset refused while the daemon runs (the folder's lock)")
    check(text(run, "state-dir-after-refusal").split() == ["learned.state"],
          "the refused reset changed nothing in the folder")
    show = text(run, "show-run.txt")
    print("state show of the file run wrote:\n" + show)
    check("written by tcestd run, version " in show and f"sequence {s_seq} " in show,
          f"state show: written by run, sequence {s_seq}")
    check(re.search(r"^table     mu_c over slip .* (\d+) updates", show, re.M) is not None and
          "x_ct " in show, "state show: the table and x_ct of the run's file")
    check(text(run, "roundtrip-run").strip() == "identical",
          "export then import of the run's file: byte-identical")
    check(text(run, "reset-stopped.rc").strip() == "0" and
          re.search(r"^table     cleared", text(run, "show-reset.txt"), re.M),
          "once stopped, state reset --part table clears the table")


def props(run, name):
    """KEY=VALUE lines of `systemctl show` (or /proc) written by the guest, as a dict."""
    out = {}
    for line in text(run, name).splitlines():
        k, sep, v = line.partition("=")
        if sep:
            out[k] = v
    return out


def journal_fields(d, name):
    """The daemon's entries as journald stored them (journalctl -o json): sent through the
    journal's own protocol with the fields of docs/live.md "Logs", not through stderr."""
    own = [e for e in (json.loads(l) for l in text(d, "daemon.json").splitlines() if l.strip())
           if e.get("SYSLOG_IDENTIFIER") == "tcestd" and e.get("_TRANSPORT") == "journal"]
    ready = [e for e in own if str(e.get("MESSAGE", "")).startswith("ready: ")]
    loop = [e for e in own if "TCESTD_TICKS" in e]
    print(f"{name}: journal: {len(own)} entries of tcestd's own, {len(loop)} with TCESTD_TICKS")
    check(ready and all(e.get("PRIORITY") == "6" and e.get("INTERFACE") == "vcan0" and
                        e.get("TCESTD_CONFIG_FILE") == "/etc/tcestd/vcan0.yaml" for e in ready),
          f"{name}: the journal holds the ready line at PRIORITY 6 with INTERFACE=vcan0 and "
          f"TCESTD_CONFIG_FILE")
    check(all(str(e["TCESTD_TICKS"]).isdigit() and e.get("INTERFACE") == "vcan0" for e in loop) and
          all(e.get("PRIORITY") == "4" for e in loop if str(e.get("MESSAGE", "")).startswith("overrun:")),
          f"{name}: the loop's lines carry TCESTD_TICKS and INTERFACE, an overrun at PRIORITY 4")


def unit(run, build, src):
    show = props(run, "unit-show.txt")
    if show.get("SystemCallErrorNumber") == "2147483646":  # systemd's value for "kill"
        show["SystemCallErrorNumber"] = "kill"
    print("unit: " + ", ".join(f"{k}={v}" for k, v in sorted(show.items()) if k != "SystemCallFilter"))
    check(show.get("PrivateMounts") == "yes" and show.get("MemorySwapMax") == "0" and
          all(show.get(k, "infinity").isdigit() for k in ("MemoryMax", "TasksMax", "LimitMEMLOCK")),
          "the installed unit: private mounts, no swap, finite memory, tasks and locked memory")
    check(show.get("SystemCallErrorNumber") == "kill", "a refused call kills the daemon")
    allowed = set(show.get("SystemCallFilter", "").split())
    print(f"unit: {len(allowed)} system calls allowed")
    check({"mlockall", "sched_setscheduler"} <= allowed,
          "the filter allows the real-time calls the daemon makes (mlockall, sched_setscheduler)")
    check(not allowed & {"setpriority", "sched_setattr", "mlock", "munlockall", "ioprio_set",
                         "io_uring_setup", "keyctl", "mount", "reboot", "ptrace", "setuid"},
          "the filter refuses what the daemon never calls (@resources and @memlock besides those, "
          "@aio, @keyring, @mount, @reboot, @debug, @setuid)")
    for name, rt in (("rt-off", False), ("rt-on", True)):
        d = os.path.join(run, name)
        print(f"--- {name}: {text(d, 'times').strip()}")
        err = text(d, "daemon.err")
        proc = text(d, "proc.txt")
        print(proc.rstrip())
        after = props(d, "after-drive.txt")
        stop = props(d, "after-stop.txt")
        print(f"after the drive: {after}; after the stop: {stop}")
        check("ready: " in err, f"{name}: the unit reached READY (systemctl start returned)")
        check(re.search(r"^Seccomp:\s*2$", proc, re.M) is not None and
              re.search(r"^NoNewPrivs:\s*1$", proc, re.M) is not None,
              f"{name}: the process runs under the unit's seccomp filter, no new privileges")
        uid = re.search(r"^Uid:\s*(\d+)", proc, re.M)
        check(uid is not None and int(uid.group(1)) >= 61184, f"{name}: a dynamic user")
        if rt:
            check("SCHED_FIFO priority 10" in err and "mlockall:" not in err and "SCHED_FIFO 10:" not in err,
                  f"{name}: mlockall and SCHED_FIFO 10 applied under the filter")
            check("SCHED_FIFO" in proc and re.search(r"^VmLck:\s*[1-9]", proc, re.M) is not None,
                  f"{name}: the kernel says SCHED_FIFO and locked memory")
        else:
            check("SCHED_FIFO" not in err and "SCHED_OTHER" in proc and
                  re.search(r"^VmLck:\s*0 kB", proc, re.M) is not None,
                  f"{name}: normal scheduling, nothing locked")
        check(after.get("ActiveState") == "active" and after.get("NRestarts") == "0",
              f"{name}: active after the drive, never restarted")
        journal_fields(d, name)
        # rt-off starts with an empty state directory, rt-on from the file rt-off saved.
        live = equals_replay(d, build, src, state=os.path.join(run, "rt-off", "learned.state") if rt else None,
                             mask_learned=not rt)
        learned = {bus(bytes.fromhex(f[4:]))["learned"] for f in live if f.startswith("6A4#")}
        check(learned == ({1} if rt else {2}),
              f"{name}: every BUS frame says {'restored (1)' if rt else 'defaulted (2)'}: {sorted(learned)}")
        check(text(d, "after-reload.txt").strip() == "active" and
              "reloading: restarting the loop" in err and err.count("ready: ") >= 2,
              f"{name}: systemctl reload restarts the loop, READY again")
        check(stop.get("ActiveState") == "inactive" and stop.get("Result") == "success" and
              stop.get("ExecMainStatus") == "0", f"{name}: a clean stop (exit 0)")
        check(re.search(r"learned state: .*saved \(sequence \d+", err) is not None and
              os.path.exists(os.path.join(d, "learned.state")),
              f"{name}: the stop saved the learned state in the StateDirectory")
    check("learned state: restored" in text(os.path.join(run, "rt-on"), "daemon.err"),
          "rt-on: the state rt-off saved is restored")
    # tcestd state --instance against the unit: refused while it runs, a part reset by root
    # once stopped (the dynamic user's file keeps its owner), which rt-on restores.
    off = os.path.join(run, "rt-off")
    print(f"state reset while the unit runs: exit {text(off, 'reset-running.rc').strip()}: "
          f"{text(off, 'reset-running.err').strip()}")
    check(text(off, "reset-running.rc").strip() == "1" and
          "refused: a running tcestd holds this state folder's lock" in text(off, "reset-running.err") and
          "systemctl stop tcestd@vcan0" in text(off, "reset-running.err"),
          "rt-off: state reset --instance vcan0 refused while the unit runs")
    before, after = text(off, "owner-before").strip(), text(off, "owner-after").strip()
    print(f"state reset --part torque once stopped: {text(off, 'reset-stopped.txt').strip()}; "
          f"owner and mode {before} -> {after}")
    check(text(off, "reset-stopped.rc").strip() == "0" and before == after and before.endswith(" 600") and
          not before.startswith("0:"),
          "rt-off: root's part reset keeps the dynamic user's file (owner, mode 0600)")
    show = text(off, "show-instance.txt")
    check("file      /var/lib/tcestd/vcan0/learned.state" in show and "written by tcestd reset" in show and
          "torque    none (cleared" in show, "state show --instance vcan0: the reset file")
    for name, call in (("deny-mlockall", "mlockall"), ("deny-sched", "sched_setscheduler")):
        d = os.path.join(run, name)
        res = props(d, "after-start.txt")
        print(f"--- {name}: start {text(d, 'start').strip()}; {res}")
        check(call not in props(d, "filter.txt").get("SystemCallFilter", "").split(),
              f"{name}: the drop-in takes {call} out of the filter")
        err = text(d, "daemon.err")
        check(text(d, "start").strip() == "failed" and res.get("Result") == "signal" and
              res.get("ExecMainStatus") == "31" and "status=31/SYS" in err and "ready: " not in err,
              f"{name}: with real time on the start fails, the daemon killed by SIGSYS before READY")
    seen = {}
    for name in ("strace-off", "strace-on"):
        calls = set()
        for line in text(os.path.join(run, name), "strace.txt").splitlines():
            f = line.split()
            if len(f) >= 5 and f[-1] not in ("syscall", "total") and f[0][0].isdigit():
                calls.add(f[-1])
        seen[name] = calls
        print(f"--- {name}: {len(calls)} calls: {' '.join(sorted(calls))}")
        check(len(calls) > 10, f"{name}: strace counted the daemon's calls")
    print(f"only with real time on: {' '.join(sorted(seen['strace-on'] - seen['strace-off']))}")
    missing = sorted((seen["strace-off"] | seen["strace-on"]) - allowed)
    print(f"called but not in the unit's filter: {' '.join(missing) or 'none'}")
    check(not missing, "every call the daemon made (real time off and on) is in the unit's filter")
    check_status.unit_status(run, check, text)


def listen_only(run, build, src):
    """With --listen-only, every frame on the bus is one the drive played: none from tcestd."""
    drive = os.path.join(src, "tests/data/golden/short.log")
    played = [int(line.split()[2].split("#")[0], 16) for line in open(drive)
              if line.startswith("(")]
    seen = frames(os.path.join(run, "listen.log"))
    err = text(run, "listen.err")
    ticks = re.search(r"summary latency: ticks=(\d+)", err)
    sent = re.search(r"summary vcan0: .*tx_frames=(\d+)", err)
    print(f"listen-only: {len(seen)} frames on vcan0, the drive has {len(played)}; "
          f"{ticks.group(1) if ticks else '?'} ticks, tx_frames={sent.group(1) if sent else '?'}")
    refused = text(run, "listen-check.txt")
    check("rc=2" in refused and "bus_load_limit_percent" in refused,
          "the 125 kbit/s configuration is refused for sending (bus load above the limit)")
    check("listen-only: estimating without transmitting" in err, "the daemon says it listens only")
    check(ticks is not None and int(ticks.group(1)) > 1000, "listen-only: the daemon ticked")
    check(sent is not None and int(sent.group(1)) == 0, "listen-only: tx_frames=0")
    check("DROPCOUNT" not in text(run, "listen.log"), "candump recorded every frame")
    check(len(seen) == len(played) and [f[1] for f in seen] == played,
          "listen-only: the bus carried exactly the drive's frames, in order: none from tcestd")


def main():
    name, run, build, src = (sys.argv[1], *map(os.path.abspath, sys.argv[2:5]))
    {"equals_replay": lambda r, b, s: (equals_replay(r, b, s), listen_only(r, b, s)),
     "faults": faults, "flood": flood,
     "lifecycle": lifecycle, "state": state, "control": control, "unit": unit,
     "status": lambda r, b, s: check_status.status(r, check, text)}[name](run, build, src)
    if failures:
        print(f"{name}: {len(failures)} check(s) failed")
        sys.exit(1)
    print(f"{name}: all checks passed")


if __name__ == "__main__":
    main()
