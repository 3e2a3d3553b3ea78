"""The warm-started bounded least squares finds the unique optimum scipy's BVLS finds."""

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from master.paper import box_least_squares


@pytest.mark.parametrize("seed", range(20))
def test_the_optimum_is_scipys_from_any_start(seed):
    rng = np.random.default_rng(seed)
    n, m = 12, 8
    # as in a static optimization: torque rows, scaled, above an identity (the effort term)
    A = np.vstack([rng.normal(size=(m, n)) * 30.0, np.eye(n)])
    b = np.concatenate([rng.normal(size=m) * 60.0, np.zeros(n)])
    expected = lsq_linear(A, b, bounds=(0.0, 1.0), method="bvls").x
    for guess in (None, rng.uniform(size=n), np.ones(n)):
        x = box_least_squares.solve(A, b, guess)
        assert np.all((x >= 0.0) & (x <= 1.0))
        np.testing.assert_allclose(x, expected, atol=1e-8)
    assert 0 < np.count_nonzero((expected > 1e-9) & (expected < 1 - 1e-9)) < n  # bounds active


def test_an_unconstrained_optimum_inside_the_box_is_the_plain_least_squares():
    A = np.array([[2.0, 0.0], [0.0, 4.0], [1.0, 1.0]])
    b = np.array([1.0, 1.0, 0.5])
    inside = np.linalg.lstsq(A, b, rcond=None)[0]
    assert np.all((inside > 0) & (inside < 1))
    np.testing.assert_allclose(box_least_squares.solve(A, b), inside, atol=1e-12)


def test_the_normal_equations_give_the_same_optimum_and_so_does_the_fallback(monkeypatch):
    rng = np.random.default_rng(7)
    n, m = 12, 8
    A = np.vstack([rng.normal(size=(m, n)) * 30.0, np.eye(n)])
    b = np.concatenate([rng.normal(size=m) * 60.0, np.zeros(n)])
    expected = lsq_linear(A, b, bounds=(0.0, 1.0), method="bvls").x
    np.testing.assert_allclose(box_least_squares.solve_normal(A.T @ A, A.T @ b), expected, atol=1e-8)
    # where the active set does not settle, BVLS takes over from the same H and g
    monkeypatch.setattr(box_least_squares, "MAX_PASSES", 0)
    np.testing.assert_allclose(box_least_squares.solve_normal(A.T @ A, A.T @ b), expected, atol=1e-8)
