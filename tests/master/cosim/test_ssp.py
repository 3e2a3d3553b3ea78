"""SSP export checked against an independent master: libcosim (Open Simulation Platform).

The exported system, run by libcosim's fixed-step algorithm, must give the same values as this
master's ``jacobi`` algorithm at every communication point, to 1e-9 relative to each signal's scale.
"""

from __future__ import annotations

import zipfile

import numpy as np
import pytest

import master
from master.fmu import build
from master.cosim import scenario, simulation, ssp
from tests.master.conftest import two_mass

libcosim = pytest.importorskip("libcosimpy.CosimExecution")
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: E402

log_output_level(CosimLogLevel.ERROR)
RELATIVE = 1e-9


def run_libcosim(ssp_path, columns: list[str], steps: int) -> np.ndarray:
    """Values of ``fmu.element`` columns after each of ``steps`` communication steps."""
    execution = libcosim.CosimExecution.from_ssp_file(str(ssp_path))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    index = {info.name.decode(): info.index for info in execution.slave_infos()}
    references = {name: {v.name.decode(): v.reference for v in execution.slave_variables(i)}
                  for name, i in index.items()}
    targets = [(index[c.split(".", 1)[0]], references[c.split(".", 1)[0]][c.split(".", 1)[1]])
               for c in columns]
    rows = []
    for _ in range(steps):
        assert execution.step(1)
        rows.append([observer.last_real_values(i, [ref])[0] for i, ref in targets])
    return np.array(rows)


def assert_same_as_libcosim(system, ssp_path) -> None:
    """Every recorded output of both masters at every communication point.

    libcosim observes an output right after its FMU's step, before the exchange; this master
    records after the exchange. For an output that feeds through (the coupling's wrench) that is
    the value one step later: libcosim's value at t_k+1 is the FMU's output for the inputs of t_k,
    which this master recorded at t_k.
    """
    ours = simulation.run(system)
    assert ours.completed, ours.message
    columns = [c for c in ours.frame.columns if not c.startswith(("time", "master."))]
    theirs = run_libcosim(ssp_path, columns, len(ours.frame) - 1)
    mine = ours.frame[columns].to_numpy()[1:]
    feeds = np.array([_variable(system, c).feedthrough for c in columns])
    assert feeds.any() and not feeds.all()
    mine_as_observed = np.where(feeds, np.vstack([mine[:1] * np.nan, mine[:-1]]), mine)
    scale = np.maximum(np.abs(mine).max(axis=0), 1e-300)
    worst = np.nanmax(np.abs(theirs - mine_as_observed) / scale)
    assert worst <= RELATIVE, f"largest difference {worst:.3g} of a signal's scale"
    assert np.abs(mine).max() > 0  # the comparison is not of zeros


def _variable(system, column: str):
    fmu, element = column.split(".", 1)
    return system.interfaces[fmu].variables[element.split("[", 1)[0]]


def test_two_mass_system_runs_the_same_in_libcosim(write_scenario, tmp_path):
    data = two_mass(stop=0.3, algorithm={"name": "jacobi"})
    data["parameters"]["b"]["mode"] = "free"
    system = master.bind(scenario.load(write_scenario(data)))
    path = ssp.export(system, tmp_path / "two_mass.ssp")
    with zipfile.ZipFile(path) as archive:  # one FMU file for the two instances of mass
        assert sorted(archive.namelist()) == ["SystemStructure.ssd", "resources/mass.fmu",
                                              "resources/spring.fmu"]
    assert_same_as_libcosim(system, path)


def coupling_system(tmp_path) -> dict:
    """The real coupling and process FMUs between two point masses standing in for human and
    exoskeleton; the handle starts at the hand by an initial copy, the process pushes on it."""
    built = build.ensure_built(["coupling", "process"])
    mass = two_mass()["fmus"]["a"]
    return {
        "fmus": {"hand": mass, "coupling": str(built["coupling"]), "handle": mass,
                 "process": str(built["process"])},
        "parameters": {
            "hand": {"m": 1.5, "x0": [0.3, -0.2, 0.1], "v0": [0.05, 0.0, -0.02]},
            "handle": {"m": 3.0},
            "coupling": {"k_t": [500.0, 800.0, 300.0], "d_t": [5.0, 5.0, 5.0]},
            "process": {"t_contact": [0.0123, 0.0623, 0, 0, 0, 0, 0, 0],
                        "t_depth": [0.0377, 0.0877, 0, 0, 0, 0, 0, 0], "force": [1.0, -2.0, -10.0]},
        },
        "connections": ["hand.pose -> coupling.hand_pose", "hand.twist -> coupling.hand_twist",
                        "handle.pose -> coupling.handle_pose",
                        "handle.twist -> coupling.handle_twist",
                        "coupling.F_Hc -> hand.wrench", "coupling.F_Ec -> handle.wrench",
                        "process.F_Ee -> handle.wrench_ext"],
        "power_bonds": [{"force": "coupling.F_Hc", "velocity": "hand.twist"},
                        {"force": "coupling.F_Ec", "velocity": "handle.twist"}],
        "initialization": [{"from": "hand.x", "to": "handle.x0"}],
        "stop": 0.1, "step": 1e-3, "algorithm": {"name": "jacobi"},
        "record": {"variables": ["hand", "handle", "coupling.F_Hc", "coupling.F_Ec", "coupling.r",
                                 "coupling.energy", "coupling.power", "process.F_Ee"]},
    }


def test_coupling_and_process_fmus_run_the_same_in_libcosim(write_scenario, tmp_path):
    system = master.bind(scenario.load(write_scenario(coupling_system(tmp_path))))
    path = ssp.export(system, tmp_path / "coupled.ssp")
    with zipfile.ZipFile(path) as archive:
        ssd = archive.read("SystemStructure.ssd").decode()
    assert 'name="x0[1]"' in ssd and 'value="0.3"' in ssd  # the initial copy, evaluated
    assert_same_as_libcosim(system, path)


STANDALONE = [*build.source_dirs(), "mass", "spring"]


@pytest.mark.parametrize("name", STANDALONE)
def test_each_fmu_loads_and_steps_alone_in_libcosim(name, test_fmus):
    path = test_fmus[name] if name in test_fmus else build.ensure_built([name])[name]
    execution = libcosim.CosimExecution.from_step_size(step_size=int(1e6))  # 1 ms, in ns
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(path), instance_name=name))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    assert execution.simulate_until(target_time=int(1e7))  # 10 ms
    assert execution.status().current_time == int(1e7)
    outputs = [v.reference for v in execution.slave_variables(index)
               if v.causality == 2 and v.type == 0]  # Real outputs
    values = observer.last_real_values(index, outputs)
    assert outputs and np.isfinite(values).all()
