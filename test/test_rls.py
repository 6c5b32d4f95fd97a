"""Recursive least squares (``mdp.rls``): exact fits, forgetting, bounded covariance."""

import numpy as np
import pytest

from bumper_mdp.mdp.rls import RecursiveLeastSquares


def test_rls_recovers_a_noise_free_linear_model():
    rng = np.random.default_rng(0)
    theta = rng.normal(size=5)
    rls = RecursiveLeastSquares(5, initial_covariance=1e8)
    for _ in range(50):
        x = rng.normal(size=5)
        rls.update(x, x @ theta)
    assert np.allclose(rls.theta, theta, atol=1e-5)
    assert np.allclose(rls.C, rls.C.T)


def test_rls_forgetting_tracks_a_change_and_no_forgetting_does_not():
    rng = np.random.default_rng(1)
    fast, slow = RecursiveLeastSquares(2, 0.8), RecursiveLeastSquares(2, 1.0)
    for q in range(400):
        theta = np.array([1.0, 2.0]) if q < 200 else np.array([5.0, -1.0])
        x = rng.normal(size=2)
        y = x @ theta + rng.normal(scale=0.01)
        fast.update(x, y)
        slow.update(x, y)
    assert np.allclose(fast.theta, [5.0, -1.0], atol=0.05)
    assert not np.allclose(slow.theta, [5.0, -1.0], atol=0.5)


def test_rls_covariance_bounded_without_excitation():
    rls = RecursiveLeastSquares(3, forgetting=0.9, initial_covariance=10.0)
    for _ in range(500):  # only the first direction is ever excited
        rls.update([1.0, 0.0, 0.0], 2.0)
    assert np.diag(rls.C).max() <= rls.max_variance * (1 + 1e-12)
    assert np.all(np.linalg.eigvalsh(rls.C) > 0)
    assert np.allclose(rls.C, rls.C.T)
    assert rls.theta[0] == pytest.approx(2.0)
