#!/bin/sh
# The HIL training job inside the VM (or on a host with vcan): a short `lsps train` of task arm-ik
# with the can backend against lsps-drive-emu (damped-inertia drives, lockstep) on vcan0, while
# candump records the wire. Results under OUT: run/ (the run folder), emu.json (the emulator's
# counters), candump.log, figures.txt. The checks run on the host (check-hil-arm.py).
#
# Arguments: OUT LSPS_BINARY EMU_BINARY CONFIG JOINTS STEPS ROLLOUTS ITERATIONS
out=$1
lsps=$2
emu=$3
config=$4
joints=$5
steps=$6
rollouts=$7
iterations=$8
set -u
mkdir -p "${TMPDIR:-/run/lsps-scratch}"  # scratch (a tmpfs in the VM; see build-initramfs.sh)
if [ -z "${LSPS_VCAN_READY:-}" ]; then
  ip link add dev vcan0 type vcan || exit 10
  ip link set vcan0 up || exit 11
fi
echo "guest: $(uname -r); $(ip -o link show vcan0 | sed 's/  */ /g')"

# candump as the independent witness of the wire (every frame on vcan0, candump -l format).
# On tmpfs with a large socket buffer (-r, root: SO_RCVBUFFORCE): written straight to the 9p share
# with the default buffer, candump in the 1-vCPU VM kept only a third of ~80 000 frames.
candump -L -r 16777216 vcan0 > "${TMPDIR:-/run/lsps-scratch}"/candump.log 2> "$out/candump.err" &
dump_pid=$!
# The drives start disabled (no --enabled): the controller's enable frames must reach them.
rm -f "${TMPDIR:-/run/lsps-scratch}"/emu.ready
"$emu" --map "vcan0:1-$joints" --mode lockstep --dt 0.01 \
       --ready-file "${TMPDIR:-/run/lsps-scratch}"/emu.ready --stats-file "$out/emu.json" 2> "$out/emu.log" &
emu_pid=$!
i=0
while [ ! -s "${TMPDIR:-/run/lsps-scratch}"/emu.ready ]; do
  i=$((i + 1))
  [ $i -gt 200 ] && { echo "guest: lsps-drive-emu did not start"; cat "$out/emu.log"; exit 12; }
  sleep 0.05
done
sleep 0.3  # candump has had its socket bound long before (it started first); this is margin

start_ms=$(date +%s%3N)
"$lsps" train --config "$config" --backend can --set can.interface=vcan0 \
        --set arm.joints="$joints" --set arm.steps="$steps" --rollouts "$rollouts" \
        --iterations "$iterations" --out "$out/run" -q > "$out/train.log" 2>&1
rc=$?
train_ms=$(( $(date +%s%3N) - start_ms ))
echo "guest: lsps train exit $rc in $train_ms ms"
cat "$out/train.log"

kill -TERM "$emu_pid"
wait "$emu_pid"
sleep 0.3  # candump drains what is still queued on its socket
kill -TERM "$dump_pid"
wait "$dump_pid" 2>/dev/null
cp "${TMPDIR:-/run/lsps-scratch}"/candump.log "$out/candump.log"
{
  echo "train_wall_ms $train_ms"
  echo "candump_lines $(wc -l < "$out/candump.log")"
  echo "guest_rmem_max $(cat /proc/sys/net/core/rmem_max)"
} > "$out/figures.txt"
echo "guest: emulator: $(cat "$out/emu.json" 2>/dev/null)"
echo "guest: figures:"
cat "$out/figures.txt"
exit $rc
