"""The expansion of a sweep's factors into samples, against hand-computed lists."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.stats import qmc

from master.sweep import design
from master.sweep.spec import Sweep, SweepError


def sweep(**data) -> Sweep:
    return Sweep.model_validate({"scenario": "base.yaml", **data})


def values(s: Sweep) -> list[dict]:
    return [p.values for p in design.points(s)]


def test_grid_is_the_product_with_the_first_factor_slowest():
    s = sweep(factors={"a": {"values": [1, 2]}, "b": {"values": ["x", "y", "z"]}})
    assert values(s) == [{"a": 1, "b": "x"}, {"a": 1, "b": "y"}, {"a": 1, "b": "z"},
                         {"a": 2, "b": "x"}, {"a": 2, "b": "y"}, {"a": 2, "b": "z"}]


def test_linspace_and_geomspace():
    s = sweep(factors={"a": {"linspace": [0, 1, 5]}, "b": {"geomspace": [1, 1000, 4]}})
    points = values(s)
    assert [p["a"] for p in points[::4]] == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert [p["b"] for p in points[:4]] == pytest.approx([1.0, 10.0, 100.0, 1000.0])


def test_zip_pairs_values_and_combines_with_the_grid():
    s = sweep(factors={"g": {"values": [10, 20]}},
              zip=[{"step": {"values": [1e-3, 5e-4]},
                    "record.interval": {"values": [0.01, 0.005]}}])
    assert values(s) == [{"g": 10, "step": 1e-3, "record.interval": 0.01},
                         {"g": 10, "step": 5e-4, "record.interval": 0.005},
                         {"g": 20, "step": 1e-3, "record.interval": 0.01},
                         {"g": 20, "step": 5e-4, "record.interval": 0.005}]


def test_repeats_number_samples_consecutively():
    points = design.points(sweep(factors={"a": {"values": [1, 2]}}, repeats=3))
    assert [(p.index, p.values["a"], p.repeat) for p in points] == \
        [(0, 1, 0), (1, 1, 1), (2, 1, 2), (3, 2, 0), (4, 2, 1), (5, 2, 2)]


def test_zip_of_unequal_lengths_is_a_one_line_error():
    with pytest.raises(ValueError, match="equally many values"):
        sweep(zip=[{"a": {"values": [1, 2]}, "b": {"values": [1]}}])


def test_random_sampler_is_seeded_uniform_in_the_range():
    s = sweep(sample={"method": "random", "n": 5, "seed": 7,
                      "factors": {"a": {"low": 2, "high": 4}, "b": {"low": -1, "high": 0}}})
    unit = np.random.default_rng(7).random((5, 2))
    expected = [{"a": 2 + 2 * u[0], "b": -1 + u[1]} for u in unit]
    assert values(s) == [pytest.approx(e) for e in expected]
    assert values(s) == values(s)


def test_latin_hypercube_has_one_point_per_stratum():
    n = 8
    s = sweep(sample={"method": "lhs", "n": n, "seed": 3,
                      "factors": {"a": {"low": 0, "high": 8}, "b": {"low": 0, "high": 1}}})
    points = values(s)
    assert sorted(int(p["a"]) for p in points) == list(range(n))   # one point in each [k, k+1)
    assert sorted(int(p["b"] * n) for p in points) == list(range(n))
    expected = qmc.LatinHypercube(2, seed=3).random(n)
    assert [p["a"] for p in points] == pytest.approx(8 * expected[:, 0])


def test_plain_sobol_points_and_log_scale():
    s = sweep(sample={"method": "sobol", "n": 4, "seed": 1, "saltelli": False,
                      "factors": {"k": {"low": 10, "high": 1000, "log": True}}})
    unit = qmc.Sobol(1, scramble=True, seed=1).random(4)[:, 0]
    assert [p["k"] for p in values(s)] == pytest.approx(10 * 100 ** unit)


def test_saltelli_design_size():
    s = sweep(sample={"method": "sobol", "n": 8, "factors": {n: {"low": 0, "high": 1}
                                                              for n in ("a", "b", "c")}})
    assert len(design.points(s)) == 8 * (2 * 3 + 2)
    first = sweep(sample={"method": "sobol", "n": 8, "second_order": False,
                          "factors": {n: {"low": 0, "high": 1} for n in ("a", "b", "c")}})
    assert len(design.points(first)) == 8 * (3 + 2)


def test_sobol_needs_a_power_of_two():
    with pytest.raises(ValueError, match="power of two"):
        sweep(sample={"method": "sobol", "n": 6, "factors": {"a": {"low": 0, "high": 1}}})


def test_overrides_set_keys_and_scale_base_values():
    s = sweep(set={"stop": 0.5},
              factors={"stiffness": {"values": [3.0],
                                     "scales": ["coupling.k_t", "algorithm.tolerance"]},
                       "coupling.d_t": {"values": [[1, 2, 3]]}})
    base = {"fmus": {"coupling": "coupling"}, "parameters": {"coupling": {"k_t": [1.0, 2.0, 5.0]}},
            "algorithm": {"tolerance": 1e-8}}
    changes = dict(o.split("=", 1) for o in design.overrides(s, base, values(s)[0]))
    assert {k: json.loads(v) for k, v in changes.items()} == {
        "stop": 0.5, "coupling.k_t": [3.0, 6.0, 15.0], "algorithm.tolerance": pytest.approx(3e-8),
        "coupling.d_t": [1, 2, 3]}


def test_scaling_an_unset_value_is_a_one_line_error():
    s = sweep(factors={"x": {"values": [2.0], "scales": ["coupling.k_r"]}})
    with pytest.raises(SweepError, match="x scales coupling.k_r, which the base scenario does not"):
        design.overrides(s, {"fmus": {"coupling": "c"}, "parameters": {}}, {"x": 2.0})
