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
