#!/usr/bin/env python3
"""Checks a sweep's report.csv against its runs' own curve.csv files, computed here independently
(numpy mean and sample standard deviation per group and checkpoint): the grouping (the manifest's
axes), every checkpoint, every value column.

    check_report.py MANIFEST REPORT_CSV
"""

import csv
import itertools
import os
import sys
import tomllib

import numpy as np


def main(manifest_path, report_csv):
    with open(manifest_path, "rb") as f:
        m = tomllib.load(f)
    out = m["out"]
    seeds = m["seeds"]
    if isinstance(seeds, dict):
        seeds = list(range(seeds["from"], seeds["to"] + 1))
    axes = sorted(m.get("axes", {}).items())  # the sweep's order: keys sorted
    short = [k.rsplit(".", 1)[-1] for k, _ in axes]
    expected = {}
    for combo in itertools.product(*[v for _, v in axes]):
        group = " ".join("%s=%s" % (n, v) for n, v in zip(short, combo)) or "all"
        stem = "".join("%s-%s_" % (n, v) for n, v in zip(short, combo))
        curves = []
        for s in seeds:
            with open(os.path.join(out, "%sseed-%d" % (stem, s), "curve.csv")) as f:
                rows = list(csv.DictReader(f))
            curves.append(rows)
        expected[group] = curves
    with open(report_csv) as f:
        report = list(csv.DictReader(f))
    value_columns = [c[: -len("_mean")] for c in report[0] if c.endswith("_mean")]
    checked = 0
    for group, curves in expected.items():
        rows = [r for r in report if r["group"] == group]
        assert rows, "report has no group %r" % group
        assert len(rows) == len(curves[0]), "%s: %d checkpoints, the runs have %d" % (group, len(rows), len(curves[0]))
        for k, row in enumerate(rows):
            assert float(row["rollouts"]) == float(curves[0][k]["rollouts"])
            assert int(row["runs"]) == len(curves)
            for c in value_columns:
                x = np.array([float(cv[k][c]) for cv in curves])
                mean, std = x.mean(), x.std(ddof=1) if len(x) > 1 else 0.0
                # report.csv and curve.csv carry 10 significant digits
                assert abs(float(row[c + "_mean"]) - mean) <= 1e-8 * max(1.0, abs(mean)), (group, k, c, row, mean)
                assert abs(float(row[c + "_std"]) - std) <= 1e-8 * max(1.0, abs(mean)), (group, k, c, row, std)
                checked += 1
    extra = set(r["group"] for r in report) - set(expected)
    assert not extra, "report has groups the manifest does not: %s" % extra
    print("check_report: %d values in %d groups agree with the runs' curves" % (checked, len(expected)))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
