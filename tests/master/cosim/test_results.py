"""Result files: the table, its JSON sidecar, loading back."""

from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest

import master
from master.cosim import results, scenario, simulation
from master.cosim.results import ResultError
from tests.master.conftest import two_mass

HAS_PARQUET = any(importlib.util.find_spec(m) for m in ("pyarrow", "fastparquet"))


@pytest.fixture
def result(write_scenario):
    run = simulation.run(master.bind(scenario.load(write_scenario(two_mass(stop=0.05)))))
    assert run.completed
    return run


def test_columns_time_master_and_vector_elements(result):
    columns = list(result.frame.columns)
    assert columns[:6] == ["time", "master.step", "master.iterations", "master.energy_residual",
                           "master.power_residual.spring.F_a", "master.power_residual.spring.F_b"]
    assert {"a.x[1]", "a.x[3]", "spring.energy", "b.v[2]"} <= set(columns)
    assert result.vector("a.x").shape == (51, 3)


@pytest.mark.parametrize("suffix", [".csv", pytest.param(".parquet", marks=pytest.mark.skipif(
    not HAS_PARQUET, reason="no Parquet engine (pyarrow) installed"))])
def test_written_result_loads_back_exactly_with_its_metadata(result, tmp_path, suffix):
    path = results.write(result, tmp_path / f"run{suffix}")
    loaded = results.load(path)
    np.testing.assert_array_equal(loaded.frame.to_numpy(), result.frame.to_numpy())
    assert list(loaded.frame.columns) == list(result.frame.columns)
    meta = json.loads((tmp_path / "run.json").read_text())
    assert meta["status"] == "completed"
    assert meta["scenario"]["parameters"]["spring"] == {"k": 100.0, "d": 1.0}
    assert meta["fmus"]["a"]["guid"] == result.fmus["a"]["guid"]
    assert len(meta["fmus"]["a"]["sha256"]) == 64
    assert meta["versions"]["fmpy"] == "0.3.32"
    assert meta["statistics"]["steps"] == 50
    assert loaded.statistics == meta["statistics"] and loaded.status == "completed"


def test_unknown_format_is_refused_before_a_run(tmp_path):
    with pytest.raises(ResultError, match=".csv or .parquet"):
        results.check_writable(tmp_path / "run.xlsx")


def test_loading_a_missing_result_is_a_clear_error(tmp_path):
    with pytest.raises(ResultError, match="not found"):
        results.load(tmp_path / "none.csv")
