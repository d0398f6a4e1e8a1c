#!/bin/sh
# The fault-injection job inside the VM (issue 15): the real `lsps train` over vcan0 against
# lsps-drive-emu while faults are injected from outside, the way a robot's bus fails:
#   A. one training run of arm-ik (--backend can) with, in turn once learning is under way:
#      garbage frames and two error frames (error-passive, bus-off) from cansend; the emulator
#      stopped (SIGSTOP) for 0.6 s, so that every drive is silent for ~60 cycles; the emulator
#      killed (SIGKILL) and started again (its drives come back disabled).
#   B. a second run stopped with SIGTERM mid-run (must end within about one episode, drives
#      disabled), then resumed to its end.
#   C. a disk that fills up: the run folder on a 1.6 MiB tmpfs (the sim backend; ENOSPC for real),
#      then the tmpfs grown and the run resumed.
# Every lsps command runs under `timeout`: exit 124 means it hung. Results under OUT (fault/, stop/,
# full/: run folders, emulator counters, logs; figures.txt); the checks run on the host
# (check-faults.py).
#
# Arguments: OUT LSPS_BINARY EMU_BINARY CONFIG
out=$1
lsps=$2
emu=$3
config=$4
set -u
scratch=${TMPDIR:-/run/lsps-scratch}
mkdir -p "$scratch"
if [ -z "${LSPS_VCAN_READY:-}" ]; then
  ip link add dev vcan0 type vcan || exit 10
  ip link set vcan0 up || exit 11
fi
echo "guest: $(uname -r); $(ip -o link show vcan0 | sed 's/  */ /g')"
joints=6
now_ms() { date +%s%3N; }

# Starts the emulator (drives disabled until the enable frame) and waits until its sockets are bound.
start_emu() {  # $1: stats file
  rm -f "$scratch/emu.ready"
  "$emu" --map "vcan0:1-$joints" --mode lockstep --dt 0.01 \
         --ready-file "$scratch/emu.ready" --stats-file "$1" 2>> "$out/emu.log" &
  emu_pid=$!
  i=0
  while [ ! -s "$scratch/emu.ready" ]; do
    i=$((i + 1))
    [ $i -gt 400 ] && { echo "guest: lsps-drive-emu did not start"; cat "$out/emu.log"; exit 12; }
    sleep 0.02
  done
}

# Waits until the run folder's curve has at least $2 lines (header + rows) or the train process
# $3 has ended; returns 1 if it ended first.
wait_curve() {
  while [ "$(cat "$1/curve.csv" 2>/dev/null | wc -l)" -lt "$2" ]; do
    kill -0 "$3" 2>/dev/null || return 1
    sleep 0.05
  done
  return 0
}

train_can() {  # $1: run folder, $2: iterations; extra arguments after. Run it as a background job.
  dir=$1 iters=$2
  shift 2
  # exec: the background job's pid is then timeout's, which hands a SIGTERM on to lsps
  exec timeout -s KILL 240 "$lsps" train --config "$config" --backend can --set can.interface=vcan0 \
      --set arm.joints=$joints --set arm.steps=30 --rollouts 6 --iterations "$iters" --out "$dir" -q "$@"
}

# ---- A. faults during one training run ---------------------------------------------------------
mkdir -p "$out/fault"
start_emu "$out/fault/emu-1.json"
start_ms=$(now_ms)
train_can "$out/fault/run" 14 > "$out/fault/train.log" 2>&1 &
train_pid=$!
log() { echo "$(( $(now_ms) - start_ms )) $*" >> "$out/fault/injections.txt"; }

if wait_curve "$out/fault/run" 3 $train_pid; then
  log garbage
  cansend vcan0 000#0102              # a reply id with the wrong length
  cansend vcan0 000#070000000000      # a reply of drive 7, which is not on the bus
  cansend vcan0 000#R                 # a remote frame on the reply id
  cansend vcan0 123#00                # an id nobody uses: the kernel filter drops it
  cansend vcan0 12345678#00           # an extended id: dropped by the filter too
  cansend vcan0 20000004#0010000000000000   # error frame: controller, RX error-passive
  cansend vcan0 20000040#0000000000000000   # error frame: bus-off
else
  log "train ended before the garbage"
fi
if wait_curve "$out/fault/run" 6 $train_pid; then
  log stop-emulator
  kill -STOP "$emu_pid"
  sleep 0.6
  kill -CONT "$emu_pid"
  log continue-emulator
else
  log "train ended before the stop"
fi
if wait_curve "$out/fault/run" 9 $train_pid; then
  log kill-emulator
  kill -KILL "$emu_pid"
  wait "$emu_pid" 2>/dev/null
  sleep 0.3
  start_emu "$out/fault/emu-2.json"
  log restarted-emulator
else
  log "train ended before the kill"
fi
wait $train_pid
echo "$?" > "$out/fault/exit_code"
log "train exit $(cat "$out/fault/exit_code")"
kill -TERM "$emu_pid"
wait "$emu_pid" 2>/dev/null
echo "guest: A: $(cat "$out/fault/injections.txt" | tr '\n' ';')"
cat "$out/fault/train.log"

# ---- B. SIGTERM mid-run, then resume -----------------------------------------------------------
mkdir -p "$out/stop"
start_emu "$out/stop/emu-1.json"
train_can "$out/stop/run" 40 > "$out/stop/train.log" 2>&1 &
train_pid=$!
if wait_curve "$out/stop/run" 3 $train_pid; then
  term_ms=$(now_ms)
  kill -TERM $train_pid
  wait $train_pid
  echo "$?" > "$out/stop/exit_code"
  echo "$(( $(now_ms) - term_ms ))" > "$out/stop/stop_ms"
else
  wait $train_pid
  echo "$?" > "$out/stop/exit_code"
  echo "-1" > "$out/stop/stop_ms"
fi
kill -TERM "$emu_pid"
wait "$emu_pid" 2>/dev/null
cp "$out/stop/run/curve.csv" "$out/stop/curve-at-stop.csv" 2>/dev/null
start_emu "$out/stop/emu-2.json"
timeout -s KILL 240 "$lsps" train --resume "$out/stop/run" -q > "$out/stop/resume.log" 2>&1
echo "$?" > "$out/stop/resume_exit_code"
kill -TERM "$emu_pid"
wait "$emu_pid" 2>/dev/null
echo "guest: B: exit $(cat "$out/stop/exit_code") after $(cat "$out/stop/stop_ms") ms; resume exit $(cat "$out/stop/resume_exit_code")"

# ---- C. a disk that fills up -------------------------------------------------------------------
full="$scratch/full"  # the host root is read-only in the guest; the scratch tmpfs is not
mkdir -p "$out/full" "$full"
mount -t tmpfs -o size=1600k lsps-full "$full" || exit 13
timeout -s KILL 120 "$lsps" train --task arm-ik --iterations 30 --rollouts 10 --set arm.joints=10 \
    --set arm.steps=30 --set policy.features=8 --out "$full"/run -q > "$out/full/train.log" 2>&1
echo "$?" > "$out/full/exit_code"
df -k "$full" | tail -n1 > "$out/full/df-at-stop.txt"
ls -la "$full"/run > "$out/full/ls-at-stop.txt"
cp -r "$full"/run "$out/full/at-stop"
mount -o remount,size=64m "$full" || exit 14
timeout -s KILL 120 "$lsps" train --resume "$full"/run -q > "$out/full/resume.log" 2>&1
echo "$?" > "$out/full/resume_exit_code"
cp -r "$full"/run "$out/full/resumed"
umount "$full"
echo "guest: C: exit $(cat "$out/full/exit_code"), resume exit $(cat "$out/full/resume_exit_code")"
cat "$out/full/train.log"
exit 0
