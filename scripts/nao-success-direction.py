#!/usr/bin/env python3
"""Which way in joint space the one-leg stand lies from StandInit, and how fast runs move that way.

  PYTHONPATH=build/release/python /usr/bin/python3 scripts/nao-success-direction.py [--by N] OUT/seed-S ...

Reads each run's rollouts.lsrl through the lsps Python module (Debian's python3; no numpy). A
sample's displacement is its last commanded posture minus its start (rad, one per joint). Prints:
- the joints whose displacement tells the task's successful samples from all samples most (the
  difference of the means in units of all samples' standard deviation);
- u, the successful samples' mean displacement over the 11 leg joints, as a unit vector, and how
  the samples fare when binned by their displacement's projection on u: the share that ends with
  the head below 0.9 of StandInit, the upright ones' median head and lowest right-sole corner, and
  the successes;
- per iteration, the batch's mean projection on u, averaged over the runs that have a successful
  sample within N rollouts (default 100) and over the others: the mean policy's drift along u.
u comes from the same samples it bins, so the bins show the shape of the landscape along it, not an
out-of-sample test.
"""
import argparse
import math
import os
import re
import statistics

import lsps

HERE = os.path.dirname(os.path.abspath(__file__))
JOINTS_HPP = os.path.join(HERE, "..", "sim", "nao", "include", "lsps", "sim", "nao_joints.hpp")


def joint_names():
    # The bus order's names, read from the header that defines them (no second copy to keep in step).
    text = open(JOINTS_HPP).read()
    block = text[text.index("kNaoJointNames"):]
    block = block[block.index("{") + 1:block.index("}")]
    return re.findall(r'"([^"]+)"', block)


def samples_of(run):
    out = []
    for e in lsps.read_rollout_log(run + "/rollouts.lsrl"):
        if e.kind != "sample" or not e.usable:
            continue
        q_end, q0 = e.q_cmd_rad[-1], e.start_q_cmd_rad
        m = dict(e.metrics)
        out.append((e.iteration, [a - b for a, b in zip(q_end, q0)], bool(e.task_success),
                    m["head_fraction"], m["right_foot_min_m"]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--by", type=int, default=100, help="rollouts within which a run counts as fast")
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    names = joint_names()
    legs = [names.index(n) for n in names if "Hip" in n or "Knee" in n or "Ankle" in n]
    runs = {r: samples_of(r) for r in a.runs}
    every = [s for ss in runs.values() for s in ss]
    succ = [s for s in every if s[2]]
    print(f"{len(runs)} runs, {len(every)} samples, {len(succ)} successful")
    if not succ:
        return
    d = len(names)
    mean_all = [statistics.fmean(s[1][j] for s in every) for j in range(d)]
    sd_all = [statistics.pstdev([s[1][j] for s in every]) for j in range(d)]
    mean_succ = [statistics.fmean(s[1][j] for s in succ) for j in range(d)]
    z = sorted(range(d), key=lambda j: -abs(mean_succ[j] - mean_all[j]) / sd_all[j])
    print("\njoint            successful mean   all mean   all sd   (difference / sd)   [mrad]")
    for j in z[:8]:
        print(f"{names[j]:16s} {1e3 * mean_succ[j]:10.0f} {1e3 * mean_all[j]:10.0f} {1e3 * sd_all[j]:8.0f}"
              f"   {(mean_succ[j] - mean_all[j]) / sd_all[j]:6.2f}")
    norm = math.sqrt(sum(mean_succ[j] ** 2 for j in legs))
    u = {j: mean_succ[j] / norm for j in legs}
    print("\nu (leg joints, unit): " + ", ".join(f"{names[j]} {u[j]:+.2f}" for j in legs if abs(u[j]) >= 0.1))

    def proj(s):
        return sum(u[j] * s[1][j] for j in legs)

    print("\nprojection on u [rad]   samples   head < 0.9   upright: head   lowest corner [cm]   successes")
    edges = [-math.inf, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, math.inf]
    for lo, hi in zip(edges[:-1], edges[1:]):
        b = [s for s in every if lo <= proj(s) < hi]
        if not b:
            continue
        up = [s for s in b if s[3] >= 0.9]
        head = statistics.median(s[3] for s in up) if up else float("nan")
        low = 100 * statistics.median(s[4] for s in up) if up else float("nan")
        print(f"[{lo:5.2f}, {hi:5.2f})   {len(b):9d}   {100 * (1 - len(up) / len(b)):8.0f} %   {head:13.3f}"
              f"   {low:18.2f}   {sum(s[2] for s in b):9d}")

    iterations = max(s[0] for s in every) + 1
    print(f"\nmean projection on u per iteration [mrad] (the batch's average), runs with a successful sample "
          f"within {a.by} rollouts or not")
    for fast in (True, False):
        group = []
        for ss in runs.values():
            first = next((i for i, s in enumerate(ss) if s[2]), None)
            if (first is not None and first < a.by) == fast:
                group.append(ss)
        if not group:
            continue
        row = []
        for it in range(iterations):
            per_run = [statistics.fmean(proj(s) for s in ss if s[0] == it) for ss in group
                       if any(s[0] == it for s in ss)]
            row.append(f"{1e3 * statistics.fmean(per_run):6.0f}" if per_run else "     -")
        print(f"{'fast' if fast else 'slow'} ({len(group)} runs): " + " ".join(row))


if __name__ == "__main__":
    main()
