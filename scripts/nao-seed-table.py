#!/usr/bin/env python3
"""Tabulates nao-stand runs (OUT/seed-S/curve.csv) for issue 10's criteria.

  nao-seed-table.py OUT SEED...

Per seed: rollouts at the first evaluation whose mean policy is a success (right sole's lowest
corner >= 5 cm, head >= 0.95 of StandInit: the task's `success` metric); evaluations after it that
fall below the success head height (head < 0.95 of StandInit), that end on the floor (head < 0.5,
the task's own "fallen") or are not a success; the final evaluation's clearance (lowest
right-sole corner) and head fraction; guard rejections (events.log). A run meets the issue when its
final evaluation is a success with clearance >= 7.6 cm and no evaluation after the first success falls.

Last line: the chance that part 1 of issue 10 holds on SET_SIZE seeds drawn at random (without
replacement) from these runs: every one of them meets the per-run bar and their median first
success is <= 100 rollouts. It is exact (a count over subsets, `part1_odds`), not a Monte Carlo.
"""
import csv
import math
import os
import statistics
import sys

SET_SIZE = 10          # the issue checks the preset on 10 seeds
MEDIAN_BAR = 100       # rollouts to the first successful mean policy, median over those seeds


def subset_median_odds(values, k, bar):
    """Share of the k-subsets of `values` (k even) whose median, the mean of the (k/2)-th and
    (k/2+1)-th smallest, is <= bar. Counted exactly: with the values sorted, the pair at sorted
    positions i < j is the middle pair of C(i, k/2-1) * C(n-1-j, k/2-1) subsets."""
    v = sorted(values)
    n, h = len(v), k // 2
    if n < k:
        return 0.0
    good = sum(math.comb(i, h - 1) * math.comb(n - 1 - j, h - 1)
               for i in range(n) for j in range(i + 1, n) if (v[i] + v[j]) / 2 <= bar)
    return good / math.comb(n, k)


def part1_odds(runs, k=SET_SIZE, bar=MEDIAN_BAR):
    """runs: (meets the per-run bar, first success in rollouts or inf) per seed. Returns the chance
    that k seeds drawn without replacement all meet the bar, that their median first success is
    <= bar, and that both hold (a subset of the runs that meet the bar, with that median)."""
    n = len(runs)
    if n < k:
        return 0.0, 0.0, 0.0
    meeting = [f for m, f in runs if m]
    all_meet = math.comb(len(meeting), k) / math.comb(n, k)
    median = subset_median_odds([f for _, f in runs], k, bar)
    both = subset_median_odds(meeting, k, bar) * math.comb(len(meeting), k) / math.comb(n, k) \
        if len(meeting) >= k else 0.0
    return all_meet, median, both

CLEARANCE_M = 0.076
HEAD_FRACTION = 0.95
FALLEN_FRACTION = 0.5  # the task's own "fallen" (sim/nao: head below half its StandInit height)


def load(run):
    with open(os.path.join(run, "curve.csv")) as f:
        return list(csv.DictReader(f))


def count_guard(run):
    path = os.path.join(run, "events.log")
    if not os.path.exists(path):
        return 0
    with open(path) as f:
        return sum(1 for line in f if "guard" in line)


def main():
    out, seeds = sys.argv[1], sys.argv[2:]
    firsts, ok_runs, final_ok, clean, runs = [], 0, 0, 0, []
    print("| seed | first success (rollouts) | head < 0.95 after | on the floor after | not-success after | final clearance cm | final head | best clearance cm | guard | meets issue |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for s in seeds:
        run = os.path.join(out, f"seed-{s}")
        try:
            curve = [r for r in load(run) if r["eval_return"] not in ("", "nan")]
        except OSError:
            print(f"| {s} | (no run) | | | | | | | | |")
            continue
        first = None
        falls = misses = fallen = 0
        for r in curve:
            ok = r["eval_success"] == "1"
            if first is None:
                if ok:
                    first = int(r["rollouts"])
                continue
            if float(r["eval_head_fraction"]) < HEAD_FRACTION:
                falls += 1
            if float(r["eval_head_fraction"]) < FALLEN_FRACTION:
                fallen += 1
            if not ok:
                misses += 1
        last = curve[-1]
        clear = float(last["eval_right_foot_min_m"])
        best = max(float(r["eval_right_foot_min_m"]) for r in curve)
        head = float(last["eval_head_fraction"])
        meets = first is not None and last["eval_success"] == "1" and clear >= CLEARANCE_M and falls == 0
        ok_runs += meets
        final_ok += last["eval_success"] == "1"
        clean += first is not None and falls == 0
        firsts.append(first if first is not None else float("inf"))
        runs.append((meets, firsts[-1]))
        print(f"| {s} | {first if first is not None else 'never'} | {falls} | {fallen} | {misses} | {100 * clear:.1f} | "
              f"{head:.3f} | {100 * best:.1f} | {count_guard(run)} | {'yes' if meets else 'no'} |")
    if firsts:
        med = statistics.median(firsts)
        worst = max(firsts)
        fmt = lambda v: "never" if v == float("inf") else f"{v:g}"
        print(f"\n{ok_runs}/{len(firsts)} runs meet the issue; first success: median {fmt(med)}, "
              f"worst {fmt(worst)} rollouts; {sum(f != float('inf') for f in firsts)}/{len(firsts)} ever succeed; "
              f"{final_ok}/{len(firsts)} end successful; {clean}/{len(firsts)} succeed with no fall after")
        if len(runs) >= SET_SIZE:
            all_meet, median, both = part1_odds(runs)
            print(f"{SET_SIZE} of these seeds at random: all meet the per-run bar {100 * all_meet:.3g} %, "
                  f"median first success <= {MEDIAN_BAR} {100 * median:.3g} %, both (part 1) {100 * both:.3g} %")


if __name__ == "__main__":
    main()
