# `tcestd status` against a running `tcestd run` on vcan0 (docs/live.md, "Status"): the screen
# and the JSON during a drive, by socket path, by instance name and as the only instance; a
# client that never sends, one that never reads and one that sends garbage while the ticks are
# counted; the socket's group (a uid in it may ask, one outside may not, by path or when it
# looks for the only instance); a reload; the socket removed at the stop. check_status.py
# asserts on what this writes.
build=$1 src=$2
. "$src/tests/vm/lib.sh"
sock=/run/tcestd/vcan0/status.sock
make_config /tmp/st timer vcan0
cp /tmp/st/cfg.yaml /tmp/st/example_4wd.dbc "$out/"
mkdir -p /tmp/st/state /run/tcestd/vcan0
# The runtime folder as the unit's RuntimeDirectoryMode=0750 leaves it, of the daemon's group.
chmod 0755 /run/tcestd
chgrp 4321 /run/tcestd/vcan0
chmod 0750 /run/tcestd/vcan0
# The daemon as root with group 4321 (what Group= in a unit drop-in gives it): the socket's
# group, mode 0660; its place from $RUNTIME_DIRECTORY, as the unit's RuntimeDirectory= sets it.
RUNTIME_DIRECTORY=/run/tcestd/vcan0 setpriv --regid 4321 --clear-groups "$tcestd" run -c /tmp/st/cfg.yaml --state-dir /tmp/st/state \
  2>>"$out/daemon.err" &
daemon=$!
wait_for "$out/daemon.err" "ready: " 20
grep -q "status: answering on $sock" "$out/daemon.err" || fail "no status socket: $(grep status "$out/daemon.err")"
stat -c '%u:%g %a' "$sock" >"$out/sock-stat"

# ask NAME ARGS...: tcestd status ARGS, its output in NAME.txt and exit code in NAME.rc.
ask() {
  local name=$1 rc=0
  shift
  "$tcestd" status "$@" >"$out/$name.txt" 2>&1 || rc=$?
  echo "$rc" >"$out/$name.rc"
}
ask idle --socket "$sock"
canplayer -I "$drive" vcan0=can0 &
player=$!
sleep 2
ask text vcan0
ask json --json --socket "$sock"
ask only --json
ask bad-instance nosuch

# Hostile clients, and 12 JSON requests 0.25 s apart meanwhile (ticks and reply times).
python3 - "$sock" "$out/hostile.json" <<'PY'
import json, os, socket, sys, time
sock, result = sys.argv[1:3]
def connect():
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.connect(sock)
    return s
silent = connect()                      # never sends
deaf = connect(); deaf.sendall(b"json\n")  # never reads
garbage = connect(); garbage.sendall(os.urandom(4096).replace(b"\n", b"."))  # no line end
t0 = time.monotonic()
polls = []
for _ in range(12):
    a = time.monotonic()
    c = connect()
    c.sendall(b"json\n")
    reply = b""
    while k := c.recv(65536):
        reply += k
    c.close()
    b = time.monotonic()
    polls.append({"t": a - t0, "reply_s": b - a, "ticks": json.loads(reply)["tick"]["ticks"]})
    time.sleep(0.25)
def closed(s, wait):
    s.settimeout(wait)
    data = b""
    try:
        while True:
            k = s.recv(65536)
            if not k:
                return True, data.decode(errors="replace")
            data += k
    except OSError as e:
        return False, f"{data.decode(errors='replace')} ({e})"
out = {"polls": polls}
out["silent_closed"], out["silent_got"] = closed(silent, 5)
out["silent_closed_after_s"] = time.monotonic() - t0
out["garbage_closed"], out["garbage_got"] = closed(garbage, 5)
out["deaf_closed"], deaf_got = closed(deaf, 5)
out["deaf_got_json"] = deaf_got.startswith("{")
json.dump(out, open(result, "w"), indent=1)
PY

# Group access: a uid in the socket's group may ask, one outside may not.
rc=0
setpriv --reuid 1000 --regid 1000 --groups 4321 "$tcestd" status --socket "$sock" >"$out/member.txt" 2>&1 || rc=$?
echo "$rc" >"$out/member.rc"
rc=0
setpriv --reuid 1001 --regid 1001 --clear-groups "$tcestd" status --socket "$sock" >"$out/outsider.txt" 2>&1 || rc=$?
echo "$rc" >"$out/outsider.rc"
rc=0
setpriv --reuid 1001 --regid 1001 --clear-groups "$tcestd" status >"$out/outsider-found.txt" 2>&1 || rc=$?
echo "$rc" >"$out/outsider-found.rc"
wait "$player"
alive "after the hostile clients"

kill -HUP "$daemon"
wait_for "$out/daemon.err" "reloading: restarting the loop" 10
# Asked until the loop after the reload has published (within 20 s).
for _ in $(seq 80); do
  ask reloaded --json --socket "$sock"
  grep -q '"reloads":1,' "$out/reloaded.txt" && break
  sleep 0.25
done
stop_daemon
[ -e "$sock" ] && echo present >"$out/sock-after" || echo removed >"$out/sock-after"
ask stopped --socket "$sock"
grep -E "summary" "$out/daemon.err"
