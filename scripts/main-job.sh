#!/usr/bin/env bash
# The main job (README command 1): build lsps optimised and run the learning run in simulation.
# Until the learning parts land this is the real-time core's demo: the executor in its 1 kHz loop
# for a few seconds, printing wake-up latency statistics beside cyclictest's.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-runs/main}
mkdir -p "$out"
cmake --preset release >/dev/null
cmake --build --preset release -j"$(nproc)" --target lsps_bench_latency
./build/release/bench/rt/lsps_bench_latency 5 | tee "$out/latency.txt"
echo "results in $out"
