#!/usr/bin/env bash
# Cross stage: builds the bare-metal Cortex-M7 firmware example (toolchain/firmware/) with Debian's
# arm-none-eabi toolchain, runs both images on qemu-system-arm (mps2-an500, semihosting), checks
# their actions against the host's run of the same scenario, and checks the budget image's flash,
# RAM, heap and stack. Exits non-zero on any failure. scripts/test.sh runs it.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${LSPS_CORTEX_M7_BUILD_DIR:-build/cortex-m7}
jobs=${LSPS_JOBS:-2}
cmake -S toolchain/firmware -B "$build" \
  -DCMAKE_TOOLCHAIN_FILE="$PWD/toolchain/arm-none-eabi-cortex-m7.cmake" >/dev/null
cmake --build "$build" -j"$jobs"
ctest --test-dir "$build" --output-on-failure --no-tests=error -V | grep -v '^[0-9]*: Test command'
