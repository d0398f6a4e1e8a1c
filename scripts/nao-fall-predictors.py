#!/usr/bin/env python3
"""Do the first batch's falls follow from how far the exploration moved some joints?

  PYTHONPATH=build/release/python /usr/bin/python3 scripts/nao-fall-predictors.py OUT/seed-S ...

Takes every usable sample of iteration 0 (exploration around StandInit, before any update) from
each run's rollouts.lsrl. A sample "fell" when it ended with the head below 0.9 of StandInit.
Predictors: each joint's commanded displacement at the episode's end (q_cmd[T-1] - q_start).

Prints:
- per joint, the AUC of |displacement| and of the signed displacement for telling falls from
  stands (0.5: no information);
- the 5-fold cross-validated AUC of a ridge-regularised logistic regression on all joints, on the
  leg joints (hips, knees, ankles) only, and on the arm and head joints only.

Only numpy (Debian's python3-numpy) and the lsps module.
"""
import sys

import numpy as np

import lsps

NAMES = ["HeadYaw", "HeadPitch", "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll",
         "LWristYaw", "LHand", "LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch",
         "LAnkleRoll", "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll",
         "RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw", "RHand"]  # sim/nao/include/lsps/sim/nao_joints.hpp


def auc(score, fell):
    """P(score of a fall > score of a stand), ties counted half (the Mann-Whitney statistic)."""
    pos, neg = score[fell], score[~fell]
    return float(np.mean([(p > neg).mean() + 0.5 * (p == neg).mean() for p in pos]))


def fit_logistic(x, y, ridge=1.0):
    a = np.hstack([x, np.ones((len(x), 1))])
    w = np.zeros(a.shape[1])
    for _ in range(50):  # Newton steps on the ridge-penalised log-likelihood
        p = 1.0 / (1.0 + np.exp(-a @ w))
        h = a.T @ (a * (p * (1 - p))[:, None]) + ridge * np.eye(a.shape[1])
        w -= np.linalg.solve(h, a.T @ (p - y) + ridge * w)
    return w


def cv_auc(x, fell, folds=5):
    order = np.random.default_rng(0).permutation(len(x))
    score = np.zeros(len(x))
    for part in np.array_split(order, folds):
        train = np.setdiff1d(order, part)
        w = fit_logistic(x[train], fell[train].astype(float))
        score[part] = np.hstack([x[part], np.ones((len(part), 1))]) @ w
    return auc(score, fell)


def main(runs):
    if not runs:
        sys.exit(__doc__)
    rows, fell = [], []
    for run in runs:
        for e in lsps.read_rollout_log(run + "/rollouts.lsrl"):
            if e.kind != "sample" or not e.usable or e.iteration != 0:
                continue
            rows.append(np.asarray(e.q_cmd_rad)[-1] - np.asarray(e.start_q_cmd_rad))
            fell.append(dict(e.metrics)["head_fraction"] < 0.9)
    x, fell = np.array(rows), np.array(fell)
    print(f"{len(x)} samples of iteration 0 from {len(runs)} runs; {int(fell.sum())} fell")
    print("| joint | AUC of abs(displacement) | AUC of signed displacement | mean abs(displacement), deg |")
    print("|---|---|---|---|")
    for j in np.argsort([-max(auc(np.abs(x[:, j]), fell), abs(auc(x[:, j], fell) - 0.5) + 0.5) for j in range(x.shape[1])]):
        print(f"| {NAMES[j]} | {auc(np.abs(x[:, j]), fell):.2f} | {auc(x[:, j], fell):.2f} | {np.degrees(np.abs(x[:, j]).mean()):.1f} |")
    xs = x / x.std(axis=0)
    legs = [j for j, n in enumerate(NAMES) if "Hip" in n or "Knee" in n or "Ankle" in n]
    rest = [j for j in range(len(NAMES)) if j not in legs]
    print(f"\ncross-validated AUC, logistic on the signed displacements: all joints {cv_auc(xs, fell):.2f}, "
          f"legs only {cv_auc(xs[:, legs], fell):.2f}, arms and head only {cv_auc(xs[:, rest], fell):.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
