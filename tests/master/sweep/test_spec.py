"""Sweep files: mistakes are one-line errors naming the place, and the command exits with 2."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from master import cli
from master.sweep import spec
from tests.master.conftest import DATA


def write(tmp_path: Path, data: dict) -> Path:
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("data, message", [
    ({"scenario": str(DATA / "two_mass.yaml"), "factorz": {}}, "factorz: unknown key"),
    ({"scenario": str(DATA / "two_mass.yaml"), "metrics": ["efort"]}, "unknown metric 'efort'"),
    ({"scenario": str(DATA / "two_mass.yaml"),
      "factors": {"a.m": {"values": [1], "linspace": [0, 1, 2]}}},
     "give exactly one of values, linspace, geomspace"),
    ({"scenario": str(DATA / "two_mass.yaml"), "factors": {"a.m": {"values": [1]}},
      "zip": [{"a.m": {"values": [2]}}]}, "factor 'a.m' is varied twice"),
    ({"scenario": str(DATA / "two_mass.yaml"),
      "sample": {"method": "lhs", "n": 4, "factors": {"a.m": {"low": 2, "high": 1}}}},
     "high (1.0) must be above low (2.0)"),
    ({"scenario": "missing.yaml"}, "scenario: file not found"),
])
def test_mistakes_are_one_line(tmp_path, data, message):
    with pytest.raises(spec.SweepError, match=re.escape(message)) as error:
        spec.load(write(tmp_path, data))
    assert "\n" not in str(error.value)


def test_bad_yaml_names_its_line(tmp_path):
    path = tmp_path / "sweep.yaml"
    path.write_text("scenario: a.yaml\nfactors: {a: [1, 2}\n")
    with pytest.raises(spec.SweepError, match=r"sweep.yaml: line 2: not valid YAML"):
        spec.load(path)


def test_the_command_exits_with_2_naming_the_bad_sample(tmp_path, test_fmus, capsys):
    path = write(tmp_path, {"scenario": str(DATA / "two_mass.yaml"),
                            "factors": {"a.m": {"values": [1.0, "heavy"]}}})
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert "sample 1 (a.m=heavy)" in err and "m takes numbers" in err
    assert len(err.splitlines()) == 1


def test_a_metric_the_scenario_does_not_record_is_a_usage_error(tmp_path, test_fmus, capsys):
    path = write(tmp_path, {"scenario": str(DATA / "two_mass.yaml"), "metrics": ["peak_force"]})
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "metric peak_force needs coupling.r" in capsys.readouterr().err
