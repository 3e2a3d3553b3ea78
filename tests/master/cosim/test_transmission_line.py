"""The coupling as a transmission line (coupling.line_delay, docs/coupling_and_process.md) between
two point masses that damp their whole velocity with the line's port damping, as the human and the
exoskeleton do with port_wave, under a Jacobi exchange: the line holds and returns energy without
loss, and the energy of the bodies and the line together drifts only as much as the exchange errs,
which the master's power residual measures."""

from __future__ import annotations

import numpy as np
import pytest

import master
from master.cosim import scenario, simulation
from master.fmu import build
from tests.master.conftest import two_mass


def line_pair(step: float, damping: float) -> dict:
    """A hand (1.5 kg) and a handle (3 kg) moving apart on the line's spring (k_t per axis 500, 800,
    300 N/m, damper d_t), T = 2 h."""
    mass = two_mass()["fmus"]["a"]
    bond = {"force": "coupling.F_{}c", "velocity": "{}.twist", "applied": "{}.applied",
            "exerted": "coupling.F_{}c_exerted"}
    return {
        "fmus": {"hand": mass, "coupling": str(build.ensure_built(["coupling"])["coupling"]),
                 "handle": mass},
        "parameters": {
            "hand": {"m": 1.5, "x0": [0.01, -0.02, 0.005], "v0": [0.05, 0.0, -0.02]},
            "handle": {"m": 3.0, "v0": [0.0, 0.03, 0.0]},
            "coupling": {"k_t": [500.0, 800.0, 300.0], "d_t": [damping] * 3, "k_r": [0.0] * 3,
                         "d_r": [0.0] * 3, "line_delay": 2 * step}},
        "connections": ["hand.pose -> coupling.hand_pose", "hand.twist -> coupling.hand_twist",
                        "handle.pose -> coupling.handle_pose",
                        "handle.twist -> coupling.handle_twist",
                        "coupling.F_Hc -> hand.wrench", "coupling.F_Ec -> handle.wrench",
                        "coupling.port_damping -> hand.port_damping",
                        "coupling.port_damping -> handle.port_damping"],
        "power_bonds": [{k: v.format(*(("H", "hand") if "coupling" in v else ("hand",)))
                         for k, v in bond.items()},
                        {k: v.format(*(("E", "handle") if "coupling" in v else ("handle",)))
                         for k, v in bond.items()}],
        "stop": 1.0, "step": step, "algorithm": {"name": "jacobi"},
        "record": {"variables": ["hand.energy", "handle.energy", "coupling.line_energy",
                                 "coupling.energy", "coupling.power", "coupling.power_damping"]},
    }


def run(write_scenario, step: float, damping: float = 0.0):
    result = simulation.run(master.bind(scenario.load(write_scenario(line_pair(step, damping)))))
    assert result.completed, result.message
    return result


@pytest.mark.parametrize("damping", [0.0, 5.0])
def test_the_line_returns_the_energy_it_holds_step_by_step(write_scenario, damping):
    """Over every step, what the line delivers to both bodies (power, at the twists of the step's
    end) is what its waves in transit lost, less what its damper dissipated: exactly, as a lossless
    line. The step is exact in binary, so every step t_{k+1} - t_k is the same h, as the line's
    energy assumes."""
    h = 2.0 ** -10
    frame = run(write_scenario, h, damping).frame
    held = frame["coupling.line_energy"].to_numpy()[1:]  # from the first step on (waves moving)
    delivered = frame["coupling.power"].to_numpy()[2:] * h
    dissipated = frame["coupling.power_damping"].to_numpy()[2:] * h
    np.testing.assert_allclose(delivered, -np.diff(held) - dissipated, rtol=0, atol=1e-15)
    assert np.abs(delivered).max() > 1e-4  # J per step: the bodies do exchange energy


def test_a_line_loaded_at_rest_holds_the_spring_energy(write_scenario):
    """T = 2 h, both bodies at rest, the spring stretched: each wave F, two in transit per side,
    h / (4 Z) 4 F^2 with Z = k T = 2 k h is F^2 / (2 k), the spring's k x^2 / 2."""
    data = line_pair(1e-3, 0.0)
    data["parameters"]["hand"]["v0"] = data["parameters"]["handle"]["v0"] = [0.0] * 3
    data["stop"] = 1e-3
    frame = simulation.run(master.bind(scenario.load(write_scenario(data)))).frame
    k, x = np.array([500.0, 800.0, 300.0]), np.array([0.01, -0.02, 0.005])
    assert frame["coupling.line_energy"].iloc[0] == pytest.approx(0.5 * k @ x**2, rel=1e-12)


def test_the_energy_of_bodies_and_line_drifts_with_the_step_and_the_residual_measures_it(
        write_scenario):
    """The kinetic energy of both bodies plus the line's: conserved but for the exchange's error,
    which halves with the step (a first-order coupling); the master's energy residual, from the
    wrenches the line exerted and the bodies applied, is of that size and halves too."""
    drift, residual = {}, {}
    for h in (1e-3, 5e-4):
        result = run(write_scenario, h)
        f = result.frame
        total = (f["hand.energy"] + f["handle.energy"] + f["coupling.line_energy"]).to_numpy()
        drift[h] = total[-1] - total[0]
        residual[h] = result.statistics["energy_residual"]
        assert abs(drift[h]) < 0.35 * total[0]
        assert 0.3 * abs(drift[h]) < abs(residual[h]) < 3 * abs(drift[h])
    assert drift[5e-4] / drift[1e-3] == pytest.approx(0.5, abs=0.1)
    assert residual[5e-4] / residual[1e-3] == pytest.approx(0.5, abs=0.1)


def test_a_bond_exerted_wrench_is_an_output_of_the_coupling_as_wide_as_the_force(write_scenario):
    data = line_pair(1e-3, 0.0)
    data["power_bonds"][0]["exerted"] = "hand.applied"
    with pytest.raises(scenario.ScenarioError, match=r"power_bonds\[0\]: hand.applied must be an "
                                                     r"output of coupling with 6 elements"):
        master.bind(scenario.load(write_scenario(data)))
