"""lsps.train from Python: progress reaches a Python callback, the GIL is released (another
Python thread keeps running), a callback's exception stops the run and the folder resumes, and the
NAO one-leg stand runs on the Simbody backend."""

import os
import threading
import time

import numpy as np
import pytest

import lsps
from conftest import small_arm_settings


def test_progress_callback_and_gil_released(tmp_path):
    # About 1.5 s of training here: long against the OS's scheduling on a loaded machine, so that
    # only a held GIL can silence the other thread for half of it.
    s = small_arm_settings(**{"run.iterations": 50, "run.rollouts_per_iteration": 30, "arm.joints": 20,
                              "arm.steps": 50, "policy.features": 19, "policy.latent": 5})
    points = []
    ticks = []
    stop = threading.Event()

    def counter():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=counter)
    t.start()
    start = time.monotonic()
    try:
        summary = lsps.train(s, out=str(tmp_path / "run"), progress=lambda p: points.append(p))
    finally:
        end = time.monotonic()
        stop.set()
        t.join()
    assert [p["iteration"] for p in points] == list(range(s["run.iterations"] + 1))
    assert all(np.isfinite(p["eval_return"]) for p in points)
    assert points[-1]["rollouts"] == s["run.iterations"] * s["run.rollouts_per_iteration"]
    # The counter thread ran all through the call: no gap of the call's length (GIL held) in its ticks.
    during = [x for x in ticks if start <= x <= end]
    assert len(during) >= 20, "the Python thread did not run during train()"
    gaps = np.diff([start] + during + [end])
    assert gaps.max() < 0.5 * (end - start), "a long stretch without the Python thread"
    assert summary["folder"] == str(tmp_path / "run")
    curve = lsps.read_curve(tmp_path / "run")
    # curve.csv carries 10 significant digits (learner/store's %.10g); the callback the doubles.
    np.testing.assert_allclose(curve["eval_return"], [p["eval_return"] for p in points], rtol=1e-9)


class Stop(Exception):
    pass


def test_callback_exception_stops_and_run_resumes(tmp_path):
    s = small_arm_settings(**{"run.iterations": 6})
    folder = tmp_path / "run"

    def stop_at_2(p):
        if p["iteration"] == 2:
            raise Stop("enough")

    with pytest.raises(Stop, match="enough"):
        lsps.train(s, out=str(folder), progress=stop_at_2)
    assert (folder / lsps.ROLLOUT_LOG).exists()
    done = lsps.train(s, resume=str(folder))
    curve = lsps.read_curve(folder)
    assert curve["iteration"][-1] == 6
    # Resumed to the same end as an uninterrupted run of the same seed.
    lsps.train(s, out=str(tmp_path / "whole"))
    a = lsps.read_policy(str(folder / lsps.POLICY_LATEST)).policy
    b = lsps.read_policy(str(tmp_path / "whole" / lsps.POLICY_LATEST)).policy
    assert np.array_equal(a.mean, b.mean)
    assert done["folder"] == str(folder)


def test_folder_with_a_run_is_refused(tmp_path):
    s = small_arm_settings(**{"run.iterations": 1})
    lsps.train(s, out=str(tmp_path / "run"))
    with pytest.raises(lsps.RunError, match="already holds a run") as info:
        lsps.train(s, out=str(tmp_path / "run"))
    assert info.value.exit_code == 2


def test_nao_stand_on_the_simbody_backend(tmp_path):
    source = os.environ.get("LSPS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
    s = lsps.Settings.load(os.path.join(source, "apps", "configs", "nao-stand.toml"),
                           ["run.iterations=1", "run.rollouts_per_iteration=4", "nao.filmstrip="])
    points = []
    summary = lsps.train(s, out=str(tmp_path / "nao"), progress=points.append)
    assert len(points) == 2
    assert "head_height_ratio" in points[0]["eval_metrics"] or points[0]["eval_metrics"]
    log = lsps.read_rollout_log(str(tmp_path / "nao" / lsps.ROLLOUT_LOG))
    arrays = lsps.rollout_arrays(log)
    assert arrays["theta"].shape[1:] == (25, s["policy.features"])
    assert arrays["q_meas_rad"].shape[2] == 25
    assert summary["folder"] == str(tmp_path / "nao")


def test_ctrl_c_stops_the_run_and_it_resumes(tmp_path):
    """SIGINT during train() (Python's KeyboardInterrupt) stops the run at an episode boundary; the
    folder resumes to the uninterrupted result."""
    import signal

    def settings():
        return small_arm_settings(**{"run.iterations": 60, "run.rollouts_per_iteration": 30, "arm.joints": 20,
                                     "arm.steps": 50, "policy.features": 19, "policy.latent": 5})

    folder = tmp_path / "run"
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        lsps.train(settings(), out=str(folder))
    timer.cancel()
    stopped_at = lsps.read_curve(folder)["iteration"]
    assert 0 < len(stopped_at) < 61, "the run was not stopped before its end"
    assert not lsps.read_rollout_log(str(folder / lsps.ROLLOUT_LOG)).damaged
    lsps.train(settings(), resume=str(folder))
    lsps.train(settings(), out=str(tmp_path / "whole"))
    a = lsps.read_policy(str(folder / lsps.POLICY_LATEST)).policy
    b = lsps.read_policy(str(tmp_path / "whole" / lsps.POLICY_LATEST)).policy
    assert np.array_equal(a.mean, b.mean) and np.array_equal(a.variance, b.variance)


def test_bad_setting_is_a_settings_error_before_any_run(tmp_path):
    s = small_arm_settings()
    s["policy.latent"] = 11  # > arm.joints = 6
    with pytest.raises(lsps.SettingsError):
        lsps.train(s, out=str(tmp_path / "run"))
    assert not (tmp_path / "run").exists()
