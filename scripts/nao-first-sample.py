#!/usr/bin/env python3
"""When did the exploration first find the one-leg stand, and when did the mean policy follow?

  PYTHONPATH=build/release/python /usr/bin/python3 scripts/nao-first-sample.py OUT/seed-S ...

Reads each run's rollouts.lsrl through the lsps Python module (numpy: Debian's python3-numpy, so
Debian's python3). Per run: the usable sample rollouts spent when a *sample* first met the task's
`success` metric (right sole's lowest corner >= 5 cm, head >= 0.95 of StandInit), the rollouts at the
first successful *evaluation* of the mean policy (what nao-seed-table.py reports), and the number
of successful samples in each of the first iterations that had any. The medians over the runs tell
whether the search or the averaging into the mean is what takes the rollouts.
"""
import statistics
import sys

import lsps


def first_successes(run):
    log = lsps.read_rollout_log(run + "/rollouts.lsrl")
    samples = 0
    first_sample = first_mean = None
    per_iteration = {}
    for e in log:
        success = dict(e.metrics).get("success", 0.0) > 0.5
        if e.kind == "sample":
            if e.usable:
                samples += 1
            if success and e.usable:
                per_iteration[e.iteration] = per_iteration.get(e.iteration, 0) + 1
                if first_sample is None:
                    first_sample = samples
        elif success and e.usable and first_mean is None:
            first_mean = samples
    return first_sample, first_mean, sorted(per_iteration.items())[:6]


def main(runs):
    if not runs:
        sys.exit(__doc__)
    firsts, means = [], []
    print("| run | first successful sample (rollouts) | first successful mean (rollouts) | successful samples per iteration (first 6 with any) |")
    print("|---|---|---|---|")
    never = float("inf")
    for run in runs:
        fs, fm, per = first_successes(run)
        firsts.append(never if fs is None else fs)
        means.append(never if fm is None else fm)
        shown = ", ".join(f"{i}: {n}" for i, n in per)
        print(f"| {run.rstrip('/').split('/')[-1]} | {fs if fs is not None else 'never'} | {fm if fm is not None else 'never'} | {shown} |")
    fmt = lambda x: "never" if x == never else f"{x:g}"
    print(f"\nmedian first successful sample {fmt(statistics.median(firsts))}, worst {fmt(max(firsts))}; "
          f"median first successful mean {fmt(statistics.median(means))}, worst {fmt(max(means))} "
          f"({len(runs)} runs)")


if __name__ == "__main__":
    main(sys.argv[1:])
