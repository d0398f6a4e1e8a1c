#!/usr/bin/env bash
# CI stage: builds the hal frame-decoder fuzzer with clang's libFuzzer (+ ASan, UBSan) and runs it for
# a bounded number of inputs from a small seed corpus. A crash, a sanitizer report or a failed
# invariant fails the stage (libFuzzer leaves the reproducer in the build folder).
#
#   LSPS_FUZZ_RUNS   inputs to run (default 200000)
#   LSPS_FUZZ_BUILD  build folder (default build/fuzz-hal)
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${LSPS_FUZZ_RUNS:-200000}
out=${LSPS_FUZZ_BUILD:-build/fuzz-hal}
mkdir -p "$out/seeds" "$out/corpus"
command -v clang++ >/dev/null || { echo "hal-fuzz: clang++ missing (Debian clang, libclang-rt-14-dev)" >&2; exit 1; }

srcs=(tests/hal/fuzz_frame_decoder.cpp
      hal/src/joint_bus.cpp hal/src/can/mit_protocol.cpp hal/src/can/mit_codec.cpp
      hal/src/can/error_frame.cpp hal/src/can/frame_socket.cpp hal/src/can/socketcan_bus.cpp
      hal/src/can/candump_log.cpp
      sim/drive_emulator/src/damped_inertia_plant.cpp sim/drive_emulator/src/drive_emulator.cpp)
bin="$out/hal_frame_fuzzer"
newest=$(ls -t "${srcs[@]}" hal/include/lsps/hal/*.hpp hal/include/lsps/hal/can/*.hpp | head -n1)
if [ ! -x "$bin" ] || [ "$newest" -nt "$bin" ]; then
  echo "hal-fuzz: building $bin"
  clang++ -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
    -Wall -Wextra -Werror -Ihal/include -Irt/include -Isim/drive_emulator/include \
    "${srcs[@]}" -o "$bin" -lpthread
fi

# Seeds: one valid reply, one command, a special, an error frame, a wrong-DLC and an RTR frame.
rec() {  # id(hex LE32 bytes) len data(8 bytes hex)
  printf "$1\\x$2\\x00\\x00\\x00$3"
}
rec '\x00\x00\x00\x00' 06 '\x01\x80\x00\x80\x08\x00\x00\x00' > "$out/seeds/reply"
rec '\x02\x00\x00\x00' 08 '\x85\x1e\x80\x00\xa4\x19\xa8\x00' > "$out/seeds/command"
rec '\x01\x00\x00\x00' 08 '\xff\xff\xff\xff\xff\xff\xff\xfc' > "$out/seeds/enable"
rec '\x04\x00\x00\x20' 08 '\x00\x10\x00\x00\x00\x00\x00\x00' > "$out/seeds/error"
{ rec '\x00\x00\x00\x00' 08 '\x01\x02\x03\x04\x05\x06\x07\x08'; rec '\x00\x00\x00\x40' 00 '\x00\x00\x00\x00\x00\x00\x00\x00'; } > "$out/seeds/malformed"

echo "hal-fuzz: $runs inputs"
start=$(date +%s)
set +e
(cd "$out" && ./hal_frame_fuzzer -runs="$runs" -max_len=1024 -seed=1 -print_final_stats=1 corpus seeds) \
  > "$out/fuzz.log" 2>&1
status=$?
set -e
grep -E 'stat::number_of_executed_units|stat::peak_rss_mb|^Done|ERROR|SUMMARY|crash-|Test unit written' "$out/fuzz.log" || true
[ "$status" -eq 0 ] || { echo "hal-fuzz: FAILED (exit $status), log: $out/fuzz.log" >&2; tail -n 30 "$out/fuzz.log" >&2; }
echo "hal-fuzz: done in $(( $(date +%s) - start )) s"
exit "$status"
