"""The girdle's constraint loads (master/paper/girdle_load.py) and the loaded girdle posture the
demonstration's IK aims for."""

from __future__ import annotations

import numpy as np
import pytest

from master.paper import girdle_load, static_optimization
from master.paper.demonstration import DEFAULT_MODEL
from master.paper.human_plant import HumanPlant
from master.paper.inverse_kinematics import HandIk

pytestmark = pytest.mark.skipif(not DEFAULT_MODEL.is_file(), reason="human model not built yet")

AT_REST = np.zeros(12)


@pytest.fixture(scope="module")
def plant() -> HumanPlant:
    return HumanPlant()


@pytest.fixture(scope="module")
def ik() -> HandIk:
    return HandIk(DEFAULT_MODEL)


def spring_forces(plant: HumanPlant, q: np.ndarray) -> np.ndarray:
    """The thorax's normal force on TS and AI and the conoid tension that the plant's springs make at q."""
    plant.at(q, AT_REST, AT_REST, np.zeros(6))
    G = plant.constraint_directions()
    # The springs' generalized force is G times their forces (a contact force along the normal):
    # recover the forces from it by least squares over the girdle's joints.
    forces, *_ = np.linalg.lstsq(G[:6], plant.scapula_torque()[:6], rcond=None)
    return forces


def test_the_loads_and_the_muscles_balance_the_joint_torques(plant, ik):
    load = girdle_load.carried(plant, ik.q_home, AT_REST, AT_REST, np.zeros(6))
    state = plant.at(ik.q_home, AT_REST, AT_REST, np.zeros(6))
    made = (state.J_M.T @ state.capacity.force(load.u)
            + plant.constraint_directions() @ np.r_[load.contact, load.conoid])
    assert np.abs(made - (state.tau_required + plant.scapula_torque())).max() < 0.01  # N m
    assert (load.contact >= 0).all() and load.conoid >= 0
    assert 0 <= load.u.min() and load.u.max() <= 1


def test_the_ik_puts_the_girdle_where_the_springs_make_the_loads(plant, ik):
    position, orientation = ik.hand_pose(ik.q_home)
    load = girdle_load.carried(plant, ik.q_home, AT_REST, AT_REST, np.zeros(6))
    result = ik.solve(position, orientation, ik.q_home, girdle_load.target(plant, load))
    assert result.position_error < 1e-3  # m: the hand stays on its target
    wanted = np.maximum(np.r_[load.contact, load.conoid], girdle_load.LEAST_FORCE)
    # The depth neglects the ellipsoid's curvature (a correction of the order depth / radius, which
    # grows with the load).
    np.testing.assert_allclose(spring_forces(plant, result.q), wanted, rtol=0.08, atol=1.0)


def test_a_loaded_girdle_rests_at_low_effort_where_the_unloaded_one_saturates(plant, ik):
    """The static optimum with the springs as the posture makes them: in the unloaded posture (scapula
    just touching, ligament just taut) an element must be fully active to hold the arm at rest."""
    position, orientation = ik.hand_pose(ik.q_home)
    unloaded = ik.solve(position, orientation, ik.q_home).q
    q = unloaded
    for _ in range(3):  # as the demonstration does: the loads move the girdle, which moves them
        load = girdle_load.carried(plant, q, AT_REST, AT_REST, np.zeros(6))
        q = ik.solve(position, orientation, q, girdle_load.target(plant, load)).q
    u_unloaded = static_optimization.at_rest({}, unloaded).u[0]
    u_loaded = static_optimization.at_rest({}, q).u[0]
    assert u_unloaded.max() > 0.99
    assert u_loaded.max() < 0.5
    assert np.degrees(np.abs(q - unloaded).max()) < 3  # the girdle moves by a degree or two


def test_the_shipped_demonstration_makes_the_springs_carry_the_loads_it_was_made_for(capsys):
    """``python -m master.paper.girdle_load``: the springs' forces at the shipped demonstration's
    postures (docs/synergies.md) reach the largest loads its static optimum asked for
    (drilling_synergies.yaml's girdle_load_max) within 10 %."""
    import re

    import yaml

    import master.locations as locations

    girdle_load.main([])
    ranges = re.findall(r"(\d+(?:\.\d+)?)-(\d+(?:\.\d+)?)", capsys.readouterr().out)
    ts_max, _, ai_max, _, conoid_max = (float(high) for _, high in ranges)  # N, mm, N, mm, N
    fragment = yaml.safe_load((locations.scenarios() / "data" / "drilling_synergies.yaml").read_text())
    asked = next(v["girdle_load_max"] for v in fragment.values()
                 if isinstance(v, dict) and "girdle_load_max" in v)
    assert ts_max == pytest.approx(asked["contact_TS"], rel=0.1)
    assert ai_max == pytest.approx(asked["contact_AI"], rel=0.1)
    assert conoid_max == pytest.approx(asked["conoid"], rel=0.1)
