#!/usr/bin/env python3
"""Trains PePPcEr and PoWER on a small planar arm (the circle-tracking task of the paper's Fig. 3)
for a few seeds, entirely from Python: the learners are lsps's (built from the lsps command's
settings), the episode is the arm's kinematics, and the curves are drawn with matplotlib.

    PYTHONPATH=build/release/python python3 python/examples/arm_curves.py --out arm_curves.png

The episode here is offline (a_t = Theta phi_t, no RT loop): the quickest way to try an algorithm
or a setting. lsps.train() runs the same learners on the RT loop and a simulated robot.
"""

import argparse
import os
import sys

import numpy as np

import lsps

HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG = os.path.join(HERE, "..", "..", "apps", "configs", "arm-ik.toml")


def learn(algorithm, seed, args):
    s = lsps.Settings.load(CONFIG)
    s["run.algorithm"] = algorithm
    s["run.seed"] = seed
    s["arm.joints"] = args.joints
    s["run.rollouts_per_iteration"] = args.rollouts
    learner = lsps.Learner(s)
    task = lsps.CircleTracking(args.joints, s["arm.steps"])
    phi = learner.shape.features_pt  # P x T
    rng = lsps.Rng(seed)
    curve = []
    for _ in range(args.iterations + 1):
        # The noise-free mean policy's summed distance (the paper's measure), then one update.
        curve.append(task.distances_m(learner.mean_theta() @ phi).sum())
        if len(curve) > args.iterations:
            break
        batch = []
        for _ in range(learner.rollouts_per_update):
            p = learner.propose(rng)
            batch.append(p.rollout(task.rewards(p.theta @ phi)))
        learner.update(batch)
    return np.array(curve)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--algorithms", default="peppcer,power")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--iterations", type=int, default=60)
    ap.add_argument("--rollouts", type=int, default=30)
    ap.add_argument("--joints", type=int, default=12)
    ap.add_argument("--out", default="arm_curves.png")
    args = ap.parse_args(argv)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for algorithm in args.algorithms.split(","):
        curves = np.stack([learn(algorithm, seed, args) for seed in range(1, args.seeds + 1)])
        x = np.arange(curves.shape[1]) * args.rollouts
        mean, std = curves.mean(axis=0), curves.std(axis=0)
        ax.plot(x, mean, label="%s (%d seeds)" % (algorithm, args.seeds))
        ax.fill_between(x, mean - std, mean + std, alpha=0.25)
        print("%-8s sum D: start %.3f  end %.3f +- %.3f" % (algorithm, mean[0], mean[-1], std[-1]))
    ax.set_xlabel("rollouts")
    ax.set_ylabel("sum of distances to the target [m]")
    ax.set_title("%d-link arm tracking a circle" % args.joints)
    ax.set_yscale("log")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print("wrote", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
