#!/usr/bin/env python3
"""Tabulates nao-stand runs (OUT/seed-S/curve.csv) for issue 10's criteria.

  nao-seed-table.py OUT SEED...

Per seed: rollouts at the first evaluation whose mean policy is a success (right sole's lowest
corner >= 5 cm, head >= 0.95 of StandInit: the task's `success` metric); evaluations after it that
fall below the success head height (head < 0.95 of StandInit), that end on the floor (head < 0.5,
the task's own "fallen") or are not a success; the final evaluation's clearance (lowest
right-sole corner) and head fraction; guard rejections (events.log). A run meets the issue when its
final evaluation is a success with clearance >= 7.6 cm and no evaluation after the first success falls.
"""
import csv
import os
import statistics
import sys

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
    rows, firsts, ok_runs, final_ok, clean = [], [], 0, 0, 0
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
        print(f"| {s} | {first if first is not None else 'never'} | {falls} | {fallen} | {misses} | {100 * clear:.1f} | "
              f"{head:.3f} | {100 * best:.1f} | {count_guard(run)} | {'yes' if meets else 'no'} |")
    if firsts:
        med = statistics.median(firsts)
        worst = max(firsts)
        fmt = lambda v: "never" if v == float("inf") else f"{v:g}"
        print(f"\n{ok_runs}/{len(firsts)} runs meet the issue; first success: median {fmt(med)}, "
              f"worst {fmt(worst)} rollouts; {sum(f != float('inf') for f in firsts)}/{len(firsts)} ever succeed; "
              f"{final_ok}/{len(firsts)} end successful; {clean}/{len(firsts)} succeed with no fall after")


if __name__ == "__main__":
    main()
