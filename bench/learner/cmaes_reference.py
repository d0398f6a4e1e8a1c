#!/usr/bin/env python3
"""Evaluation counts of Debian's python3-cmaes (CyberAgent `cmaes`, an independent CMA-ES) on the
functions and settings of tests/learner/test_cmaes.cpp: 10-D, x0 = 0.5·1 (Rosenbrock: 0·1... see
FUNCS), sigma0 = 0.5, default lambda = 4 + floor(3 ln 10) = 10, stop at f < 1e-8.

Usage: /usr/bin/python3 bench/learner/cmaes_reference.py [seeds]
Prints: function, median and min/max evaluations over the successful seeds, successes/seeds.
The C++ counterpart is bench/learner/cmaes_counts (same table for lsps::learner::Cmaes).
"""
import sys
import numpy as np
from cmaes import CMA, SepCMA

N = 10
TARGET = 1e-8
MAX_EVALS = 100_000


def sphere(x):
    return float(np.sum(x * x))


def ellipsoid(x):  # condition number 1e6
    w = 10.0 ** (6.0 * np.arange(N) / (N - 1))
    return float(np.sum(w * x * x))


def rosenbrock(x):
    return float(np.sum(100.0 * (x[:-1] ** 2 - x[1:]) ** 2 + (x[:-1] - 1.0) ** 2))


FUNCS = [("sphere", sphere, 0.5), ("ellipsoid", ellipsoid, 0.5), ("rosenbrock", rosenbrock, 0.0)]


def run(cls, f, x0, seed):
    opt = cls(mean=np.full(N, x0), sigma=0.5, seed=seed)
    evals = 0
    while evals < MAX_EVALS:
        sols = []
        for _ in range(opt.population_size):
            x = opt.ask()
            v = f(x)
            evals += 1
            sols.append((x, v))
            if v < TARGET:
                return evals
        opt.tell(sols)
    return None


def main():
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 11
    for label, cls in (("CMA", CMA), ("SepCMA", SepCMA)):
        for name, f, x0 in FUNCS:
            if cls is SepCMA and name == "rosenbrock":
                continue
            counts = [run(cls, f, x0, s) for s in range(seeds)]
            ok = sorted(c for c in counts if c is not None)
            med = ok[len(ok) // 2] if ok else float("nan")
            print(f"python3-cmaes {label:6s} {name:10s} median {med:>7} min {ok[0] if ok else '-':>7} "
                  f"max {ok[-1] if ok else '-':>7} success {len(ok)}/{seeds}")


if __name__ == "__main__":
    main()
