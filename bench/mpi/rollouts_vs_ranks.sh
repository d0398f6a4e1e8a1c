#!/usr/bin/env bash
# Rollouts per second of one `lsps train` against the number of MPI ranks K (K = 1: one process;
# K >= 2: rank 0 learns, K − 1 worker ranks run the episodes), the bytes that cross the wire per
# iteration, and the speedup projected for 8 and 64 workers from those measurements.
#
#   bash bench/mpi/rollouts_vs_ranks.sh [OUT] [ITERATIONS] [RANKS...]     (defaults: a temp dir, 6, 1 2 3)
#   LSPS=build/release/apps/lsps  CONFIG=apps/configs/nao-stand.toml  MAIN_JOB=1 (also the whole main job at K = 3)
#
# Each K runs the same run (same seed: byte-identical policies, checked here too), so the figures
# differ only by where the episodes ran. On this 2-core machine K = 3 puts two workers (each an RT
# thread in lockstep with its Simbody plant) on two cores beside rank 0, which mostly sleeps.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$(mktemp -d)}
iters=${2:-6}
shift $(( $# > 2 ? 2 : $# )) || true
ranks=("$@"); [ ${#ranks[@]} -gt 0 ] || ranks=(1 2 3)
lsps=${LSPS:-$here/build/release/apps/lsps}
config=${CONFIG:-$here/apps/configs/nao-stand.toml}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
mkdir -p "$out"
field() { python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); v=d
for k in sys.argv[2].split("."): v=v.get(k, 0) if isinstance(v, dict) else 0
print(v)' "$1" "$2"; }

# rollouts/s: all episodes over the session's wall time (start-up included: the worker ranks build
# their plants after rank 0 sent the settings); steady: sample rollouts between the first and the last
# point of the curve over the time between them.
steady() { python3 -c 'import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); a,b=r[0],r[-1]
print("%.1f" % ((int(b["rollouts"])-int(a["rollouts"]))/(float(b["wall_s"])-float(a["wall_s"]))))' "$1"; }
printf '%-3s %-8s %-9s %-11s %-11s %-15s %-15s\n' K workers wall_s rollouts/s steady/s bytes_out/iter bytes_in/iter
declare -A rate
for k in "${ranks[@]}"; do
  dir=$out/k$k
  rm -rf "$dir"
  args=(train --config "$config" --set run.iterations="$iters" --set nao.filmstrip= --quiet --out "$dir")
  if [ "$k" -eq 1 ]; then "$lsps" "${args[@]}" > "$out/k$k.log" 2>&1
  else mpirun -n "$k" --oversubscribe "$lsps" "${args[@]}" > "$out/k$k.log" 2>&1; fi
  s=$dir/summary.json
  wall=$(field "$s" wall_s); eps=$(field "$s" learner.episodes)
  bo=$(field "$s" workers.bytes_to_workers); bi=$(field "$s" workers.bytes_from_workers)
  rate[$k]=$(python3 -c "print(f'{$eps/$wall:.1f}')")
  printf '%-3s %-8s %-9.2f %-11s %-11s %-15.0f %-15.0f\n' "$k" $((k > 1 ? k - 1 : 0)) "$wall" "${rate[$k]}" "$(steady "$dir/curve.csv")" \
    "$(python3 -c "print($bo/$iters)")" "$(python3 -c "print($bi/$iters)")"
  if [ "$k" -ne "${ranks[0]}" ] && ! cmp -s "$dir/policy.lsps" "$out/k${ranks[0]}/policy.lsps"; then
    echo "rollouts_vs_ranks: K = $k ended on another policy than K = ${ranks[0]}" >&2; exit 1
  fi
done

# The projection: one iteration is H sample episodes plus one evaluation, spread over W workers,
# plus rank 0's serial part (the update, the log). From W = 1 and W = 2: T(W) = s + p·⌈E/W⌉/E
# with E episodes per iteration; a worker count beyond E gains nothing within an iteration.
if [ -n "${rate[2]:-}" ] && [ -n "${rate[3]:-}" ]; then
  python3 - "$out" "$iters" <<'PY'
import json, math, sys
out, iters = sys.argv[1], int(sys.argv[2])
def load(k): return json.load(open(f"{out}/k{k}/summary.json"))
s1, s2 = load(2), load(3)
E = s1["learner"]["episodes"] / iters                 # episodes per iteration (samples + evaluation)
T1, T2 = s1["wall_s"] / iters, s2["wall_s"] / iters     # seconds per iteration, 1 and 2 workers
# T(W) = s + p * ceil(E / W) / E  through both points
c1, c2 = math.ceil(E / 1) / E, math.ceil(E / 2) / E
p = (T1 - T2) / (c1 - c2); s = T1 - p * c1
base = json.load(open(f"{out}/k1/summary.json"))["wall_s"] / iters if __import__("os").path.exists(f"{out}/k1/summary.json") else T1
print(f"\nper iteration: {E:.0f} episodes; 1 worker {T1:.3f} s, 2 workers {T2:.3f} s -> serial part {max(s,0):.3f} s, "
      f"parallel part {p:.3f} s (one process: {base:.3f} s)")
for W in (8, 64):
    T = max(s, 0) + p * math.ceil(E / W) / E
    print(f"projected, {W} workers (one core each): {T:.3f} s per iteration, {base / T:.1f}x one process"
          + (f" (capped: only {E:.0f} episodes per iteration)" if W > E else ""))
PY
fi

if [ "${MAIN_JOB:-0}" = 1 ]; then
  rm -rf "$out/main3"
  /usr/bin/time -f '%e' -o "$out/main3.time" mpirun -n 3 --oversubscribe "$lsps" train --config "$config" \
    --set nao.filmstrip= --quiet --out "$out/main3" > "$out/main3.log" 2>&1
  python3 - "$out/main3/summary.json" "$(cat "$out/main3.time")" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); fs = s.get("first_success") or {}
print(f"\nmain job at K = 3: {s['learner']['samples_used']} rollouts in {s['wall_s']:.1f} s of run "
      f"({sys.argv[2]} s with start-up); first success at {fs.get('rollouts')} rollouts, {fs.get('wall_s', 0):.1f} s")
PY
fi
