"""Shared fixtures of the Python package's tests: the lsps command beside the module (the C++
path the Python one must agree with), the source tree's configs, and small, fast settings."""

import os
import shutil
import subprocess

import pytest

import lsps

SOURCE_DIR = os.environ.get("LSPS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
LSPS_COMMAND = os.environ.get("LSPS_COMMAND") or shutil.which("lsps")


def small_arm_settings(**overrides):
    """A 6-link arm-ik task small enough for a run of a few seconds."""
    s = lsps.Settings.load(os.path.join(SOURCE_DIR, "apps", "configs", "arm-ik.toml"))
    base = {
        "arm.joints": 6,
        "arm.steps": 20,
        "policy.features": 7,
        "policy.latent": 2,
        "run.iterations": 4,
        "run.rollouts_per_iteration": 8,
        "run.seed": 3,
    }
    base.update(overrides)
    for k, v in base.items():
        s[k] = v
    return s


def run_command(*args, check=True):
    if LSPS_COMMAND is None:
        pytest.fail("the lsps command is needed beside the module (LSPS_COMMAND or PATH)")
    p = subprocess.run([LSPS_COMMAND, *args], capture_output=True, text=True, timeout=600)
    if check and p.returncode != 0:
        pytest.fail("lsps %s failed (%d):\n%s\n%s" % (" ".join(args), p.returncode, p.stdout, p.stderr))
    return p


@pytest.fixture(scope="session")
def cli_run(tmp_path_factory):
    """A short arm-ik run of the lsps command: (folder, the settings it ran with)."""
    s = small_arm_settings()
    root = tmp_path_factory.mktemp("cli")
    config = root / "config.toml"
    config.write_text(s.to_toml())
    folder = root / "run"
    run_command("train", "--config", str(config), "--out", str(folder), "--quiet")
    return folder, s
