#!/usr/bin/env bash
# Runs the nao-stand preset on a list of seeds (at most JOBS trainings at once, niced) and tabulates
# each run with scripts/nao-seed-table.py: first rollout count at which the mean policy is a success,
# evaluations after it that fall or fail, final clearance.
#   scripts/nao-seed-sweep.sh OUT SEED... [-- --set key=value ...]
# Environment: LSPS (default build/release/apps/lsps), CONFIG (default apps/configs/nao-stand.toml),
# JOBS (default 2). A seed whose OUT/seed-S/summary.json exists is not run again.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
lsps="${LSPS:-$here/build/release/apps/lsps}"
config="${CONFIG:-$here/apps/configs/nao-stand.toml}"
jobs="${JOBS:-2}"
[[ $# -ge 2 ]] || { echo "usage: $0 OUT SEED... [-- --set key=value ...]" >&2; exit 2; }
out="$1"; shift
seeds=()
while [[ $# -gt 0 && "$1" != "--" ]]; do seeds+=("$1"); shift; done
[[ $# -gt 0 ]] && shift
extra=("$@")
mkdir -p "$out"
run_one() {
  local s="$1"; shift
  local dir="$out/seed-$s"
  [[ -f "$dir/summary.json" ]] && return 0
  rm -rf "$dir"
  nice -n 10 "$lsps" train --config "$config" --seed "$s" --set nao.filmstrip= "$@" --out "$dir" -q \
    > "$out/seed-$s.log" 2>&1 || echo "seed $s: lsps exited $?" >&2
}
export -f run_one
export out lsps config
printf '%s\n' "${seeds[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {} "${extra[@]}"
python3 "$here/scripts/nao-seed-table.py" "$out" "${seeds[@]}" | tee "$out/table.md"
