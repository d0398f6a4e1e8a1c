#!/usr/bin/env bash
# ctest entry of the HIL training test (issue 6): the arm-ik training over vcan in the VM
# (guest-hil-arm.sh), then the host-side checks of its results (check-hil-arm.py).
#
#   hil-arm-test.sh OUT LSPS_BINARY EMU_BINARY CONFIG JOINTS STEPS ROLLOUTS ITERATIONS
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=$1 joints=$5 iterations=$8
"$here/run-vm.sh" --out "$out" --job "$here/guest-hil-arm.sh" --timeout 200 -- "${@:2}"
python3 "$here/check-hil-arm.py" "$out" "$joints" "$iterations" | tee "$out/checks.txt"
