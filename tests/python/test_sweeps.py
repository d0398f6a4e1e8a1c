"""Sweeps and reports from Python: the manifest's runs as `lsps sweep` lists them, each run trained
from its settings, and lsps.report's numbers against NumPy over the runs' own curves."""

import os

import numpy as np
import pytest

import lsps
from conftest import SOURCE_DIR, run_command

MANIFEST = """
out = "runs"
config = "%s"
seeds = [1, 2, 3]
set = ["run.iterations=3", "run.rollouts_per_iteration=8", "arm.joints=6", "arm.steps=20", "policy.features=7"]
[axes]
"run.algorithm" = ["peppcer", "power"]
""" % os.path.join(SOURCE_DIR, "apps", "configs", "arm-ik.toml")


@pytest.fixture
def manifest(tmp_path):
    p = tmp_path / "sweep.toml"
    p.write_text(MANIFEST)
    return p


def test_sweep_runs_as_the_command_lists_them(manifest):
    sweep = lsps.Sweep.load(str(manifest))
    assert len(sweep) == 6 and sweep.seeds == [1, 2, 3]
    listed = run_command("sweep", str(manifest), "--list").stdout.split("\n")
    for r, line in zip(sweep.runs, listed):
        index, rid, folder = line.split(" ")
        assert (r.index, r.id, r.folder) == (int(index), rid, folder)
    commands = run_command("sweep", str(manifest), "--commands", "--lsps", "lsps").stdout.splitlines()
    assert commands == [sweep.command(i, "lsps") for i in range(len(sweep))]
    assert sweep.runs[4].group == "algorithm=power" and sweep.runs[4].seed == 2
    s = sweep.settings(4)
    assert s["run.algorithm"] == "power" and s["run.seed"] == 2 and s["run.output"] == sweep.runs[4].folder


def test_report_matches_numpy_over_the_curves_and_names_the_missing(manifest, tmp_path):
    sweep = lsps.Sweep.load(str(manifest))
    for i in range(len(sweep) - 1):  # the last run is left out: the report must name it
        lsps.train(sweep.settings(i))
    r = lsps.report(manifest=str(manifest), out=str(tmp_path / "report"))
    assert r["runs_total"] == 6
    assert [m["id"] for m in r["not_merged"]] == [sweep.runs[5].id]
    assert r["not_merged"][0]["state"] == "missing"
    for group in ("algorithm=peppcer", "algorithm=power"):
        runs = [x for x in sweep.runs if x.group == group and x.index != 5]
        curves = [lsps.read_curve(x.folder) for x in runs]
        g = r["groups"][group]
        assert sorted(g["run_ids"]) == sorted(x.id for x in runs)
        np.testing.assert_array_equal(g["rollouts"], curves[0]["rollouts"])
        for col in r["value_columns"]:
            values = np.stack([c[col] for c in curves])
            np.testing.assert_allclose(g["mean"][col], values.mean(axis=0), rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(g["std"][col], values.std(axis=0, ddof=1), rtol=1e-7, atol=1e-9)
    assert (tmp_path / "report" / "report.csv").exists() and (tmp_path / "report" / "report.md").exists()


def test_bad_manifest_and_bad_run_setting(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('out = "o"\nseeds = [1]\nwhat = 1\n')
    with pytest.raises(lsps.SettingsError, match="unknown key 'what'"):
        lsps.Sweep.load(str(bad))
    bad.write_text('out = "o"\nseeds = [1]\n[axes]\n"policy.latent" = [2, 99]\n')
    sweep = lsps.Sweep.load(str(bad))
    with pytest.raises(lsps.SettingsError, match="latent-99"):
        sweep.settings(1)
    with pytest.raises(ValueError):
        lsps.report()
