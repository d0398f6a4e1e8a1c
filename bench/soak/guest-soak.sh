#!/bin/sh
# The soak job inside the VM (issue 15; not in CI): `lsps train` of arm-ik over vcan0 against
# lsps-drive-emu for DURATION_S seconds while a random fault is injected every 4–15 s: a burst of
# garbage and error frames, the emulator stopped for 0.2–2 s, the emulator killed and restarted,
# or lsps itself stopped with SIGTERM and resumed. A run that makes no progress (its rollout log
# does not grow) for 90 s counts as a hang and is killed. lsps's resident memory is sampled every
# 5 s. Results under OUT: run/ (the run folder), injections.txt, rss.txt, sessions.txt,
# figures.txt; bench/soak/check-soak.py reads them.
#
# Arguments: OUT LSPS_BINARY EMU_BINARY CONFIG DURATION_S SEED
out=$1
lsps=$2
emu=$3
config=$4
duration_s=$5
seed=$6
set -u
scratch=${TMPDIR:-/run/lsps-scratch}
mkdir -p "$scratch"
if [ -z "${LSPS_VCAN_READY:-}" ]; then
  ip link add dev vcan0 type vcan || exit 10
  ip link set vcan0 up || exit 11
fi
joints=6
now_s() { date +%s; }
start_s=$(now_s)
# A small deterministic random number generator (awk's srand/rand): next_rand BOUND sets R to an
# integer in [0, BOUND). Not a $(...) function: the draw counter must survive the call.
draws=0
next_rand() {
  draws=$((draws + 1))
  R=$(awk -v s="$seed" -v d="$draws" -v b="$1" 'BEGIN { srand(s * 7919 + d); print int(rand() * b) }')
}
log() { echo "$(( $(now_s) - start_s )) $*" >> "$out/injections.txt"; }

start_emu() {
  rm -f "$scratch/emu.ready"
  "$emu" --map "vcan0:1-$joints" --mode lockstep --dt 0.01 --ready-file "$scratch/emu.ready" \
         --stats-file "$out/emu-last.json" 2>> "$out/emu.log" &
  emu_pid=$!
  i=0
  while [ ! -s "$scratch/emu.ready" ]; do
    i=$((i + 1))
    [ $i -gt 600 ] && { echo "soak: lsps-drive-emu did not start"; exit 12; }
    sleep 0.02
  done
}

sessions=0
start_train() {
  sessions=$((sessions + 1))
  if [ $sessions -eq 1 ]; then
    "$lsps" train --config "$config" --backend can --set can.interface=vcan0 --set arm.joints=$joints \
        --set arm.steps=30 --rollouts 8 --iterations 100000 --out "$out/run" -q >> "$out/train.log" 2>&1 &
  else
    "$lsps" train --resume "$out/run" -q >> "$out/train.log" 2>&1 &
  fi
  train_pid=$!
}

end_train() {  # SIGTERM, and the exit code into sessions.txt
  kill -TERM "$train_pid" 2>/dev/null
  t0=$(now_s)
  while kill -0 "$train_pid" 2>/dev/null; do
    if [ $(( $(now_s) - t0 )) -gt 30 ]; then
      kill -KILL "$train_pid"
      echo "hang: no exit 30 s after SIGTERM" >> "$out/hangs.txt"
    fi
    sleep 0.1
  done
  wait "$train_pid"
  echo "session $sessions exit $?" >> "$out/sessions.txt"
}

start_emu
start_train
last_size=0
last_growth_s=$(now_s)
next_rand 12
next_fault_s=$(( $(now_s) + 4 + R ))
next_rss_s=$(now_s)
: > "$out/rss.txt"
while [ $(( $(now_s) - start_s )) -lt "$duration_s" ]; do
  sleep 0.2
  t=$(now_s)
  if ! kill -0 "$train_pid" 2>/dev/null; then
    wait "$train_pid"
    echo "session $sessions ended by itself: exit $?" >> "$out/sessions.txt"
    start_train
  fi
  size=$(stat -c %s "$out/run/rollouts.lsrl" 2>/dev/null || echo 0)
  if [ "$size" -ne "$last_size" ]; then
    last_size=$size
    last_growth_s=$t
  elif [ $((t - last_growth_s)) -gt 90 ]; then
    echo "$((t - start_s)) hang: the log did not grow for 90 s" >> "$out/hangs.txt"
    kill -KILL "$train_pid"
    wait "$train_pid"
    start_train
    last_growth_s=$t
  fi
  if [ "$t" -ge "$next_rss_s" ]; then
    rss=$(awk '/VmRSS/ { print $2 }' "/proc/$train_pid/status" 2>/dev/null)
    [ -n "$rss" ] && echo "$((t - start_s)) $sessions $rss" >> "$out/rss.txt"
    next_rss_s=$((t + 5))
  fi
  [ "$t" -lt "$next_fault_s" ] && continue
  next_rand 12
  next_fault_s=$((t + 4 + R))
  next_rand 4
  case $R in
    0)
      log garbage
      cansend vcan0 000#0102
      cansend vcan0 000#070000000000
      cansend vcan0 000#R
      cansend vcan0 20000004#0010000000000000
      cansend vcan0 20000040#0000000000000000
      ;;
    1)
      next_rand 1800
      pause_ms=$((200 + R))
      log "stop-emulator $pause_ms"
      kill -STOP "$emu_pid"
      sleep "$(awk -v m="$pause_ms" 'BEGIN { print m / 1000 }')"
      kill -CONT "$emu_pid"
      ;;
    2)
      log kill-emulator
      kill -KILL "$emu_pid"
      wait "$emu_pid" 2>/dev/null
      start_emu
      ;;
    3)
      log restart-lsps
      end_train
      start_train
      ;;
  esac
done
end_train
kill -TERM "$emu_pid"
wait "$emu_pid" 2>/dev/null
{
  echo "duration_s $(( $(now_s) - start_s ))"
  echo "sessions $sessions"
} > "$out/figures.txt"
exit 0
