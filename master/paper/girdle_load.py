"""The load the shoulder girdle's two constraints carry, and the depth and stretch at which they carry it.

The plant makes the scapulothoracic contact and the conoid ligament stiff springs
(master/paper/human_plant.py, fmu_sources/human/scapula.c): what they carry follows from the posture
alone, a fraction of a millimetre of penetration or stretch making tens of newtons. A desired motion
whose scapula just touches the thorax and whose ligament is just at its rest length asks them to carry
almost nothing, and a controller as stiff as the paper's (K = 4 MN/m per element, eq. 8) holds the
girdle there to within micrometres: the muscles then carry what the thorax and the ligament would,
with elevator and depressor pairs at full activation in an arm at rest.

Here the constraints' forces are unknowns of the static optimum instead: the least effort
sum(u^2) that makes the motion's joint torques, with the thorax free to push on TS and AI and the
ligament free to pull (both non-negative)::

    minimise   sum_i u_i^2 + sum_k (LOAD_WEIGHT lambda_k / LOAD_SCALE)^2
    subject to J_M^T (u Psi + passive) + G lambda = tau_required + tau_scapula,   0 <= u <= 1

with G the generalized force of a unit normal force at TS and AI and of a unit conoid tension, and
tau_scapula the springs' own generalized force at the posture (master/paper/human_plant.py subtracts
it from the required torque). The depths and the stretch at which the springs make these forces
are what the demonstration's inverse kinematics then aims for (master/paper/inverse_kinematics.py,
``GirdleTarget``), so that the desired girdle posture is the loaded one.

    python -m master.paper.girdle_load [--demo scenarios/data/drilling_demo.csv]

prints what the springs carry at a demonstration's postures, and at which depths (docs/synergies.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from master.paper import box_least_squares
from master.paper.human_plant import HumanPlant
from master.paper.inverse_kinematics import GirdleTarget

LOAD_SCALE = 2000.0   # N: the largest force either constraint may carry (far above any at rest)
LOAD_WEIGHT = 1e-3    # keeps the problem strictly convex; the constraints' forces are all but free
RESERVE_TORQUE = 0.01  # N m: the cost scale of torque the muscles and constraints leave unmade
LEAST_FORCE = 0.5     # N: the smallest contact force aimed for (the smoothed contact never lets go)


@dataclass(frozen=True)
class GirdleLoad:
    """What the constraints carry at one sample."""

    contact: np.ndarray   # normal force of the thorax on TS and on AI [N]
    conoid: float         # tension of the conoid ligament [N]
    u: np.ndarray         # the muscles' activations with these loads


def carried(plant: HumanPlant, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
            wrench: np.ndarray, guess: np.ndarray | None = None) -> GirdleLoad:
    """The constraint forces of the static optimum at one sample.

    ======  ==========================================================================
    plant   the human's plant (its payload is part of the load)
    q, qd   joint angles [rad] and velocities [rad/s]
    qdd     joint accelerations [rad/s^2]
    wrench  force [N] and moment about H_c [N m] on the hand, world
    guess   the previous sample's solution (muscles, then scaled loads), to start from
    ======  ==========================================================================
    """
    state = plant.at(q, qd, qdd, wrench)
    G = plant.constraint_directions()
    tau = state.tau_required + plant.scapula_torque()
    active = state.J_M.T * state.capacity.psi
    target = tau - state.J_M.T @ state.capacity.passive
    muscles, loads = active.shape[1], G.shape[1]
    A = np.vstack([np.hstack([active, G * LOAD_SCALE]) / RESERVE_TORQUE,
                   np.hstack([np.eye(muscles), np.zeros((muscles, loads))]),
                   np.hstack([np.zeros((loads, muscles)), LOAD_WEIGHT * np.eye(loads)])])
    b = np.concatenate([target / RESERVE_TORQUE, np.zeros(muscles + loads)])
    x = box_least_squares.solve(A, b, guess)
    force = x[muscles:] * LOAD_SCALE
    return GirdleLoad(contact=force[:2], conoid=float(force[2]), u=x[:muscles])


def solution(load: GirdleLoad) -> np.ndarray:
    """The solver's variables of a load, to warm-start the next sample."""
    return np.concatenate([load.u, load.contact / LOAD_SCALE, [load.conoid / LOAD_SCALE]])


def target(plant: HumanPlant, load: GirdleLoad) -> GirdleTarget:
    """Where the inverse kinematics puts the constraints so that the plant's springs carry ``load``."""
    return GirdleTarget(depth=tuple(contact_depth(plant, load.contact)),
                        stretch=conoid_stretch(plant, load.conoid))


def contact_depth(plant: HumanPlant, force: np.ndarray) -> np.ndarray:
    """The depth d [m] at which the smoothed contact law k (d + sqrt(d^2 + e^2)) / 2 makes ``force``
    (the curvature of the ellipsoid, a correction of the order d / r, left out)."""
    smoothed = np.maximum(np.asarray(force, float), LEAST_FORCE) / plant.contact_stiffness
    return smoothed - plant.contact_smoothing ** 2 / (4 * smoothed)


def conoid_stretch(plant: HumanPlant, tension: float) -> float:
    """The stretch [m] beyond its rest length at which the conoid ligament pulls with ``tension``."""
    return max(0.0, tension) / plant.conoid_stiffness


def describe_demonstration(plant: HumanPlant, q: np.ndarray, qd: np.ndarray) -> str:
    """The ranges of the forces the plant's springs make at a motion's postures (q, qd: samples x
    joints), with the depth of each contact force as :func:`contact_depth` gives it."""
    forces = np.linalg.norm(plant.girdle_forces(q, qd)[:, :3], axis=2)  # TS, AI, conoid
    depth = 1e3 * np.array([contact_depth(plant, f[:2]) for f in forces])
    return (f"contact on TS {forces[:, 0].min():.0f}-{forces[:, 0].max():.0f} N at depths "
            f"{depth[:, 0].min():.1f}-{depth[:, 0].max():.1f} mm, on AI {forces[:, 1].min():.0f}-"
            f"{forces[:, 1].max():.0f} N at {depth[:, 1].min():.1f}-{depth[:, 1].max():.1f} mm; "
            f"conoid ligament {forces[:, 2].min():.0f}-{forces[:, 2].max():.0f} N")


def main(argv: list[str] | None = None) -> None:
    import argparse
    from pathlib import Path

    import pandas as pd

    import master.locations as locations

    parser = argparse.ArgumentParser(description="what the girdle's springs carry along a demonstration")
    parser.add_argument("--demo", type=Path, default=locations.scenarios() / "data" / "drilling_demo.csv",
                        help="demonstration table (q_demo[1..12], qd_demo[1..12]; default: the shipped one)")
    args = parser.parse_args(argv)
    frame = pd.read_csv(args.demo)
    q = frame[[c for c in frame.columns if c.startswith("q_demo[")]].to_numpy()
    qd = frame[[c for c in frame.columns if c.startswith("qd_demo[")]].to_numpy()
    print(describe_demonstration(HumanPlant(), q, qd))


if __name__ == "__main__":
    main()
