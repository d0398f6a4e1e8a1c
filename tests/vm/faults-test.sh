#!/usr/bin/env bash
# ctest entry of the fault-injection test (issue 15): guest-faults.sh in the VM (faults over vcan
# against lsps train + lsps-drive-emu, SIGTERM, a full disk), then the host-side checks.
#
#   faults-test.sh OUT LSPS_BINARY EMU_BINARY CONFIG
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=$1
"$here/run-vm.sh" --out "$out" --job "$here/guest-faults.sh" --timeout 400 -- "${@:2}"
python3 "$here/check-faults.py" "$out" 6 | tee "$out/checks.txt"
