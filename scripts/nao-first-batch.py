#!/usr/bin/env python3
"""Does a one-leg-stand run's first batch tell whether it succeeds early?

  PYTHONPATH=build/release/python /usr/bin/python3 scripts/nao-first-batch.py [--by N] OUT/seed-S ...

Reads each run's rollouts.lsrl through the lsps Python module (Debian's python3). For every run:
the first batch's (iteration 0) best return, and the highest lowest-sole-corner clearance among its
samples that kept the head (>= 0.95 of StandInit); and whether any sample within the first N
rollouts (default 100) was a task success, which with the preset's elitist_prefers_success is
when the mean policy is a success by N. Prints the runs split into quarters by each of the two
first-batch figures, with how many of each quarter succeed by N.
"""
import argparse

import lsps


def first_batch(run, by):
    # The log is in the order the rollouts ran (what nao-first-sample.py counts by, too).
    samples = [e for e in lsps.read_rollout_log(run + "/rollouts.lsrl") if e.kind == "sample" and e.usable]
    batch = [e for e in samples if e.iteration == 0]
    if not batch:
        return None
    best_return = max(e.terminal_reward for e in batch)
    metrics = [dict(e.metrics) for e in batch]
    upright = [m["right_foot_min_m"] for m in metrics if m["head_fraction"] >= 0.95]
    return best_return, (max(upright) if upright else float("-inf")), any(e.task_success for e in samples[:by])


def quarters(rows, key, name, scale):
    rows = sorted(rows, key=lambda r: r[key])
    q = len(rows) // 4
    for i in range(4):
        part = rows[i * q:(i + 1) * q] if i < 3 else rows[3 * q:]
        print(f"{name} quarter {i + 1}: {scale * part[0][key]:.4g} .. {scale * part[-1][key]:.4g}: "
              f"{sum(r[2] for r in part)} of {len(part)} succeed")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--by", type=int, default=100, help="rollouts (default 100)")
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    rows = [r for r in (first_batch(run.rstrip("/"), a.by) for run in a.runs) if r is not None]
    if len(rows) < 4:
        raise SystemExit("need at least 4 runs with a first batch")
    print(f"{len(rows)} runs, {sum(r[2] for r in rows)} with a successful sample within {a.by} rollouts")
    quarters(rows, 0, "first batch's best return", 1.0)
    quarters(rows, 1, "first batch's best upright lowest corner, cm", 100.0)


if __name__ == "__main__":
    main()
