"""Every shipped scenario gives the numbers stored in tests/data/scenario_results (see
tests/scenario_results.py): a change that should not change the results is checked here."""

import numpy as np
import pytest

from tests import scenario_results


@pytest.mark.slow
@pytest.mark.parametrize("name", scenario_results.shipped())
def test_shipped_scenario_reproduces_its_stored_results(name):
    expected = scenario_results.stored(name)
    got = scenario_results.sample(scenario_results.simulate(name))
    assert list(got.columns) == list(expected.columns)
    assert got.shape == expected.shape
    a, b = got.to_numpy(), expected.to_numpy()
    # Equal, but for rounding where a sum's order differs (the power residual columns).
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)
