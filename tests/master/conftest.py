"""Fixtures of the master's tests: the two-mass test FMUs and scenario files written on the fly."""

from __future__ import annotations

import contextlib
import copy
import os
import subprocess
import sys
import zipfile
from collections.abc import Iterator
from pathlib import Path

import fmpy
import pytest
import yaml

import master
from master.cosim import scenario
from master import locations
from master.fmu import build

TEST_SOURCES = Path(__file__).resolve().parents[1] / "fmu_sources"
DATA = Path(__file__).resolve().parent / "data"
REPO = Path(__file__).resolve().parents[2]


@contextlib.contextmanager
def folder_held(folder: Path) -> Iterator[int]:
    """Another process holds the output folder's lock meanwhile, as a second exocosim command
    would; yields its PID."""
    child = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from master import output_folder\n"
         "with output_folder.FolderLock(sys.argv[1]):\n    print('locked', flush=True); "
         "time.sleep(60)", str(folder)], stdout=subprocess.PIPE, text=True, cwd=REPO)
    try:
        assert child.stdout.readline().strip() == "locked"
        yield child.pid
    finally:
        child.kill()
        child.wait()


@pytest.fixture(scope="session")
def test_fmus() -> dict[str, Path]:
    """The test FMUs (mass, spring), built into build/fmus if missing or stale."""
    return build.ensure_built(root=TEST_SOURCES, out_dir=locations.build() / "fmus")


def hand_written_fmu(folder: Path, name: str, platform: str) -> Path:
    """An FMU of tests/fmu_sources/NAME written by hand (modelDescription.xml and one C file, no
    model.yaml: built without the project's FMI layer, as another tool would), its binary under
    binaries/PLATFORM."""
    source = TEST_SOURCES / name
    library = folder / f"{name}.so"
    subprocess.run(["cc", "-std=c11", "-O2", "-fPIC", "-shared", "-I", str(locations.fmi_headers()),
                    str(source / f"{name}.c"), "-o", str(library)], check=True)
    fmu = folder / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w") as archive:
        archive.write(source / "modelDescription.xml", "modelDescription.xml")
        archive.write(library, f"binaries/{platform}/{name}.so")
    return fmu


@pytest.fixture(scope="session")
def stair_fmu(tmp_path_factory) -> Path:
    """The hand-written third-party-style FMI 2.0 FMU of tests/fmu_sources/stair."""
    return hand_written_fmu(tmp_path_factory.mktemp("stair"), "stair", "linux64")


@pytest.fixture(scope="session")
def ramp3_fmu(tmp_path_factory) -> Path:
    """The hand-written FMI 3.0 FMU of tests/fmu_sources/ramp3 (the stair FMU's ramp), its binary
    in FMI 3.0's platform folder."""
    return hand_written_fmu(tmp_path_factory.mktemp("ramp3"), "ramp3", fmpy.platform_tuple)


def ramp_pair(falling: Path, rising: Path | None = None, **changes) -> dict:
    """A scenario of two ramp FMUs (stair or ramp3; rising defaults to falling): a (falling from
    x0 + jump = 1.5 at slope 2) feeds b (rising from 0 at slope 1), so b.y = a.y + b.x =
    1.5 - 2 t + t."""
    data = {"fmus": {"a": str(falling), "b": str(rising or falling)},
            "parameters": {"a": {"mode": "down", "rate": 2.0, "x0": 1.0, "jump": 0.5},
                           "b": {"label": "rising ramp"}},
            "connections": ["a.y -> b.u"], "stop": 0.05, "step": 0.01,
            "algorithm": {"name": "gauss_seidel"}}
    data.update(changes)
    return data


def bind_file(write_scenario, data: dict, overrides=()):
    """Write a scenario dict and bind it (with ``--set`` overrides)."""
    return master.bind(scenario.load(write_scenario(data), list(overrides)))


def rewritten_description(source: Path, target: Path, old: str, new: str) -> Path:
    """A copy of an FMU whose modelDescription.xml has ``old`` replaced by ``new``."""
    def edit(name: str, data: bytes) -> bytes:
        if name != "modelDescription.xml":
            return data
        assert old.encode() in data
        return data.replace(old.encode(), new.encode())

    rewrite(source, target, edit)
    return target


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


def mutate(data: dict, place: tuple[str, ...], value) -> dict:
    """``data`` with the value at ``place`` (a path of keys) set, mappings made on the way."""
    target = data
    for key in place[:-1]:
        if not isinstance(target.get(key), dict):
            target[key] = {}
        target = target[key]
    target[place[-1]] = value
    return data


@pytest.fixture
def small_disk(tmp_path):
    """A 2 MB tmpfs (as root), else the test is skipped; unmounted after."""
    folder = tmp_path / "disk"
    folder.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs",
                                            str(folder)], capture_output=True).returncode:
        pytest.skip("mounting a tmpfs needs root")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=True)
