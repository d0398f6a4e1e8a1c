"""The Python and the C++ paths give the same policy for the same seed: a training run from
lsps.train against `lsps train`, and one update by lsps.Learner against the run's own update and
against `lsps update`, each compared exactly."""

import os

import numpy as np

import lsps
from conftest import run_command, small_arm_settings


def policy_arrays(path):
    p = lsps.read_policy(str(path)).policy
    return p.mean, p.projection, p.variance


def assert_same_policy(a, b):
    for x, y in zip(a, b):
        assert x.shape == y.shape and np.array_equal(x, y)


def test_train_from_python_equals_the_command(cli_run, tmp_path):
    folder, s = cli_run
    summary = lsps.train(s, out=str(tmp_path / "py"))
    assert summary["folder"] == str(tmp_path / "py")
    assert_same_policy(policy_arrays(folder / lsps.POLICY_LATEST), policy_arrays(tmp_path / "py" / lsps.POLICY_LATEST))
    cli_log = lsps.read_rollout_log(str(folder / lsps.ROLLOUT_LOG))
    py_log = lsps.read_rollout_log(str(tmp_path / "py" / lsps.ROLLOUT_LOG))
    assert len(cli_log) == len(py_log) > 0
    for field in ("theta", "actions", "rewards", "q_cmd_rad"):
        assert np.array_equal(cli_log.stack(field), py_log.stack(field)), field
    cli_curve, py_curve = lsps.read_curve(folder), lsps.read_curve(tmp_path / "py")
    assert np.array_equal(cli_curve["eval_return"], py_curve["eval_return"])
    # The same RT loop: every episode ran on it, with no heap allocation on the RT thread.
    assert summary["rt"]["rt_heap_allocations"] == 0
    assert summary["rt"]["episodes_completed"] == len(py_log)


def test_one_update_from_the_log_equals_the_run_and_lsps_update(cli_run, tmp_path):
    folder, _ = cli_run
    s = lsps.Settings.parse((folder / lsps.SETTINGS_FILE).read_text(), "settings.toml")
    v0 = lsps.read_policy(lsps.policy_path(str(folder), 0))
    v1 = lsps.read_policy(lsps.policy_path(str(folder), 1))
    log = lsps.read_rollout_log(str(folder / lsps.ROLLOUT_LOG))
    batch = [e for e in (log[i] for i in range(len(log)))
             if e.kind == "sample" and e.usable and e.policy_version == v0.version]
    assert len(batch) == s["run.rollouts_per_iteration"]
    learner = lsps.Learner(s)
    learner.policy = v0.policy
    learner.update(batch)
    ours = (learner.policy.mean, learner.policy.projection, learner.policy.variance)
    assert_same_policy(ours, (v1.policy.mean, v1.policy.projection, v1.policy.variance))
    out = tmp_path / "updated.lsps"
    config = tmp_path / "settings.toml"
    config.write_text(s.to_toml())
    run_command("update", "--config", str(config), "--rollouts", str(folder / lsps.ROLLOUT_LOG),
                "--policy", lsps.policy_path(str(folder), 0), "--out", str(out))
    assert_same_policy(ours, policy_arrays(out))


def test_nao_stand_from_python_equals_the_command(tmp_path):
    source = os.environ.get("LSPS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
    overrides = ["run.iterations=1", "run.rollouts_per_iteration=4", "nao.filmstrip="]
    config = os.path.join(source, "apps", "configs", "nao-stand.toml")
    run_command("train", "--config", config, *sum((["--set", o] for o in overrides), []),
                "--out", str(tmp_path / "cli"), "--quiet")
    lsps.train(lsps.Settings.load(config, overrides), out=str(tmp_path / "py"))
    assert_same_policy(policy_arrays(tmp_path / "cli" / lsps.POLICY_LATEST),
                       policy_arrays(tmp_path / "py" / lsps.POLICY_LATEST))
    a = lsps.read_rollout_log(str(tmp_path / "cli" / lsps.ROLLOUT_LOG))
    b = lsps.read_rollout_log(str(tmp_path / "py" / lsps.ROLLOUT_LOG))
    # Every measured joint from the second tick on. The first row of an episode is read before the
    # plant's reset to StandInit takes effect: it is the posture held while the learner computed the
    # update, and how many ticks that hold lasts depends on the learner thread's timing, not on the
    # seed (two runs of the command here agree on it; the Python run's learner publishes later).
    assert np.array_equal(a.stack("q_meas_rad")[:, 1:, :], b.stack("q_meas_rad")[:, 1:, :])
    assert np.array_equal(a.stack("q_cmd_rad"), b.stack("q_cmd_rad"))
    assert np.array_equal(a.column("return"), b.column("return"))
