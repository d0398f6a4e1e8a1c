#!/usr/bin/env python3
"""What the one-leg-stand runs do after their first success: the runs that end high against the
runs that end successful but under issue 10's 7.6 cm.

  PYTHONPATH=build/release/python /usr/bin/python3 scripts/nao-after-success.py OUT/seed-* ...

Reads each run's rollouts.lsrl and policies/ (through the lsps Python module). A run's first
success is its first evaluation the task called a success. From the batch sampled after it on, it
counts the samples the task called a success; it takes the final evaluation's lowest right-sole
corner and return, and the final policy's exploration (the rms over joints of the per-step
standard deviation, sqrt(psi_j + sum_k W_jk^2), in mrad). Runs are split into "high" (the final
evaluation a success with the corner >= 7.6 cm), "low" (a success under 7.6 cm), "ends failed"
and "never" (no successful evaluation), and each group's median and 10th / 90th percentiles are
printed, then every low run.
"""
import glob
import os
import statistics
import sys

import numpy as np

import lsps

BAR_M = 0.076  # issue 10's final clearance


def exploration_mrad(policy_file):
    p = lsps.read_policy(policy_file).policy
    w = np.asarray(p.projection)
    v = np.asarray(p.variance).ravel()
    return 1000.0 * float(np.sqrt(np.mean(v + (w ** 2).sum(axis=1))))


def succeeded(e):
    return e.metrics.get("success", 0.0) > 0.5


def read_run(run):
    log = list(lsps.read_rollout_log(os.path.join(run, "rollouts.lsrl")))
    evaluations = [e for e in log if e.kind == "evaluation"]
    if not evaluations:
        return None
    final = evaluations[-1]
    corner = final.metrics["right_foot_min_m"]
    first = next((e.iteration for e in evaluations if succeeded(e)), None)
    policies = sorted(glob.glob(os.path.join(run, "policies", "*.lsps")))
    row = {"run": os.path.basename(os.path.normpath(run)), "corner_m": corner, "return": final.total_return(),
           "exploration_mrad": exploration_mrad(policies[-1]) if policies else float("nan"),
           "samples": 0, "successes": 0}
    if first is None:
        row["group"] = "never"
        return row
    after = [e for e in log if e.kind == "sample" and e.iteration >= first]
    row["samples"] = len(after)
    row["successes"] = sum(1 for e in after if succeeded(e))
    row["group"] = ("high" if corner >= BAR_M else "low") if succeeded(final) else "ends failed"
    return row


def spread(values):
    values = sorted(v for v in values if v == v)
    if not values:
        return "-"
    return (f"{statistics.median(values):.3g} ({values[len(values) // 10]:.3g} / "
            f"{values[(9 * len(values)) // 10]:.3g})")


def main(runs):
    rows = [r for r in (read_run(run) for run in runs) if r is not None]
    print("group | runs | successful share of the samples after the first success | final return | "
          "final exploration, mrad per step  [median (10th / 90th percentile)]")
    for group in ("high", "low", "ends failed", "never"):
        g = [r for r in rows if r["group"] == group]
        if not g:
            continue
        share = [r["successes"] / r["samples"] for r in g if r["samples"] > 0]
        print(f"{group} | {len(g)} | {spread(share)} | {spread([r['return'] for r in g])} | "
              f"{spread([r['exploration_mrad'] for r in g])}")
    for r in rows:
        if r["group"] == "low":
            print(f"  {r['run']}: {100 * r['corner_m']:.1f} cm, {r['successes']} of {r['samples']} samples "
                  f"succeeded, return {r['return']:.3f}, exploration {r['exploration_mrad']:.2f} mrad")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
