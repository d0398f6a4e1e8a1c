"""One PePPcEr EM step checked against a NumPy implementation of the paper's eqs. 16-23 written
here (Algorithm 1: E-step at the sampling policy, M by eq. 19, W by eq. 21 about the sampling
mean, sigma^2 by eq. 23 with the new W; C = (sigma^2 I + W^T W)^-1)."""

import numpy as np

import lsps
from conftest import small_arm_settings


def em_step_reference(Phi, M0, W0, s0, actions, q):
    """actions: list of D x T; q: list of T weights; Phi: P x T; isotropic sigma^2 = s0."""
    D, P = M0.shape
    N = W0.shape[1]
    A = np.zeros((D, P))
    B = np.zeros((P, P))
    C = np.linalg.inv(s0 * np.eye(N) + W0.T @ W0)
    S_ay = np.zeros((D, N))
    S_yy = np.zeros((N, N))
    posteriors = []
    for a_h, q_h in zip(actions, q):
        for t in range(Phi.shape[1]):
            phi = Phi[:, t]
            tr = phi @ phi
            a = a_h[:, t]
            A += q_h[t] * np.outer(a, phi) / tr
            B += q_h[t] * np.outer(phi, phi) / tr
            r = a - M0 @ phi
            Ey = C @ W0.T @ r                                 # eq. 16
            Eyy = C * s0 * tr + np.outer(Ey, Ey)              # eq. 17
            S_ay += q_h[t] * np.outer(r, Ey) / tr
            S_yy += q_h[t] * Eyy / tr
            posteriors.append((q_h[t], tr, r, Ey, Eyy))
    M = A @ np.linalg.inv(B)                                  # eq. 19
    W = S_ay @ np.linalg.inv(S_yy)                            # eq. 21
    num = 0.0
    qsum = 0.0
    for qt, tr, r, Ey, Eyy in posteriors:                     # eq. 23
        num += qt / tr * (r @ r - 2 * r @ W @ Ey + np.trace(Eyy @ W.T @ W))
        qsum += qt
    sigma2 = num / (D * qsum)
    return M, W, sigma2


def test_one_em_step_matches_numpy_reference():
    s = small_arm_settings(**{
        "learner.weighting": "return", "learner.transform": "none", "learner.residual_mean": "old",
        "learner.mean_ridge": 0.0, "learner.importance_best_k": 0, "learner.variance_floor": 1e-12,
        "learner.variance_ceiling": 1e6, "learner.guard_fraction": 0.0, "policy.initial_variance": 0.02,
        "policy.w_scale": 0.3, "run.rollouts_per_iteration": 12})
    learner = lsps.Learner(s)
    Phi = learner.shape.features_pt
    start = learner.policy
    M0, W0, s0 = start.mean.copy(), start.projection.copy(), float(start.variance[0])
    assert np.all(start.variance == s0), "isotropic PePPcEr keeps one sigma^2"
    task = lsps.CircleTracking(s["arm.joints"], s["arm.steps"])
    rng = lsps.Rng(11)
    batch, actions, q = [], [], []
    for _ in range(learner.rollouts_per_update):
        p = learner.propose(rng)
        a = p.theta @ Phi
        r = task.rewards(a)
        batch.append(p.rollout(r))
        actions.append(a)
        q.append(np.full(Phi.shape[1], r.sum()))  # weighting "return": Q_t = R for every t
    learner.update(batch)
    M, W, sigma2 = em_step_reference(Phi, M0, W0, s0, actions, q)
    after = learner.policy
    np.testing.assert_allclose(after.mean, M, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(after.projection, W, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(after.variance, np.full(M.shape[0], sigma2), rtol=1e-9)
    # The step moved something: the comparison is not of a policy with itself.
    assert np.abs(after.mean - M0).max() > 1e-3
    assert abs(sigma2 - s0) > 1e-6


def test_proposal_is_mean_plus_latent_plus_noise():
    """Theta = M + W Z^T + E (paper Sec. IV) for the proposal's own Z and E."""
    s = small_arm_settings()
    learner = lsps.Learner(s)
    p = learner.propose(lsps.Rng(5))
    pol = learner.policy
    np.testing.assert_allclose(p.theta, pol.mean + pol.projection @ p.latent_z.T + p.noise_e, atol=1e-14)
    assert p.latent_z.shape == (s["policy.features"], s["policy.latent"])


def test_same_seed_same_proposals_and_policy():
    def run():
        learner = lsps.Learner(small_arm_settings())
        task = lsps.CircleTracking(6, 20)
        rng = lsps.Rng(2)
        for _ in range(3):
            batch = []
            for _ in range(learner.rollouts_per_update):
                p = learner.propose(rng)
                batch.append(p.rollout(task.rewards(p.theta @ learner.shape.features_pt)))
            learner.update(batch)
        return learner.policy
    a, b = run(), run()
    assert np.array_equal(a.mean, b.mean) and np.array_equal(a.projection, b.projection)
    assert np.array_equal(a.variance, b.variance)


def test_every_algorithm_of_the_command_learns_from_python():
    """Each learner the command offers, built from the same settings, improves the arm from Python."""
    task = lsps.CircleTracking(6, 20)
    for algorithm in ("peppcer", "peppcer-diag", "power", "power-adaptive", "power-adaptive-joint", "cmaes"):
        s = small_arm_settings(**{"run.algorithm": algorithm, "run.rollouts_per_iteration": 12})
        learner = lsps.Learner(s)
        phi = learner.shape.features_pt
        rng = lsps.Rng(4)
        first = task.distances_m(learner.mean_theta() @ phi).sum()
        for _ in range(25):
            batch = []
            for _ in range(learner.rollouts_per_update):
                p = learner.propose(rng)
                batch.append(p.rollout(task.rewards(p.theta @ phi)))
            learner.update(batch)
        last = task.distances_m(learner.mean_theta() @ phi).sum()
        assert learner.version >= 25, algorithm
        assert last < 0.9 * first, "%s: sum D %.3f -> %.3f" % (algorithm, first, last)
        if algorithm == "cmaes":
            assert learner.policy.projection.shape[1] == 0


def test_the_guard_reads_the_fall_metric_passed_from_python():
    """observe_evaluation(metrics=...) reaches learner.fall_metric: after a stand, an evaluation
    that returns twice as much but whose head_fraction is under the bar is rejected, and the same
    evaluation without the metric (or above the bar) is not."""
    s = small_arm_settings(**{"learner.guard_fraction": 0.5, "learner.fall_metric": "head_fraction",
                              "learner.fall_below": 0.9, "learner.guard_prefers_standing": True})
    verdicts = []
    for metrics in ({"head_fraction": 0.4}, {}, {"head_fraction": 0.95}):
        learner = lsps.Learner(s)
        Phi = learner.shape.features_pt
        task = lsps.CircleTracking(s["arm.joints"], s["arm.steps"])
        rng = lsps.Rng(5)
        assert not learner.observe_evaluation(1.0, metrics={"head_fraction": 1.0})
        batch = []
        for _ in range(learner.rollouts_per_update):
            p = learner.propose(rng)
            batch.append(p.rollout(task.rewards(p.theta @ Phi)))
        learner.update(batch)  # a new policy: its evaluation is judged against the record
        verdicts.append(learner.observe_evaluation(2.0, metrics=metrics))
    assert verdicts == [True, False, False]


def test_restore_now_carries_out_the_guards_deferred_restore():
    """After observe_evaluation(now=False) rejects a policy, restore_now() goes back to the
    recorded policy at once (its mean, read before the update) and advances the version; with
    nothing pending it does nothing."""
    s = small_arm_settings(**{"learner.guard_fraction": 0.5})
    learner = lsps.Learner(s)
    Phi = learner.shape.features_pt
    task = lsps.CircleTracking(s["arm.joints"], s["arm.steps"])
    rng = lsps.Rng(5)
    recorded = learner.mean_theta().copy()
    assert not learner.observe_evaluation(1.0)
    assert not learner.restore_now()
    batch = []
    for _ in range(learner.rollouts_per_update):
        p = learner.propose(rng)
        batch.append(p.rollout(task.rewards(p.theta @ Phi)))
    learner.update(batch)
    updated_version = learner.version
    assert not (learner.mean_theta() == recorded).all()
    assert learner.observe_evaluation(0.1)  # under half the record: rejected, the restore deferred
    assert learner.version == updated_version
    assert learner.restore_now()
    assert learner.version == updated_version + 1
    assert (learner.mean_theta() == recorded).all()
    assert not learner.restore_now()
