"""Bad input raises with a clear message: wrong shapes, NaN, unknown settings, a refused batch."""

import numpy as np
import pytest

import lsps
from conftest import small_arm_settings


@pytest.fixture
def learner():
    return lsps.Learner(small_arm_settings())


def good_rollout(learner, rng=1):
    p = learner.propose(lsps.Rng(rng))
    return p.rollout(np.full(learner.shape.steps, 0.5))


def test_wrong_theta_shape(learner):
    bad = lsps.Rollout(np.zeros((3, 3)), np.zeros(learner.shape.steps))
    with pytest.raises(ValueError, match=r"rollouts\[0\]\.theta is 3 x 3, the task's D x P is 6 x 7"):
        learner.update([bad])


def test_wrong_rewards_length(learner):
    r = good_rollout(learner)
    r.rewards = np.zeros(3)
    with pytest.raises(ValueError, match="rewards has 3 steps, the task has T = 20"):
        learner.update([good_rollout(learner), r])


def test_nan_reward_raises_and_leaves_policy(learner):
    before = learner.policy.mean.copy()
    r = good_rollout(learner)
    rewards = r.rewards.copy()
    rewards[4] = np.nan
    r.rewards = rewards
    with pytest.raises(ValueError, match="not finite"):
        learner.update([good_rollout(learner, k) for k in range(5)] + [r])
    assert np.array_equal(learner.policy.mean, before) and learner.version == 0


def test_aborted_rollout_is_dropped_and_counted(learner):
    batch = [good_rollout(learner, k) for k in range(8)]
    batch[2].aborted = True
    rewards = batch[2].rewards.copy()
    rewards[0] = np.nan
    batch[2].rewards = rewards
    assert learner.update(batch) == 1 and learner.version == 1


def test_non_array_input_is_a_type_error(learner):
    with pytest.raises(TypeError):
        lsps.Rollout("theta", np.zeros(20))
    with pytest.raises(TypeError):
        learner.update([1, 2, 3])


def test_settings_errors():
    s = lsps.Settings()
    with pytest.raises(lsps.SettingsError, match="policy.latnt"):
        s.set("policy.latnt", 3)
    with pytest.raises(lsps.SettingsError):
        s["run.iterations"] = "many"
    with pytest.raises(lsps.SettingsError, match="nope"):
        s["nope.nothing"]
    s["run.algorithm"] = "simulated-annealing"
    with pytest.raises(lsps.SettingsError, match="algorithm"):
        s.validate()
    with pytest.raises(lsps.SettingsError, match="algorithm"):
        lsps.Learner(s)
    with pytest.raises(lsps.SettingsError, match="broken.toml"):
        lsps.Settings.parse("[run\nseed = ", "broken.toml")
    assert issubclass(lsps.SettingsError, ValueError) and issubclass(lsps.SettingsError, lsps.Error)


def test_bad_policy_for_the_task(learner):
    pol = learner.policy
    with pytest.raises(lsps.LearnerError, match="the task needs 6 x 7"):
        learner.policy = lsps.Policy(np.zeros((2, 2)), np.zeros((2, 1)), np.ones(2))
    bad = lsps.Policy(pol.mean, pol.projection, -np.ones(6))
    with pytest.raises(lsps.LearnerError):
        learner.policy = bad


def test_features_out_of_range():
    with pytest.raises(ValueError, match="features"):
        lsps.features(1, 5)
    with pytest.raises(ValueError):
        lsps.features(50, 1000)
