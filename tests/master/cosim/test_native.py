"""master.cosim.native: the C run loop gives the Python loop's numbers, errors and statistics.

Both loops make the same FMI calls with the same values in the same order and compute the rest with
the same operations of native.c (the ports' gets and sets, the joint step, the bonds' power, the
statistics, the time grid, a row's master columns and recorded values, the tables), so every
recorded value and every statistic must agree to the last bit; a loop that skipped an exchange, stepped in another order, interpolated a table
differently or recorded at other times would not.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import master
import master.kernels.compiled as compiled
from master.cosim import native, recording, scenario, simulation
from master.errors import RunFailure
from tests.master.conftest import two_mass

ROOT = Path(__file__).resolve().parents[3]
DRILLING = ROOT / "scenarios" / "drilling.yaml"
# From u = 0 rather than at rest, so that the arm moves in these 0.3 s.
DRILLING_SHORT = ["stop=0.3", "record.interval=0.01", "record.variables=[human.q_H, "
                  "human.hand_pose, exoskeleton.q_E, coupling.F_Hc, process.F_Ee]",
                  f"human.u_0={[0] * 42}"]
SAME_STATISTICS = ("steps", "rollbacks", "iterations_total", "iterations_max", "simulated_time",
                   "step_min", "step_max", "energy_residual", "energy_residual_abs",
                   "power_residual_max")


def both_loops(path: Path, overrides: list[str], algorithm: str = "gauss_seidel") -> tuple:
    overrides = [f"algorithm.name={algorithm}", *overrides]
    runs = []
    for in_c in ("true", "false"):
        system = master.bind(scenario.load(path, [*overrides, f"algorithm.native={in_c}"]))
        runs.append(simulation.run(system))
    assert [r.statistics["executor"] for r in runs] == ["native", "python"]
    return tuple(runs)


def assert_same(native, python) -> None:
    assert native.status == python.status
    assert native.message == python.message
    assert list(native.frame.columns) == list(python.frame.columns)
    assert len(native.frame) == len(python.frame) > 0
    np.testing.assert_array_equal(native.frame.to_numpy(), python.frame.to_numpy())
    for key in SAME_STATISTICS:
        assert native.statistics[key] == python.statistics[key], key


def test_the_paper_scenario_runs_the_same_in_c_and_in_python():
    native, python = both_loops(DRILLING, DRILLING_SHORT)
    assert native.completed, native.message
    assert_same(native, python)
    # The run moves: the hand travels, the coupling carries force.
    assert np.ptp(native.vector("human.hand_pose")[:, :3], axis=0).max() > 1e-4
    assert np.abs(native.vector("coupling.F_Hc")).max() > 0.1


def test_the_joint_step_runs_the_same_in_c_and_in_python():
    native, python = both_loops(DRILLING, DRILLING_SHORT, "monolithic")
    assert native.completed, native.message
    assert_same(native, python)
    assert np.abs(native.vector("coupling.F_Hc")).max() > 0.1


def test_booleans_are_recorded_as_the_python_executor_records_them():
    # the process drills from 0.1 to 0.2 s (its Boolean `drilling` switches on and off)
    windows = ["process.t_contact=[0.1, 6, 7, 8, 9, 10, 11, 12]",
               "process.t_depth=[0.2, 6.5, 7.5, 8.5, 9.5, 10.5, 11.5, 12.5]",
               "record.variables=[human.q_H, process.drilling, coupling.near_singularity, coupling]"]
    native, python = both_loops(DRILLING, ["stop=0.3", *windows])
    assert native.completed, native.message
    assert_same(native, python)
    assert sorted(np.unique(native.frame["process.drilling"])) == [0.0, 1.0]


@pytest.mark.parametrize("overrides", [
    ["record.interval=0.0015"],          # off the step: the first step at or after each point
    ["stop=0.2005"],                     # a last, shorter step
    ["b.fail_time=0.3"],                 # an FMU fails mid-run: the same message, rows so far
])
@pytest.mark.parametrize("algorithm", ["gauss_seidel", "jacobi"])
def test_two_masses_run_the_same_in_c_and_in_python(write_scenario, overrides, algorithm):
    native, python = both_loops(write_scenario(two_mass(stop=0.5)), overrides, algorithm)
    assert_same(native, python)


def test_a_failure_names_the_fmu_and_the_time(write_scenario):
    native, _ = both_loops(write_scenario(two_mass()), ["b.fail_time=0.3"])
    assert native.status == "failed"
    assert "b: fmi2DoStep(t=0.3" in native.message and "failing on purpose" in native.message


def test_divergence_is_caught_with_the_python_executor_message(write_scenario):
    """Gauss-Seidel on a spring so stiff that it oscillates explosively at this step."""
    native, python = both_loops(write_scenario(two_mass(step=0.01, stop=5.0)), ["spring.k=1e9"])
    assert native.status == "failed" and "diverged" in native.message
    assert_same(native, python)


def test_rows_beyond_one_chunk_are_kept(write_scenario, monkeypatch):
    monkeypatch.setattr(recording, "CHUNK_VALUES", 1)  # chunks of 1024 rows
    native, python = both_loops(write_scenario(two_mass(stop=3.0)), [])
    assert len(native.frame) == 3001
    assert_same(native, python)


def test_rows_streamed_in_chunks_are_the_rows_kept_in_memory(write_scenario, monkeypatch,
                                                              tmp_path):
    monkeypatch.setattr(recording, "CHUNK_VALUES", 1)
    system = master.bind(scenario.load(write_scenario(two_mass(stop=3.0))))
    kept = simulation.run(system)
    streamed = simulation.run(system, output=tmp_path / "run.csv")
    assert streamed._frame is None and streamed.path == tmp_path / "run.csv"
    np.testing.assert_array_equal(streamed.frame.to_numpy(), kept.frame.to_numpy())


def test_the_python_executor_runs_what_the_c_executor_does_not(write_scenario):
    def applies(overrides: list[str]) -> bool:
        data = two_mass(algorithm={"name": "gauss_seidel"})
        return native.applies(master.bind(scenario.load(write_scenario(data), overrides)))

    assert applies([])
    assert applies(["algorithm.name=jacobi"])
    assert not applies(["algorithm.native=false"])
    assert not applies(["algorithm.name=iterative"])
    assert not applies(["algorithm.adaptive={min_step: 1e-4, max_step: 1e-2}"])


def test_without_a_c_compiler_a_run_fails_in_one_line(write_scenario, monkeypatch):
    # both executors run on native.c's operations: no run goes on without them
    monkeypatch.setattr(compiled, "_library", None)
    monkeypatch.setattr(compiled, "_compile_failed", None)
    monkeypatch.setattr(compiled, "CFLAGS", [*compiled.CFLAGS, "-DVERSION_NOT_BUILT_YET"])
    monkeypatch.setenv("CC", "no-such-compiler")
    system = master.bind(scenario.load(write_scenario(two_mass(algorithm={"native": False}))))
    with pytest.raises(RunFailure, match=r"native\.c\) could not be compiled, a C compiler is "
                                         r"needed.*no-such-compiler") as failure:
        simulation.run(system)
    assert failure.value.exit_code == 1 and "\n" not in str(failure.value)
