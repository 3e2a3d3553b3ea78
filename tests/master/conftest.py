"""Fixtures of the master's tests: the two-mass test FMUs and scenario files written on the fly."""

from __future__ import annotations

import copy
import zipfile
from pathlib import Path

import pytest
import yaml

from master.fmu import build

TEST_SOURCES = Path(__file__).resolve().parents[1] / "fmu_sources"
DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="session")
def test_fmus() -> dict[str, Path]:
    """The test FMUs (mass, spring), built into build/fmus if missing or stale."""
    return build.ensure_built(root=TEST_SOURCES, out_dir=build.REPO / "build" / "fmus")


def two_mass(**changes) -> dict:
    """The two-mass scenario of data/two_mass.yaml as a dict, with top-level keys replaced."""
    data = yaml.safe_load((DATA / "two_mass.yaml").read_text())
    for name in data["fmus"]:
        data["fmus"][name] = str(TEST_SOURCES / Path(data["fmus"][name]).name)
    data = copy.deepcopy(data)
    data.update(changes)
    return data


@pytest.fixture
def write_scenario(tmp_path, test_fmus):
    """Factory: ``write_scenario(data, name)`` writes a scenario dict as YAML and returns its path."""
    def write(data: dict, name: str = "scenario.yaml") -> Path:
        path = tmp_path / name
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        return path

    return write


def rewrite(source: Path, target: Path, edit) -> None:
    """Copy an FMU archive, passing each member's bytes through ``edit(name, data)``."""
    with zipfile.ZipFile(source) as z_in, zipfile.ZipFile(target, "w") as z_out:
        for item in z_in.infolist():
            z_out.writestr(item, edit(item.filename, z_in.read(item.filename)))
