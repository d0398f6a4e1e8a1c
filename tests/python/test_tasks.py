"""The planar arm and the feature table against closed forms computed here."""

import numpy as np

import lsps


def forward_kinematics(q):
    d = len(q)
    angles = np.cumsum(q)
    return np.array([np.cos(angles).sum(), np.sin(angles).sum()]) / d


def test_end_effector_closed_form():
    arm = lsps.PlanarArm(5)
    assert arm.link_length_m == 0.2
    np.testing.assert_allclose(arm.end_effector_m(np.zeros(5)), [1.0, 0.0], atol=1e-15)
    q = np.array([np.pi / 2, 0, 0, 0, 0])
    np.testing.assert_allclose(arm.end_effector_m(q), [0.0, 1.0], atol=1e-15)
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = rng.normal(size=5)
        np.testing.assert_allclose(arm.end_effector_m(q), forward_kinematics(q), atol=1e-14)


def test_circle_rewards_closed_form():
    task = lsps.CircleTracking(4, 10)
    rng = np.random.default_rng(1)
    angles = rng.normal(size=(4, 10))
    targets = np.array([[0.4 + 0.2 * np.cos(2 * np.pi * t / 10), 0.3 + 0.2 * np.sin(2 * np.pi * t / 10)]
                        for t in range(10)])
    d = np.array([np.linalg.norm(forward_kinematics(angles[:, t]) - targets[t]) for t in range(10)])
    np.testing.assert_allclose(task.distances_m(angles), d, atol=1e-14)
    np.testing.assert_allclose(task.rewards(angles), np.exp(-d), atol=1e-14)
    np.testing.assert_allclose(task.target_m(3), targets[3], atol=1e-15)


def test_feature_table_closed_form():
    T, P = 30, 6
    phi = lsps.features(T, P)
    s = np.arange(T) / (T - 1)
    c = np.linspace(0, 1, P)
    w = 1.0 / (P - 1)
    g = np.exp(-0.5 * ((s[:, None] - c[None, :]) / w) ** 2)
    np.testing.assert_allclose(phi, g / g.sum(axis=1, keepdims=True), atol=1e-15)
    # The settings' task shape is the same table, transposed (P x T).
    shape = lsps.task_shape(lsps.Settings().set("arm.steps", T).set("policy.features", P))
    np.testing.assert_allclose(shape.features_pt, phi.T, atol=1e-15)
