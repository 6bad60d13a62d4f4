"""Host side of the status scenario (scenarios/status.sh): `tcestd status` against `tcestd run`."""
import hashlib
import json
import os
import re


def config_sha256(run):
    """config_sha256() of provenance.cpp: each file as its length (u64 LE) and its bytes."""
    h = hashlib.sha256()
    for name in ("cfg.yaml", "example_4wd.dbc"):
        data = open(os.path.join(run, name), "rb").read()
        h.update(len(data).to_bytes(8, "little") + data)
    return h.hexdigest()


def status(run, check, text):
    def rc(name):
        return text(run, name + ".rc").strip()

    def doc(name):
        try:
            return json.loads(text(run, name + ".txt"))
        except ValueError:
            return None

    screen = text(run, "text.txt")
    print(screen.rstrip())
    check(rc("idle") == "0" and "Ticks " in text(run, "idle.txt"),
          "status answers before any frame (socket from $RUNTIME_DIRECTORY)")
    check(rc("text") == "0", "tcestd status vcan0 (the instance's socket) exits 0")
    lines = screen.splitlines()
    check(len(lines) > 15 and all(line[19:22] == " : " for line in lines),
          "the screen: aligned `name : value` lines")
    for label in ("x_ct", "T_f", "mu_c", "Health", "Stale inputs", "Learned state", "vcan0"):
        check(any(line.startswith(label + " ") for line in lines), f"the screen shows {label}")
    ticks = re.search(r"^Ticks +: (\d+)", screen, re.M)
    check(ticks is not None and int(ticks.group(1)) > 50, "the screen: the loop ticked")
    check(re.search(r"^vcan0 +: up, error-active, rx [1-9]", screen, re.M) is not None,
          "the screen: vcan0 up, frames received during the drive")

    j = doc("json")
    check(rc("json") == "0" and j is not None, "tcestd status --json: one JSON document")
    if j:
        est = j["estimates"]
        check(all(set(est[k]) == {"value", "sd", "valid"} for k in ("x_ct_m", "t_f_nm", "mu_c")),
              "JSON: x_ct, T_f and mu_c each with value, sd and valid")
        check(est["x_ct_m"]["valid"] and 0 < est["x_ct_m"]["value"] < 0.05,
              "JSON: the touchpoint (the prior at least) is valid, in metres")
        check(j["config"]["path"] == "/tmp/st/cfg.yaml" and j["config"]["sha256"] == config_sha256(run),
              "JSON: the configuration's path and its hash (configuration and DBC)")
        check(j["tick"]["ticks"] > 50 and j["tick"]["period_ns"] == 10_000_000 and
              j["uptime_s"] > 1 and isinstance(j["tick"]["overruns"], int),
              "JSON: ticks, the period, overruns, uptime")
        ifs = j["bus"]["interfaces"]
        check(len(ifs) == 1 and ifs[0]["name"] == "vcan0" and ifs[0]["rx_frames"] > 0 and
              ifs[0]["tx_frames"] > 0, "JSON: vcan0's counters, frames in and out")
        check(isinstance(j["health"]["names"], list) and isinstance(j["stale_inputs"], list),
              "JSON: health bits by name, stale inputs")
        ls = j["learned_state"]
        check(ls["kept"] and ls["status"] == "defaulted", "JSON: the learned state kept, defaulted")
    check(rc("only") == "0" and doc("only") is not None,
          "tcestd status --json with no instance named: the only one running")
    check(rc("bad-instance") == "1" and "No such file" in text(run, "bad-instance.txt"),
          "tcestd status NOSUCH: exit 1, the reason")

    h = json.loads(text(run, "hostile.json") or "{}")
    polls = h.get("polls", [])
    # The reply times are a figure only: the vm scenarios assert no wall-clock time.
    print("hostile: " + ", ".join(f"{p['t']:.2f}s:{p['ticks']}({p['reply_s']:.2f}s)" for p in polls))
    check(len(polls) == 12 and all(p["ticks"] is not None for p in polls),
          "with a silent, a deaf and a garbage client connected, each of 12 JSON requests is answered")
    ticks = [p["ticks"] for p in polls if p["ticks"] is not None]
    check(len(ticks) >= 4 and all(b > a for a, b in zip(ticks, ticks[1:])),
          "... and the loop ticks on between every two replies")
    print(f"hostile: the silent client closed {h.get('silent_closed_after_s', 0):.2f} s after the first request")
    check(h.get("silent_closed") and h.get("silent_got") == "", "the silent client is dropped at its deadline")
    # Closed with its garbage unread, the server's end resets the connection after the reply.
    check(h.get("garbage_got", "").startswith("error: request longer than 63 bytes\n") and
          (h.get("garbage_closed") or "Connection reset" in h.get("garbage_got", "")),
          "the garbage client gets an error and is closed")
    check(h.get("deaf_closed") and h.get("deaf_got_json"), "the deaf client's reply waited in its socket")

    check(text(run, "sock-stat").strip() == "0:4321 660", "the socket: root's, group 4321, mode 0660")
    check(rc("member") == "0" and "Ticks " in text(run, "member.txt"),
          "uid 1000 in group 4321 may ask")
    check(rc("outsider") == "1" and "Permission denied" in text(run, "outsider.txt"),
          "uid 1001 outside the group may not: permission denied")
    found = text(run, "outsider-found.txt")
    check(rc("outsider-found") == "1" and "vcan0/status.sock: Permission denied" in found and
          "docs/live.md" in found,
          "uid 1001 looking for the only instance finds vcan0's 0750 folder: permission denied, the hint")
    r = doc("reloaded")
    check(r is not None and r["reloads"] == 1, "after SIGHUP the same socket answers, reloads 1")
    check(text(run, "sock-after").strip() == "removed", "the stop removes the socket")
    check(rc("stopped") == "1", "tcestd status after the stop: exit 1")


def unit_status(run, check, text):
    """`tcestd status vcan0` against the installed unit (scenarios/unit.sh, unit_status)."""
    for name in ("rt-off", "rt-on"):
        d = os.path.join(run, name)
        check(text(d, "status.rc").strip() == "0" and re.search(r"^Ticks +: [1-9]", text(d, "status.txt"), re.M),
              f"{name}: tcestd status vcan0 answers under the unit (RuntimeDirectory=, the filter)")
        print(f"{name}: {text(d, 'status-stat.txt').strip()}")
    on = os.path.join(run, "rt-on")
    check(text(on, "status-stat.txt").split() ==
          ["/run/tcestd/vcan0", "tcestd-status", "750", "/run/tcestd/vcan0/status.sock", "tcestd-status", "660"],
          "rt-on: with Group=tcestd-status the runtime folder (0750) and the socket (0660) are that group's")
    check(text(on, "status-member.rc").strip() == "0" and "Ticks " in text(on, "status-member.txt"),
          "rt-on: a uid in tcestd-status (not the dynamic user, not root) may ask")
    off = text(os.path.join(run, "rt-off"), "status-stat.txt").split()
    check(len(off) == 6 and off[1] != "tcestd-status" and off[2] == "750" and off[5] == "660",
          "rt-off: the dynamic group's folder (0750) and socket (0660)")
