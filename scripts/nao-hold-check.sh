#!/usr/bin/env bash
# Does a learned one-leg stand stay? Plays each run folder's final policy (policy.lsps) with the
# run's own settings, its last command then held for HOLD_S seconds before the reward is taken
# (nao.hold_s), and prints one row per run: the head fraction, the lowest right-sole corner and the
# task's success at the hold's end, then how many runs stayed a success and how many fell.
#
#   scripts/nao-hold-check.sh HOLD_S RUN_DIR...        e.g. scripts/nao-hold-check.sh 2 runs/seeds/seed-*/
#
# Needs build/release/apps/lsps (cmake --build --preset release --target lsps), or LSPS=path.
set -euo pipefail
hold_s=${1:?usage: nao-hold-check.sh HOLD_S RUN_DIR...}
shift
lsps=${LSPS:-$(dirname "$0")/../build/release/apps/lsps}
stayed=0
fell=0
runs=0
printf '%-28s %8s %10s %8s\n' run head clear_cm success
for run in "$@"; do
  run=${run%/}
  [[ -f "$run/policy.lsps" ]] || continue
  out=$("$lsps" play --run "$run" --policy "$run/policy.lsps" --set "nao.hold_s=$hold_s")
  head=$(awk '$1 == "head_fraction" {print $3}' <<<"$out")
  clear=$(awk '$1 == "right_foot_min_m" {printf "%.1f", 100 * $3}' <<<"$out")
  success=$(awk '$1 == "success" {print $3}' <<<"$out")
  printf '%-28s %8.3f %10s %8s\n' "$(basename "$run")" "$head" "$clear" "$success"
  runs=$((runs + 1))
  [[ "$success" == 1 ]] && stayed=$((stayed + 1))
  awk -v h="$head" 'BEGIN {exit !(h < 0.5)}' && fell=$((fell + 1))
done
echo "held ${hold_s} s: ${stayed} of ${runs} runs still a success; ${fell} fell (head < 0.5 of StandInit)"
