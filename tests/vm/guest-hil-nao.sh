#!/bin/sh
# The NAO HIL training job inside the VM (or on a host with vcan): a tiny `lsps train` of task
# nao-stand with the can backend against lsps-drive-emu running the Simbody NAO (--plant nao,
# lockstep, 25 drives on vcan0) with the sensor channel on (--sensor-frames: head / sole heights
# after every step, the plant-reset frame per episode), while candump records the wire. Results
# under OUT: run/, emu.json, candump.log, figures.txt. The checks run on the host (check-hil-nao.py).
#
# Arguments: OUT LSPS_BINARY EMU_BINARY CONFIG EPISODE_S ROLLOUTS ITERATIONS
out=$1
lsps=$2
emu=$3
config=$4
episode_s=$5
rollouts=$6
iterations=$7
set -u
mkdir -p "${TMPDIR:-/run/lsps-scratch}"  # scratch (a tmpfs in the VM; see build-initramfs.sh)
if [ -z "${LSPS_VCAN_READY:-}" ]; then
  ip link add dev vcan0 type vcan || exit 10
  ip link set vcan0 up || exit 11
fi
echo "guest: $(uname -r); $(ip -o link show vcan0 | sed 's/  */ /g')"

# candump as the independent witness (tmpfs, 16 MiB socket buffer: see guest-hil-arm.sh).
candump -L -r 16777216 vcan0 > "${TMPDIR:-/run/lsps-scratch}"/candump.log 2> "$out/candump.err" &
dump_pid=$!
rm -f "${TMPDIR:-/run/lsps-scratch}"/emu.ready
emu_start_ms=$(date +%s%3N)
"$emu" --plant nao --map vcan0:1-25 --mode lockstep --dt 0.01 --sensor-frames \
       --ready-file "${TMPDIR:-/run/lsps-scratch}"/emu.ready --stats-file "$out/emu.json" 2> "$out/emu.log" &
emu_pid=$!
i=0
while [ ! -s "${TMPDIR:-/run/lsps-scratch}"/emu.ready ]; do
  i=$((i + 1))
  [ $i -gt 600 ] && { echo "guest: lsps-drive-emu did not start"; cat "$out/emu.log"; exit 12; }
  sleep 0.05
done
emu_ready_ms=$(( $(date +%s%3N) - emu_start_ms ))
sleep 0.3

start_ms=$(date +%s%3N)
# The preset's nao.hold_mean_share stays: check-hil-nao.py recomputes each evaluation's return from
# the sensor sets of its hold as they went over the wire.
"$lsps" train --config "$config" --backend can --set can.interface=vcan0 \
        --set nao.episode_s="$episode_s" --set nao.hold_s=0.2 \
        --set nao.filmstrip= --rollouts "$rollouts" \
        --iterations "$iterations" --out "$out/run" -q > "$out/train.log" 2>&1
rc=$?
train_ms=$(( $(date +%s%3N) - start_ms ))
echo "guest: lsps train exit $rc in $train_ms ms"
cat "$out/train.log"

kill -TERM "$emu_pid"
wait "$emu_pid"
sleep 0.3
kill -TERM "$dump_pid"
wait "$dump_pid" 2>/dev/null
cp "${TMPDIR:-/run/lsps-scratch}"/candump.log "$out/candump.log"
{
  echo "emu_ready_ms $emu_ready_ms"
  echo "train_wall_ms $train_ms"
  echo "candump_lines $(wc -l < "$out/candump.log")"
} > "$out/figures.txt"
echo "guest: emulator: $(cat "$out/emu.json" 2>/dev/null)"
echo "guest: figures:"
cat "$out/figures.txt"
exit $rc
