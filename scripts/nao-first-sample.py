#!/usr/bin/env python3
"""When did the exploration first find the one-leg stand, and when did the mean policy follow?

  PYTHONPATH=build/release/python /usr/bin/python3 scripts/nao-first-sample.py OUT/seed-S ...

Reads each run's rollouts.lsrl through the lsps Python module (numpy: Debian's python3-numpy, so
Debian's python3). Per run: the usable sample rollouts spent when a *sample* first met the task's
`success` metric (right sole's lowest corner >= 5 cm, head >= 0.95 of StandInit), the rollouts at the
first successful *evaluation* of the mean policy (what nao-seed-table.py reports), and the number
of successful samples in each of the first iterations that had any, and how many samples of the
first five batches fell (head < 0.9 of StandInit; on the floor: < 0.5, the task's "fallen"). The
medians over the runs tell whether the search or the averaging into the mean takes the rollouts.
"""
import statistics
import sys

import lsps


def first_successes(run):
    log = lsps.read_rollout_log(run + "/rollouts.lsrl")
    samples = 0
    first_sample = first_mean = None
    per_iteration = {}
    early = low = floor = 0  # samples of the first five batches; of them, head < 0.9; head < 0.5
    for e in log:
        metrics = dict(e.metrics)
        success = metrics.get("success", 0.0) > 0.5
        if e.kind == "sample":
            if e.usable:
                samples += 1
                if e.iteration < 5:
                    early += 1
                    head = metrics.get("head_fraction", 1.0)
                    low += head < 0.9
                    floor += head < 0.5
            if success and e.usable:
                per_iteration[e.iteration] = per_iteration.get(e.iteration, 0) + 1
                if first_sample is None:
                    first_sample = samples
        elif success and e.usable and first_mean is None:
            first_mean = samples
    return first_sample, first_mean, sorted(per_iteration.items())[:6], (early, low, floor)


def main(runs):
    if not runs:
        sys.exit(__doc__)
    firsts, means = [], []
    print("| run | first successful sample (rollouts) | first successful mean (rollouts) | successful samples per iteration (first 6 with any) | first 5 batches: head < 0.9 / on the floor |")
    print("|---|---|---|---|---|")
    totals = [0, 0, 0]
    never = float("inf")
    for run in runs:
        fs, fm, per, (early, low, floor) = first_successes(run)
        totals = [totals[0] + early, totals[1] + low, totals[2] + floor]
        firsts.append(never if fs is None else fs)
        means.append(never if fm is None else fm)
        shown = ", ".join(f"{i}: {n}" for i, n in per)
        print(f"| {run.rstrip('/').split('/')[-1]} | {fs if fs is not None else 'never'} | {fm if fm is not None else 'never'} | {shown} | {low} / {floor} of {early} |")
    fmt = lambda x: "never" if x == never else f"{x:g}"
    print(f"\nmedian first successful sample {fmt(statistics.median(firsts))}, worst {fmt(max(firsts))}; "
          f"median first successful mean {fmt(statistics.median(means))}, worst {fmt(max(means))} "
          f"({len(runs)} runs); of the first five batches' {totals[0]} samples {totals[1]} ended with the head "
          f"< 0.9, {totals[2]} on the floor")


if __name__ == "__main__":
    main(sys.argv[1:])
