#!/usr/bin/env python3
"""How far each batch of a one-leg-stand run got, iteration by iteration.

  PYTHONPATH=build/release/python /usr/bin/python3 scripts/nao-batch-progress.py OUT/seed-S ...

Reads each run's rollouts.lsrl through the lsps Python module (Debian's python3, which has numpy).
One line per run. Each iteration prints as `i: C sN fF`:
- C: the highest lowest-sole-corner clearance, in cm, among the batch's samples that kept the head
  (>= 0.95 of StandInit); -100 when none did;
- N: how many samples met the task's `success`;
- F: how many samples ended with the head below 0.9 of StandInit.
It shows whether a run's search is lifting the foot, and how much of each batch falls.
"""
import sys

import lsps


def progress(run):
    batches = {}
    for e in lsps.read_rollout_log(run + "/rollouts.lsrl"):
        if e.kind == "sample" and e.usable:
            batches.setdefault(e.iteration, []).append(dict(e.metrics))
    out = []
    for i in sorted(batches):
        ms = batches[i]
        upright = [m["right_foot_min_m"] for m in ms if m["head_fraction"] >= 0.95]
        best_cm = 100.0 * max(upright) if upright else -100.0
        successes = sum(m["success"] > 0.5 for m in ms)
        falls = sum(m["head_fraction"] < 0.9 for m in ms)
        out.append(f"{i}:{best_cm:5.1f} s{successes} f{falls:2d}")
    return " ".join(out)


def main(runs):
    if not runs:
        sys.exit(__doc__)
    for run in runs:
        print(run.rstrip("/").split("/")[-1].ljust(9), progress(run))


if __name__ == "__main__":
    main(sys.argv[1:])
