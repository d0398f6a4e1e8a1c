#!/usr/bin/env python3
"""How many of a one-leg-stand run's samples fall, and whether the ones nearest the mean fall less.

  PYTHONPATH=build/release/python /usr/bin/python3 scripts/nao-sample-falls.py OUT/seed-* ...

Reads each run's rollouts.lsrl through the lsps Python module. A sample falls when its head ends
below 0.9 of StandInit (the `head_fraction` metric). Prints, over all the runs given:
- the share of samples that fall, per iteration (the first batch is iteration 0);
- for samples drawn around a mean policy that itself stood (iterations 2-8), the share that fall
  per decile of their distance from that mean: the Euclidean norm, over all 25 joints, of the last
  commanded posture minus the mean's (its evaluation episode of the same policy version).
If even the nearest decile falls about as often as the farthest, the falls are not a matter of a
few large offsets: the whole cloud of samples is wider than what the mean's posture tolerates.
"""
import sys

import numpy as np

import lsps

FALL_BELOW = 0.9  # head_fraction


def main(runs):
    if not runs:
        sys.exit(__doc__)
    falls_by_iteration = {}
    near = []  # (distance from the mean's posture, fell)
    for run in runs:
        episodes = [e for e in lsps.read_rollout_log(run.rstrip("/") + "/rollouts.lsrl") if e.usable]
        mean_of_version = {e.policy_version: e for e in episodes if e.kind == "evaluation"}
        for e in episodes:
            if e.kind != "sample":
                continue
            fell = dict(e.metrics)["head_fraction"] < FALL_BELOW
            n, f = falls_by_iteration.get(e.iteration, (0, 0))
            falls_by_iteration[e.iteration] = (n + 1, f + fell)
            mean = mean_of_version.get(e.policy_version)
            if mean is None or not 2 <= e.iteration <= 8 or dict(mean.metrics)["head_fraction"] < FALL_BELOW:
                continue
            last = np.asarray(e.q_cmd_rad)[-1]
            near.append((float(np.linalg.norm(last - np.asarray(mean.q_cmd_rad)[-1])), fell))
    shares = " ".join(f"{i}:{f / n:.2f}" for i, (n, f) in sorted(falls_by_iteration.items()))
    print(f"samples that fall, by iteration: {shares}")
    if len(near) >= 10:
        d = np.array([x for x, _ in near])
        fell = np.array([y for _, y in near])
        edges = np.quantile(d, np.linspace(0, 1, 11)[1:-1])
        bins = np.digitize(d, edges)
        parts = " ".join(f"<={edges[k]:.2f}:{fell[bins == k].mean():.2f}" if k < 9 else f">{edges[8]:.2f}:{fell[bins == k].mean():.2f}"
                         for k in range(10))
        print(f"around a standing mean (iterations 2-8, {len(near)} samples, {fell.mean():.2f} fall), "
              f"share that falls by decile of the distance in rad: {parts}")


if __name__ == "__main__":
    main(sys.argv[1:])
