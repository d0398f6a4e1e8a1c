#!/usr/bin/env bash
# ctest entry of the NAO HIL training test (issue 6): a tiny nao-stand training over vcan in the
# VM against lsps-drive-emu --plant nao (guest-hil-nao.sh), then the host-side checks
# (check-hil-nao.py).
#
#   hil-nao-test.sh OUT LSPS_BINARY EMU_BINARY CONFIG EPISODE_S ROLLOUTS ITERATIONS
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=$1 rollouts=$6 iterations=$7
"$here/run-vm.sh" --out "$out" --job "$here/guest-hil-nao.sh" --timeout 200 -- "${@:2}"
python3 "$here/check-hil-nao.py" "$out" "$rollouts" "$iterations" | tee "$out/checks.txt"
