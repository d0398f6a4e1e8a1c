#!/usr/bin/env bash
# Builds and runs every test suite of lsps: the README's second command calls this (after setup.sh),
# and so does CI. Stages: dev (ASan+UBSan), tsan (concurrency tests), release (+ the Python tests, install,
# a consumer project and the installed Python package), cross builds under qemu (toolchain/), the
# SocketCAN VM bench (tests/vm/).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
stage() { printf '\n=== %s ===\n' "$*"; }

stage "dev: Debug, ASan + UBSan"
cmake --preset dev >/dev/null
cmake --build --preset dev -j"$jobs"
ctest --preset dev -j"$jobs" -LE 'vm|cross'

stage "tsan: lock-free channels and threads"
cmake --preset tsan >/dev/null
cmake --build --preset tsan -j"$jobs" --target lsps_tsan_tests
ctest --preset tsan -j"$jobs" -L tsan

stage "release: build, install, and a consumer project that links the installed package"
cmake --preset release >/dev/null
cmake --build --preset release -j"$jobs"
ctest --preset release -j"$jobs" -L 'release|vm'
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT  # the install tree serves only the consumer checks below
cmake --install build/release --prefix "$prefix" >/dev/null
rm -rf build/consumer
cmake -S tests/consumer -B build/consumer -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build build/consumer -j"$jobs"
ctest --test-dir build/consumer --output-on-failure
# The installed Python package (PREFIX/lib/pythonX.Y/site-packages/lsps) imports and learns, outside the build tree.
site=$(dirname "$(dirname "$(find "$prefix" -name '_lsps*.so' | head -n1)")")
(cd "$prefix" && PYTHONPATH="$site" /usr/bin/python3 -c '
import lsps, numpy as np
assert lsps.__file__.startswith("'"$prefix"'"), lsps.__file__
l = lsps.Learner(lsps.Settings().set("arm.joints", 4).set("arm.steps", 10).set("policy.features", 5).set("policy.latent", 2))
p = l.propose(lsps.Rng(1))
l.update([l.propose(lsps.Rng(k)).rollout(np.full(10, 0.5 + 0.01 * k)) for k in range(l.rollouts_per_update)])
print("installed python package:", lsps.__file__, l.name, "version", l.version)
')

# Further stages each area owns: fuzzing (tests/stages/), cross builds under qemu (toolchain/).
for script in tests/stages/*.sh toolchain/test-*.sh; do
  [ -e "$script" ] || continue
  stage "cross: $script"
  bash "$script"
done
stage "all test stages passed"
