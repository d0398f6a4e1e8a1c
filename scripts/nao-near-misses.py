#!/usr/bin/env python3
"""How near the one-leg-stand runs that did not succeed by 100 rollouts came to a success.

  PYTHONPATH=build/release/python /usr/bin/python3 scripts/nao-near-misses.py OUT/seed-* ...

Reads each run's curve.csv (the rollouts at its first successful evaluation) and rollouts.lsrl
(through the lsps Python module). For the samples among a run's first 100 that stood (head at
least 0.95 of StandInit at the hold's end, the success's head bar) it takes the highest lowest
right-sole corner (`right_foot_min_m`; a success needs 5 cm). Prints, for the runs that succeeded
by 100 and for those that did not, the deciles of that height and the share of samples that stood,
and how many of the slow runs had a standing sample 1 / 2 / 3 / 4 cm up.
"""
import csv
import os
import sys

import lsps

STOOD_FROM = 0.95  # head_fraction
BUDGET = 100       # rollouts


def first_success(run):
    with open(os.path.join(run, "curve.csv")) as f:
        for row in csv.DictReader(f):
            if row["eval_success"] == "1":
                return int(row["rollouts"])
    return None


def main(runs):
    if not runs:
        sys.exit(__doc__)
    groups = {True: [], False: []}
    for run in runs:
        run = run.rstrip("/")
        samples = [e for e in lsps.read_rollout_log(run + "/rollouts.lsrl")
                   if e.usable and e.kind == "sample"][:BUDGET]
        stood = [e for e in samples if e.metrics["head_fraction"] >= STOOD_FROM]
        best_m = max((e.metrics["right_foot_min_m"] for e in stood), default=float("nan"))
        first = first_success(run)
        groups[first is not None and first <= BUDGET].append((best_m, len(stood) / max(1, len(samples))))
    for by_budget, rows in ((True, groups[True]), (False, groups[False])):
        if not rows:
            continue
        heights = sorted(r[0] for r in rows)
        deciles = [heights[int(q * (len(heights) - 1))] * 100 for q in (0.1, 0.25, 0.5, 0.75, 0.9)]
        print(f"{'by' if by_budget else 'not by'} {BUDGET}: {len(rows)} runs; highest lowest corner of a "
              f"standing sample, cm (10/25/50/75/90 %): {' / '.join(f'{d:.1f}' for d in deciles)}; "
              f"samples that stood: {sum(r[1] for r in rows) / len(rows):.0%}")
    slow = groups[False]
    if slow:
        print(f"not by {BUDGET}, with a standing sample at least 1 / 2 / 3 / 4 cm up: " +
              " / ".join(str(sum(1 for r in slow if r[0] >= h)) for h in (0.01, 0.02, 0.03, 0.04)) +
              f" of {len(slow)}")


if __name__ == "__main__":
    main(sys.argv[1:])
