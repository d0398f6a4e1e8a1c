#!/usr/bin/env bash
# Cross stage: builds rt/, hal/, learner/ and their GoogleTest suites for aarch64 (Debian's
# g++-aarch64-linux-gnu) and runs them on this machine through qemu-user, from ctest.
# Exits non-zero if the configure, the build, or any test fails. scripts/test.sh runs it.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${LSPS_AARCH64_BUILD_DIR:-build/aarch64}
jobs=${LSPS_JOBS:-2}

# -O2 like the release preset (without -g: debug info doubles the cross build time). apps/, bench/
# and sim/nao are host-only (no arm64 Simbody or Google Benchmark here; the toolchain file turns
# sim/nao off); sim/arm and sim/drive_emulator are built because the hal and learner tests use them.
cmake -S . -B "$build" -DCMAKE_TOOLCHAIN_FILE=toolchain/aarch64-linux-gnu.cmake \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" \
  -DLSPS_BUILD_APPS=OFF -DLSPS_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j"$jobs"

# Tests excluded under qemu-user, each for a stated reason (nothing else is skipped):
#  - label vm: the SocketCAN bench boots its own Linux VM with vcan interfaces (tests/vm/); it is
#    a stage of its own, not a user-mode emulation test.
exclude_labels='vm'
# One test at a time: some hal tests give a drive cycle a 20 ms wall-clock deadline, which qemu-user
# meets alone but not always beside another emulated test on 2 busy cores.
ctest --test-dir "$build" -j1 --output-on-failure --no-tests=error -LE "$exclude_labels"

# The programs ctest ran are aarch64 executables (not host ones that slipped through).
for exe in "$build"/tests/*/lsps_*_tests; do
  [ -e "$exe" ] || continue
  machine=$(readelf -h "$exe" | sed -n 's/^ *Machine: *//p')
  [ "$machine" = AArch64 ] || { echo "$exe is not an aarch64 program ($machine)" >&2; exit 1; }
  echo "aarch64: $(basename "$exe"): $(ctest --test-dir "$build" -N -LE "$exclude_labels" -R '.' -V 2>/dev/null | grep -c "/$(basename "$exe")\" ") tests"
done
