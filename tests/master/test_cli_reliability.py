"""What a user can trust: every mistake is one line and exit 2 before anything is simulated or
written; a failed, interrupted or concurrent run never spoils a previous result; signals and
plausibility limits end a run with its rows kept."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from master import cli
from master.cosim import results
from tests.master.conftest import folder_held, mutate, two_mass

REPO = Path(__file__).resolve().parents[2]


def run(scenario: Path, out: Path, *options: str) -> int:
    return cli.main(["run", str(scenario), "--quiet", "--out", str(out), *options])


def one_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# ---- mistakes: one line, exit 2, nothing written -------------------------------------------------

@pytest.mark.parametrize("override, message", [
    ("stop=.inf", "stop: Input should be a finite number"),
    ("stop=1e400", "stop: Input should be a finite number"),
    ("start=-.inf", "start: Input should be a finite number"),
    ("step=.inf", "step: Input should be a finite number"),
    ("step=1e-300", "steps from start to stop: more than"),
    ("a.m=-1", "parameters.a.m: m = -1 is outside its declared range [1e-09, inf]"),
    ("spring.k=-5", "parameters.spring.k: k = -5 is outside its declared range [0, inf]"),
    ("output=../x.csv", "output: ../x.csv: a result file is named relative to the output folder"),
    ("output=/tmp/x.csv", "output: /tmp/x.csv: a result file is named relative"),
    ("step=true", "step: Input should be a valid number"),      # no bool taken for 1
    ('step="1e-3"', "step: Input should be a valid number"),    # nor text for a number
    ('stop="0.2"', "stop: Input should be a valid number"),
    ("step=1", "step (1.0) is longer than the run from start to stop (0.02 s)"),
    ("description=" + "[" * 1000 + "]" * 1000, "value is not valid YAML"),
])
def test_a_mistake_is_one_line_and_exit_2_with_nothing_written(write_scenario, tmp_path, capsys,
                                                               override, message):
    out = tmp_path / "out"
    assert run(write_scenario(two_mass(stop=0.02)), out, "--set", override) == 2
    assert message in one_line(capsys.readouterr().err)
    assert not list(out.glob("*.csv")) and not (tmp_path / "x.csv").exists()


@pytest.mark.parametrize("text, message", [
    (b"stop: 1\nstop: 2\n", "line 2: not valid YAML (duplicate key 'stop')"),
    (b"extends: 5\n", "extends: the path of one scenario file, got 5"),
    (b"extends: [a.yaml]\n", "extends: the path of one scenario file, got ['a.yaml']"),
    (b"description: caf\xe9\n", "not a UTF-8 text file"),
])
def test_a_broken_scenario_file_is_one_line(tmp_path, capsys, text, message):
    path = tmp_path / "s.yaml"
    path.write_bytes(text)
    assert run(path, tmp_path / "out") == 2
    assert message in one_line(capsys.readouterr().err)


BOMB = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 9)}]\n" for i in range(8))


@pytest.mark.parametrize("name, text, message", [
    ("bomb", BOMB + "description: *i\n", "not valid YAML (its aliases expand to more than"),
    ("lists", "x: " + "[" * 1000 + "]" * 1000 + "\n", "not valid YAML (nested deeper than 50"),
    ("maps", "x: " + "{a: " * 3000 + "1" + "}" * 3000 + "\n", "nested deeper than 50 levels"),
    ("recursive", "x: &a [1, *a]\n", "not valid YAML (an alias refers to a node that contains it)"),
    ("numbers", "x: [" + ", ".join(["1.5"] * 500_000) + "]\n", "MB, more than the 2 MB"),
])
def test_a_file_beyond_the_yaml_bounds_is_one_line(tmp_path, capsys, name, text, message):
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    began = time.monotonic()
    assert run(path, tmp_path / "out") == 2
    assert message in one_line(capsys.readouterr().err)
    assert time.monotonic() - began < 30   # refused, not parsed for minutes


def test_long_extends_chains_link_loops_and_long_names_are_one_line(tmp_path, capsys):
    for i in range(1200):
        (tmp_path / f"c{i}.yaml").write_text(f"extends: c{i + 1}.yaml\n")
    assert run(tmp_path / "c0.yaml", tmp_path / "out") == 2
    assert "an extends chain of more than 32 files" in one_line(capsys.readouterr().err)
    (tmp_path / "loop.yaml").symlink_to(tmp_path / "loop2.yaml")
    (tmp_path / "loop2.yaml").symlink_to(tmp_path / "loop.yaml")
    assert run(tmp_path / "loop.yaml", tmp_path / "out") == 2
    assert "a loop of symbolic links" in one_line(capsys.readouterr().err)
    (tmp_path / "long.yaml").write_text(f"extends: {REPO / 'tests/master/data/two_mass.yaml'}\n"
                                        f"fmus: {{b: {'/x' * 2500}.fmu}}\n")
    assert run(tmp_path / "long.yaml", tmp_path / "out") == 2
    assert "fmus.b: cannot read the FMU (File name too long)" in one_line(capsys.readouterr().err)


def test_a_table_cell_that_is_not_a_number_is_named(write_scenario, tmp_path, capsys):
    (tmp_path / "f.csv").write_text("time,F[1],F[2],F[3]\n0,0,0,0\n1,1,oops,1\n")
    data = two_mass(stop=0.02, tables={"push": {"file": "f.csv", "connect": {"F": "b.F"}}})
    data["connections"] = [c for c in data["connections"] if not c.endswith("b.F")]
    data["power_bonds"] = data["power_bonds"][:1]
    assert run(write_scenario(data), tmp_path / "out") == 2
    message = one_line(capsys.readouterr().err)
    assert "f.csv row 3 column F[2]: not a number" in message and "oops" not in message


def test_a_table_error_quotes_nothing_of_the_file(write_scenario, tmp_path, capsys):
    (tmp_path / "f.csv").write_text("time,F[1]\n0,0\n1,1\nsecret:x:0:0:root:/root\n")
    data = two_mass(stop=0.02, tables={"push": {"file": "f.csv", "connect": {"F": "b.F"}}})
    data["connections"] = [c for c in data["connections"] if not c.endswith("b.F")]
    data["power_bonds"] = data["power_bonds"][:1]
    assert run(write_scenario(data), tmp_path / "out") == 2
    message = one_line(capsys.readouterr().err)
    assert "f.csv cannot be read (ArrowInvalid: row 4: expected 2 columns, got 1)" in message
    assert "secret" not in message and ":/root" not in message


def test_a_run_that_fails_before_its_first_step_keeps_the_previous_result(write_scenario, tmp_path,
                                                                          capsys):
    path = write_scenario(two_mass(stop=0.05))
    assert run(path, tmp_path) == 0
    good = results.load(tmp_path / "scenario.csv")
    assert run(path, tmp_path, "--set", "a.fail_time=0") == 1
    assert "nothing written (a previous result" in capsys.readouterr().err
    kept = results.load(tmp_path / "scenario.csv")
    assert kept.status == "completed" and len(kept.frame) == len(good.frame) == 51


def test_a_run_that_fails_before_its_first_step_without_a_previous_result_says_so(
        write_scenario, tmp_path, capsys):
    path = write_scenario(two_mass(stop=0.05))
    assert run(path, tmp_path, "--set", "a.fail_time=0") == 1
    message = one_line(capsys.readouterr().err)
    assert message.endswith("nothing written") and "previous result" not in message
    assert not (tmp_path / "scenario.csv").exists()


# ---- property-based: any mutation of a valid scenario ends in 0, 1 or 2, never a traceback ----

VALUES = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                   st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                   st.lists(st.floats(-1e3, 1e3), max_size=4), st.just({}), st.just([]))
PLACES = st.sampled_from([
    ("stop",), ("step",), ("start",), ("fmus", "a"), ("fmus",), ("parameters", "a", "m"),
    ("parameters", "a", "x0"), ("parameters", "spring", "k"), ("parameters", "b"),
    ("connections",), ("power_bonds",), ("algorithm", "name"), ("algorithm", "order"),
    ("algorithm", "max_iterations"), ("record", "interval"), ("record", "variables"), ("output",),
    ("extends",), ("limits",), ("limits", "energy_residual"), ("tables",), ("initialization",),
])


def short(data: dict) -> bool:
    """Whether a scenario, if valid, takes few steps."""
    numbers = [data.get(k, 0.0) for k in ("start", "stop", "step")]
    if not all(isinstance(n, (int, float)) and not isinstance(n, bool) for n in numbers):
        return True
    start, stop, step = numbers
    return not (step > 0 and stop - start > 1000 * step)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(PLACES, VALUES), min_size=1, max_size=3))
def test_mutated_scenarios_end_in_0_1_or_2_without_a_traceback(write_scenario, capsys, mutations):
    data = two_mass(stop=0.01)
    for place, value in mutations:
        mutate(data, place, value)
    if not short(data):
        return  # a valid run of many steps: nothing to learn here but patience
    with tempfile.TemporaryDirectory() as out:
        try:
            path = write_scenario(data)
        except (yaml.YAMLError, ValueError):
            return  # not representable as YAML
        code = run(path, Path(out))
    err = capsys.readouterr().err
    assert code in (0, 1, 2), err
    assert "Traceback" not in err
    if code == 2:
        one_line(err)


def test_a_file_name_with_a_line_break_is_named_in_one_line(write_scenario, tmp_path, capsys):
    """A value carrying control characters (here a carriage return in ``extends:``) is named with
    them escaped, so the message stays one line."""
    data = two_mass(stop=0.01)
    data["extends"] = "\r0"
    path = write_scenario(data)
    assert run(path, tmp_path / "out") == 2
    assert one_line(capsys.readouterr().err).endswith(f"extends: file not found: {path.parent}/\\r0")


# ---- one run per output folder -------------------------------------------------------------------

def test_a_second_run_into_a_locked_folder_exits_2_naming_the_holder(write_scenario, tmp_path,
                                                                    capsys):
    with folder_held(tmp_path) as pid:
        assert run(write_scenario(two_mass(stop=0.02)), tmp_path) == 2
        assert f"another exocosim command (PID {pid}) is writing into this folder" in \
            one_line(capsys.readouterr().err)
        assert not (tmp_path / "scenario.csv").exists()


# ---- signals and temporary folders ---------------------------------------------------------------

def start_run(scenario: Path, out: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "master.cli", "run", str(scenario), "--quiet",
                             "--out", str(out)], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def extraction_folders(pid: int) -> list[Path]:
    folders = []
    for folder in Path(tempfile.gettempdir()).glob("exocosim-*"):
        try:
            if int((folder / "exocosim.pid").read_text()) == pid:
                folders.append(folder)
        except (OSError, ValueError):
            continue
    return folders


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
@pytest.mark.parametrize("algorithm", ["jacobi", "iterative"])  # the C and the Python executor
def test_sigterm_and_sigint_keep_the_rows_so_far(write_scenario, tmp_path, signum, algorithm):
    path = write_scenario(two_mass(stop=10_000.0, algorithm={"name": algorithm}))
    child = start_run(path, tmp_path)
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".scenario.csv.partial")) and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    child.send_signal(signum)
    out, err = child.communicate(timeout=60)
    assert child.returncode == 1, err
    assert "interrupted by the user (results up to t =" in one_line(err)
    kept = results.load(tmp_path / "scenario.csv")
    assert kept.status == "interrupted" and len(kept.frame) > 1
    assert not extraction_folders(child.pid)


@pytest.mark.parametrize("delay", [0.3, 0.8, 1.5])
def test_a_signal_during_start_up_is_one_line_without_a_traceback(write_scenario, tmp_path, delay):
    child = start_run(write_scenario(two_mass(stop=10_000.0)), tmp_path)
    time.sleep(delay)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60)
    # 130, or ended by the SIGINT itself (-2 here), which a shell reports as 130 too
    assert child.returncode in (1, 130, -signal.SIGINT), err
    one_line(err)
    assert not extraction_folders(child.pid)


def test_folders_of_killed_runs_are_removed_at_the_next_start(write_scenario, tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = Path(tempfile.mkdtemp(prefix="exocosim-a-"))
    (stale / "exocosim.pid").write_text(f"{dead.pid}\n")
    (stale / "library.so").write_bytes(b"x" * 1000)
    assert run(write_scenario(two_mass(stop=0.01)), tmp_path) == 0
    assert not stale.exists()


# ---- plausibility limits -------------------------------------------------------------------------

@pytest.mark.parametrize("native", [True, False])  # the C and the Python executor
def test_a_run_leaving_its_plausible_band_stops_naming_variable_and_time(write_scenario, tmp_path,
                                                                       capsys, native):
    # The Jacobi coupling's energy residual grows to 0.11 J in this second.
    data = two_mass(stop=1.0, algorithm={"name": "jacobi", "native": native},
                    limits={"energy_residual": 0.05})
    assert run(write_scenario(data), tmp_path) == 1
    line = one_line(capsys.readouterr().err)
    assert re.search(r"master.energy_residual = -?0.05\d* at t = 0.\d+ s is outside the plausible "
                     r"band \|energy residual\| <= 0.05", line), line
    kept = results.load(tmp_path / "scenario.csv")
    assert kept.status == "failed" and 1 < len(kept.frame) < 1001


def test_a_band_with_action_warn_completes_and_warns_once(write_scenario, tmp_path, capsys):
    data = two_mass(stop=1.0, limits={"variables": {"spring.F_a": 1.0}, "action": "warn"})
    assert run(write_scenario(data), tmp_path) == 0
    err = capsys.readouterr().err
    assert err.count("spring.F_a[1] = -10 at t = 0 s is outside the plausible band") == 1, err
    assert results.load(tmp_path / "scenario.csv").metadata["warnings"]


# ---- a full disk ---------------------------------------------------------------------------------

ADAPTIVE = "algorithm={name: jacobi, adaptive: {min_step: 1.0e-4, max_step: 1.0, tolerance: 1.0e-9}}"


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_disk_filling_up_while_streaming_ends_in_one_line(write_scenario, small_disk, capsys,
                                                             suffix):
    path = write_scenario(two_mass(stop=0.05))
    assert run(path, small_disk, "--no-figures", "--set", f"output=run{suffix}") == 0
    before = {p.name: p.read_bytes() for p in small_disk.iterdir()}
    capsys.readouterr()
    # Adaptive steps pass the free-space check (its fewest rows fit) and then fill the disk.
    assert run(path, small_disk, "--no-figures", "--set", f"output=run{suffix}", "--set",
               "stop=100", "--set", ADAPTIVE) == 1
    assert "cannot write the result (No space left on device); its partial file was removed" in \
        one_line(capsys.readouterr().err)
    assert {p.name: p.read_bytes() for p in small_disk.iterdir()} == before


def test_a_full_disk_while_streaming_keeps_the_previous_result(write_scenario, tmp_path, capsys,
                                                               monkeypatch):
    import pyarrow.csv

    path = write_scenario(two_mass(stop=0.05))
    assert run(path, tmp_path, "--no-figures") == 0
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()}
    capsys.readouterr()
    writes = {"left": 1}
    real = pyarrow.csv.write_csv

    def filling(*args, **kwargs):
        writes["left"] -= 1
        if writes["left"] < 0:
            raise OSError(28, "No space left on device")
        return real(*args, **kwargs)

    monkeypatch.setattr(pyarrow.csv, "write_csv", filling)
    monkeypatch.setattr(results, "expected_bytes", lambda *a: 0)
    assert run(path, tmp_path, "--no-figures", "--set", "stop=60") == 1
    assert "cannot write the result (No space left on device)" in one_line(capsys.readouterr().err)
    after = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()}
    assert after == before


def test_the_free_space_check_counts_the_fewest_rows_of_an_adaptive_run(write_scenario, tmp_path,
                                                                        capsys, monkeypatch):
    import shutil
    from collections import namedtuple

    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda folder: usage(10**7, 9 * 10**6, 10**6))
    assert run(write_scenario(two_mass(stop=10_000.0)), tmp_path, "--no-figures", "--set",
               ADAPTIVE) == 2
    assert "1.0 MB free, the result needs about" in one_line(capsys.readouterr().err)
    assert not list(tmp_path.glob("*.csv"))
