#!/usr/bin/env bash
# The main job (README command 1): build lsps optimised, then train nao-stand with PePPcEr on the
# Simbody NAO in simulation — the RT loop (executor, lockstep virtual clock, allocation probe armed)
# against the plant behind the JointBus, and the learner thread doing the EM updates between
# episodes — from StandInit without demonstrations, 30 iterations × 20 rollouts. The run folder gets
# the settings, the rollout log, every policy, curve.csv/curve.png, summary.txt/json and a filmstrip.
#   bash scripts/main-job.sh [OUT_DIR=runs/main]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-runs/main}
if [ -e "$out" ]; then
  echo "main-job: $out exists; resume it with: build/release/apps/lsps train --resume $out" >&2
  exit 2
fi
cmake --preset release >/dev/null
cmake --build --preset release -j"$(nproc)" --target lsps
start=$(date +%s)
./build/release/apps/lsps train --config apps/configs/nao-stand.toml --out "$out"
echo "main-job: trained in $(( $(date +%s) - start )) s; results in $out:"
ls "$out"
cat "$out/summary.txt" 2>/dev/null || true
