#!/usr/bin/env python3
"""How far from a learned one-leg stand does the robot still stand? Plays N copies of each run
folder's final mean policy, each with every parameter of the mean (Θ, 25 joints x 10 features)
moved by an independent N(0, SCALE^2) draw, with the run's own settings (its hold included), and
prints per run how many copies fell (head < 0.5 of StandInit, the task's "fallen") and how many were
still a success, then the totals.

  PYTHONPATH=build/release/python /usr/bin/python3 scripts/nao-perturb-check.py SCALE N RUN_DIR...
  e.g. ... scripts/nao-perturb-check.py 1e-4 10 runs/seeds/seed-*/

SCALE is per parameter of Θ, in rad per control step: an increment's weight, so 1e-4 moves the
final posture of each joint by about 6 mrad (10 features of about 20 steps each). The draws are
seeded (copy k of every run uses seed k), so a check comes back exactly. Needs
build/release/apps/lsps, or LSPS=path.
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

import lsps


def play(exe, run, policy_path):
    out = subprocess.run([exe, "play", "--run", run, "--policy", policy_path],
                         check=True, capture_output=True, text=True).stdout
    metrics = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] == "=":
            metrics[parts[0]] = float(parts[2])
    return metrics["head_fraction"] < 0.5, metrics["success"] > 0.5


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    scale, copies, runs = float(argv[0]), int(argv[1]), argv[2:]
    exe = os.environ.get("LSPS", os.path.join(os.path.dirname(__file__), "..", "build/release/apps/lsps"))
    total_fell = total_success = total = 0
    print(f"{'run':28s} {'fell':>5s} {'success':>8s} {'of':>4s}")
    with tempfile.TemporaryDirectory() as tmp:
        for run in runs:
            run = run.rstrip("/")
            if not os.path.exists(os.path.join(run, "policy.lsps")):
                continue
            pf = lsps.read_policy(os.path.join(run, "policy.lsps"))
            base = pf.policy
            mean = np.array(base.mean)
            fell = success = 0
            for k in range(copies):
                noise = np.random.default_rng(k).normal(0.0, scale, mean.shape)
                pf.policy = lsps.Policy(mean + noise, np.array(base.projection), np.array(base.variance))
                path = os.path.join(tmp, "perturbed.lsps")
                lsps.write_policy(path, pf)
                f, s = play(exe, run, path)
                fell += f
                success += s
            print(f"{os.path.basename(run):28s} {fell:5d} {success:8d} {copies:4d}")
            total_fell += fell
            total_success += success
            total += copies
    print(f"perturbed by {scale:g} per parameter: {total_fell} of {total} copies fell, {total_success} still a success")


if __name__ == "__main__":
    main(sys.argv[1:])
