#!/usr/bin/env bash
# The soak bench of issue 15 (not in CI): an hour (or DURATION_S) of `lsps train` over vcan in the
# VM with random faults injected (guest-soak.sh), then the figures (check-soak.py).
#
#   bench/soak/soak-vm.sh OUT [DURATION_S=3600] [SEED=1]
# Needs the release build: cmake --build --preset release --target lsps lsps-drive-emu
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=$1 duration=${2:-3600} seed=${3:-1}
# LSPS_BIN / EMU_BIN: other binaries (e.g. copies, so that a rebuild during the hour changes nothing).
"$root/tests/vm/run-vm.sh" --out "$out" --job "$here/guest-soak.sh" --timeout $((duration + 600)) -- \
  "${LSPS_BIN:-$root/build/release/apps/lsps}" "${EMU_BIN:-$root/build/release/sim/drive_emulator/lsps-drive-emu}" \
  "$root/apps/configs/arm-ik.toml" "$duration" "$seed"
python3 "$here/check-soak.py" "$out" | tee "$out/checks.txt"
