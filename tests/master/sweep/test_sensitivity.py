"""Sobol indices through the sweep's design and analysis, on the Ishigami function, whose indices
are known analytically (Ishigami & Homma 1990; a = 7, b = 0.1, inputs uniform on [-π, π])."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from master.sweep import design, sensitivity
from master.sweep.spec import Sweep

A, B = 7.0, 0.1


def ishigami_indices() -> tuple[list[float], list[float]]:
    """First- and total-order indices from the function's variance decomposition."""
    v1 = 0.5 * (1 + B * math.pi ** 4 / 5) ** 2
    v2 = A ** 2 / 8
    v13 = B ** 2 * math.pi ** 8 * (1 / 18 - 1 / 50)
    total = v1 + v2 + v13
    return [v1 / total, v2 / total, 0.0], [(v1 + v13) / total, v2 / total, v13 / total]


def test_ishigami_indices_from_the_sobol_sampler():
    sweep = Sweep.model_validate({
        "scenario": "unused.yaml",
        "sample": {"method": "sobol", "n": 2048, "seed": 4,
                   "factors": {x: {"low": -math.pi, "high": math.pi} for x in ("x1", "x2", "x3")}}})
    points = design.points(sweep)
    x = np.array([[p.values[n] for n in ("x1", "x2", "x3")] for p in points])
    y = np.sin(x[:, 0]) + A * np.sin(x[:, 1]) ** 2 + B * x[:, 2] ** 4 * np.sin(x[:, 0])
    table = sensitivity.indices(sweep.sample, y)
    first, total = ishigami_indices()
    assert list(table["factor"]) == ["x1", "x2", "x3"]
    assert table["S1"].to_numpy() == pytest.approx(first, abs=0.03)
    assert table["ST"].to_numpy() == pytest.approx(total, abs=0.03)
    assert (table["S1_conf"] < 0.05).all()


def test_sensitivity_file_and_chart_from_samples(tmp_path):
    sweep = Sweep.model_validate({
        "scenario": "unused.yaml", "metrics": ["wall_time", "energy_residual"],
        "sample": {"method": "sobol", "n": 64, "seed": 0,
                   "factors": {"a": {"low": 0, "high": 1},
                               "b": {"low": 1, "high": 100, "log": True}}}})
    points = design.points(sweep)
    frame = pd.DataFrame({"sample": [p.index for p in points], "status": "ok",
                          "wall_time": [p.values["a"] for p in points],
                          "energy_residual": [math.log(p.values["b"]) for p in points]})
    frame.to_parquet(tmp_path / "samples.parquet")
    written = sensitivity.write(sweep, tmp_path / "samples.parquet", tmp_path)
    assert [p.name for p in written] == ["sensitivity.csv", "sensitivity.png"]
    table = pd.read_csv(written[0]).set_index(["metric", "factor"])
    # each metric depends on one factor alone (through a monotone map): that factor explains it all
    assert table.loc[("wall_time", "a"), "ST"] == pytest.approx(1.0, abs=0.05)
    assert table.loc[("wall_time", "b"), "ST"] == pytest.approx(0.0, abs=0.05)
    assert table.loc[("energy_residual", "b"), "S1"] == pytest.approx(1.0, abs=0.1)
