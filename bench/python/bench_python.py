#!/usr/bin/env python3
"""The Python module's costs, each beside its C++ baseline in the same run:

1. one PePPcEr update called from Python (lsps.Learner: the 30 Rollouts converted from NumPy, the
   learner rebuilt from the same start, the update) at the Fig. 3 size (H = 30, T = 50, D = 20,
   P = 19, n = 5), against bench/learner's BM_PeppcerUpdate (C++ alone: rebuild + update);
2. loading a rollout log into NumPy (read_rollout_log, then rollout_arrays for every field),
   e.g. a 600-rollout NAO run's log.

    PYTHONPATH=build/release/python python3 bench/python/bench_python.py \
        --cpp-bench build/release/bench/learner/lsps_bench_learner --log RUN/rollouts.lsrl

Prints min / median / max over the repeats (seconds, per call)."""

import argparse
import json
import os
import statistics
import subprocess
import time

import numpy as np

import lsps


def spread(xs):
    return "min %.4g  median %.4g  max %.4g" % (min(xs), statistics.median(xs), max(xs))


def bench_update(repeats, inner):
    s = lsps.Settings()
    for k, v in {"run.task": "arm-ik", "run.algorithm": "peppcer", "arm.joints": 20, "arm.steps": 50,
                 "policy.features": 19, "policy.latent": 5, "run.rollouts_per_iteration": 30,
                 "learner.transform": "exp", "learner.weighting": "reward-to-go",
                 "policy.initial_variance": 0.01, "policy.w_scale": 0.1}.items():
        s[k] = v
    learner = lsps.Learner(s)
    start = learner.policy
    rng = lsps.Rng(2)
    gen = np.random.default_rng(2)
    batch = []
    for _ in range(30):
        p = learner.propose(rng)
        batch.append(p.rollout(gen.uniform(size=50)))
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            learner.policy = start  # the same starting point every time, as the C++ benchmark
            learner.update(batch)
        times.append((time.perf_counter() - t0) / inner)
    return times


def bench_cpp(binary, repeats):
    out = subprocess.run([binary, "--benchmark_filter=BM_PeppcerUpdate/0$|BM_PeppcerConstruct",
                          "--benchmark_format=json", "--benchmark_repetitions=%d" % repeats],
                         capture_output=True, text=True, check=True).stdout
    res = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") == "iteration":
            scale = {"us": 1e-6, "ms": 1e-3, "ns": 1e-9}[b["time_unit"]]
            res.setdefault(b["run_name"], []).append(b["real_time"] * scale)
    return res


def bench_log(path, repeats):
    loads, arrays = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        log = lsps.read_rollout_log(path)
        t1 = time.perf_counter()
        a = lsps.rollout_arrays(log)
        t2 = time.perf_counter()
        loads.append(t1 - t0)
        arrays.append(t2 - t1)
    nbytes = sum(v.nbytes for v in a.values())
    return loads, arrays, len(log), int((a["kind"] == 0).sum()), nbytes


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cpp-bench", help="lsps_bench_learner (the C++ baseline)")
    ap.add_argument("--log", help="a rollout log to load")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    py = bench_update(args.repeats, 50)
    print("PePPcEr update from Python (rebuild + 30 rollouts in + update): %s s" % spread(py))
    if args.cpp_bench:
        cpp = bench_cpp(args.cpp_bench, args.repeats)
        for name, xs in sorted(cpp.items()):
            print("C++ %-28s %s s" % (name, spread(xs)))
        base = statistics.median(cpp["BM_PeppcerUpdate/0"])
        print("Python / C++ (median): %.2f" % (statistics.median(py) / base))
    if args.log:
        loads, arrays, n, samples, nbytes = bench_log(args.log, args.repeats)
        print("rollout log %s: %d records (%d samples), %.1f MB on disk, %.1f MB of arrays"
              % (args.log, n, samples, os.path.getsize(args.log) / 1e6, nbytes / 1e6))
        print("  read_rollout_log: %s s" % spread(loads))
        print("  rollout_arrays (every field stacked): %s s" % spread(arrays))
        print("  both: median %.4g s" % (statistics.median(loads) + statistics.median(arrays)))


if __name__ == "__main__":
    main()
