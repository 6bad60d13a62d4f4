# Faults while running: interface down/up, deleted and re-created, malformed frames and
# error frames. The daemon (the allocation-counting build) must survive each and report it.
build=$1 src=$2
TCESTD=$build/daemon/tcestd-alloccount
. "$src/tests/vm/lib.sh"
make_config /tmp/cfg timer vcan0
# The learned state saved every second: the writer thread works through the faults, inside
# the allocation-counting window.
printf 'live:\n  state_save_period_s: 1\n' >>/tmp/cfg/cfg.yaml
# A message checked for integrity (docs/configuration.md): a 4-bit counter in byte 6 and a
# CRC-8 SAE J1850 of bytes 0-6 in byte 7. No role reads it; the kernel filter lets it in.
cat >>/tmp/cfg/cfg.yaml <<'EOF'
integrity:
  - id: 0x3F0
    counter: {start_bit: 48, length: 4}
    checksum: {algorithm: crc8_sae_j1850, start_bit: 56, length: 8}
EOF
mkdir -p /tmp/state
DAEMON_ARGS="--state-dir /tmp/state"
record "$out/out1.log"
sleep 0.3
start_daemon /tmp/cfg/cfg.yaml
# The drive in a loop: canplayer exits when the interface goes away, and starts again.
(while [ ! -e /tmp/stop-feed ]; do canplayer -I "$drive" vcan0=can0 2>/dev/null || true; sleep 0.05; done) &
feed=$!
sleep 2.5
alive "before the faults"

mark down
ip link set vcan0 down
sleep 1
mark up
ip link set vcan0 up
sleep 2
alive "after down/up"
wait_for "$out/daemon.err" "vcan0: down -> up" 5

mark del
ip link del vcan0
stop_recorder "$out/out1.log"   # candump leaves on ENODEV anyway
sleep 1
ip link add dev vcan0 type vcan
ip link set vcan0 up
record "$out/out2.log"
mark readd
wait_for "$out/daemon.err" "interface back: socket re-created" 5
sleep 2
alive "after delete/re-create"

mark malformed
for i in 1 2 3 4 5; do
  cansend vcan0 0B0#0011          # WHEEL_SPEEDS with 2 bytes instead of 8
  cansend vcan0 123#1122334455    # an identifier nobody uses (filtered by the kernel)
  cansend vcan0 0B0#R             # a remote request
done
# Bad checksums: counters 0-4 with good CRCs (tests/vm/check.py recomputes them), 5-9 with
# the CRC's low bit flipped, counter 4 again three times (a frozen sender), then 7 (two
# frames lost).
for f in 3F0#11223344556600DA 3F0#11223344556601C7 3F0#11223344556602E0 3F0#11223344556603FD \
         3F0#11223344556604AE 3F0#11223344556605B2 3F0#1122334455660695 3F0#1122334455660788 \
         3F0#1122334455660833 3F0#112233445566092E 3F0#11223344556604AE 3F0#11223344556604AE \
         3F0#11223344556604AE 3F0#1122334455660789; do
  cansend vcan0 "$f"
done
sleep 0.3
mark passive
cansend vcan0 20000004#0020000000000000   # controller: TX passive
sleep 0.5
mark busoff
cansend vcan0 20000040#0000000000000000   # bus-off
sleep 0.5
mark restarted
cansend vcan0 20000100#0000000000000000   # controller restarted
sleep 2
alive "after malformed and error frames"

# A full transmit queue: a token bucket of about one frame per second in front of vcan0 makes
# the kernel refuse the daemon's frames (ENOBUFS); the loop must drop, count and go on.
mark txfull
tc qdisc add dev vcan0 root tbf rate 1kbit burst 128 limit 64
sleep 1.5
tc qdisc del dev vcan0 root
mark txfree
sleep 1.5
alive "after the full transmit queue"
mark end

touch /tmp/stop-feed
wait "$feed" || true
stop_daemon
stop_recorder "$out/out2.log"
grep -E "summary|allocations" "$out/daemon.err"
