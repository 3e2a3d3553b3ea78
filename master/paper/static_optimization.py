"""Static optimization (OpenSim's standard analysis) on the human FMU's own model: at each sample, the
activations that minimise sum(u^2) while the muscles make the joint torques the motion needs.

At each sample, with the plant of master/paper/human_plant.py (the same MuJoCo model, payload, joint
damping, scapulothoracic contact and hand wrenches as the FMU) and the muscle law of
master/paper/muscle.py (F_M = u Psi + passive, Psi from the force-length-velocity curves at the
recorded fibre length and speed)::

    minimise   sum_i u_i^2 + sum_j (r_j / r_0)^2
    subject to J_M^T (u Psi + passive) + r = tau_required,   0 <= u <= 1

r are reserve torques, one per joint, at a high cost (r_0 = RESERVE_TORQUE): they keep the problem
feasible where the muscles cannot make the torque, and where |r| exceeds r_0 (a reserve there costs more
than a fully active muscle) the static optimum reports them as needed. Eliminating r leaves a
bounded linear least-squares problem, solved exactly (master/paper/box_least_squares.py, warm-started
from the previous sample).

With ``stability`` (``exocosim static-opt --gh-stability``) the optimum also keeps the humerus's push
on the glenoid inside DAS3's rim (master/paper/glenohumeral.py): where the unconstrained optimum's
push leaves the rim, the sample is solved again with the rim as linear constraints (scipy's SLSQP).
The glenohumeral joint reaction F_GH of the optimum and its angle from the glenoid axis are written
with it (``static_optimization.csv``).

Accelerations are the recorded velocities differentiated in time. The effort ξ_i = ∫ u_i dt is the
FMU's own output xi (eq. 16) computed the same way (trapezoid), so it compares with the controller's.

``exocosim static-opt RESULTS [--out DIR]`` writes ``static_optimization.csv`` (per sample: u of each
muscle, the reserve torque of each joint) and ``static_optimization_effort.csv`` (per muscle: ξ of the
static optimum and of the controller, and the correlation of their activations over time).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

import master.output_folder as output_folder
from master.errors import EXIT_OK, UsageError
from master.paper import box_least_squares, glenohumeral, topology
from master.paper.glenohumeral import JointReaction
from master.paper.human_plant import HUMAN_MODEL, HumanPlant, PlantState
from master.paper.subject import model_of

RESERVE_TORQUE = 0.01  # N m: r_0, a reserve of this size costs as much as one fully active muscle
HUMAN = "human"        # the human FMU's instance name (as in Fig. 4)
HAND_INPUTS = ("F_Hc", "F_hand")
# An input whose port reports the mean wrench it applied over each step (the implicit change within
# the step included): that output, where recorded, is what acted on the hand.
APPLIED = {"F_Hc": "F_Hc_applied"}


def solve(state: PlantState, reserve_torque: float = RESERVE_TORQUE,
          guess: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The activations u (one per muscle) and reserve torques r (one per joint) of one sample.

    ===============  ==================================================================
    state            the plant at the sample (master.paper.human_plant.HumanPlant.at)
    reserve_torque   r_0 [N m]: the reserves' cost is (r / r_0)^2
    guess            activations to start from (a neighbouring sample's)
    ===============  ==================================================================
    """
    active = state.J_M.T * state.capacity.psi               # joints x muscles: torque per unit u
    target = state.tau_required - state.J_M.T @ state.capacity.passive
    # sum u^2 + |target - active u|^2 / r_0^2, with r = target - active u: |A u - b|^2 of
    # A = [active / r_0; I], b = [target / r_0; 0], whose normal equations skip the identity's rows
    scaled = active / reserve_torque
    H = scaled.T @ scaled
    H += np.eye(len(H))
    u = box_least_squares.solve_normal(H, scaled.T @ (target / reserve_torque), guess)
    return u, target - active @ u


def solve_within_rim(state: PlantState, reaction: JointReaction, k: int,
                     reserve_torque: float = RESERVE_TORQUE,
                     guess: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """As :func:`solve`, with the humerus's push on the glenoid kept inside DAS3's rim at sample k
    of the reaction; the unconstrained optimum where it already is, and where no activations within
    their bounds keep it inside (:attr:`StaticOptimum.outside_rim` says where)."""
    from scipy.optimize import minimize

    u, reserve = solve(state, reserve_torque, guess)
    G, h = reaction.rim_constraint(k, state.capacity.psi, state.capacity.passive)
    if np.all(G @ u <= h):
        return u, reserve
    active = state.J_M.T * state.capacity.psi
    target = state.tau_required - state.J_M.T @ state.capacity.passive
    scaled = active / reserve_torque
    H = scaled.T @ scaled + np.eye(active.shape[1])
    g = scaled.T @ (target / reserve_torque)
    found = minimize(lambda x: x @ H @ x - 2 * g @ x, u, jac=lambda x: 2 * (H @ x - g), method="SLSQP",
                     bounds=[(0.0, 1.0)] * len(u),
                     constraints=[{"type": "ineq", "fun": lambda x: h - G @ x, "jac": lambda x: -G}],
                     options={"maxiter": 200, "ftol": 1e-12})
    if not found.success or np.any(G @ np.clip(found.x, 0.0, 1.0) > h + 1e-6):
        return u, reserve
    u = np.clip(found.x, 0.0, 1.0)
    return u, target - active @ u


@dataclass
class StaticOptimum:
    """The static optimum of a motion: activations and reserves over time."""

    time: np.ndarray          # [s]
    u: np.ndarray             # samples x muscles
    reserve: np.ndarray       # samples x joints [N m]
    muscle_names: list[str]
    joint_names: list[str]
    gh_force: np.ndarray | None = None   # samples x 3: F_GH of the optimum [N], where computed
    gh_angle: np.ndarray | None = None   # its push's angle from the glenoid axis [deg]
    outside_rim: np.ndarray | None = None  # with the rim constraint: samples it could not keep

    def effort(self) -> np.ndarray:
        """ξ_i = ∫ u_i dt per muscle [s] (eq. 16, trapezoid as the FMU integrates it)."""
        if self.time.size < 2:
            return np.zeros(self.u.shape[1])
        return np.trapezoid(self.u, self.time, axis=0)

    def reserves_needed(self, reserve_torque: float = RESERVE_TORQUE) -> dict[str, float]:
        """Per joint whose reserve exceeds r_0 anywhere: the share of the samples where it does."""
        over = np.abs(self.reserve) > reserve_torque
        return {name: float(over[:, j].mean()) for j, name in enumerate(self.joint_names) if over[:, j].any()}


def optimize(plant: HumanPlant, time: np.ndarray, q: np.ndarray, qd: np.ndarray, wrench: np.ndarray,
             qdd: np.ndarray | None = None, passive: bool = True, joint_reaction: bool = False,
             stability: bool = False) -> StaticOptimum:
    """The static optimum of a motion.

    ======  ======================================================================
    plant   the human's plant with the run's parameters
    time    sample times [s]
    q, qd   joint angles [rad] and velocities [rad/s] (samples x joints)
    wrench  the wrench on the hand H_c, force [N] and moment about H_c [N m], world
            (samples x 6): F_Hc + F_hand of the FMU
    qdd     accelerations [rad/s^2]; default: qd differentiated in time
    passive False: the muscles' active force only, without their passive force (as
            OpenSim's StaticOptimization takes them)
    joint_reaction  also the glenohumeral joint reaction of the optimum
    stability       keep the humerus's push inside DAS3's glenoid rim (implies
                    joint_reaction)
    ======  ======================================================================
    """
    if qdd is None:
        qdd = np.gradient(qd, time, axis=0) if time.size > 1 else np.zeros_like(qd)
    states = plant.along(q, qd, qdd, wrench)
    if not passive:
        states = replace(states, capacity=replace(states.capacity, passive=np.zeros_like(states.capacity.passive)))
    reaction = glenohumeral.joint_reaction(plant, q, qd, qdd, wrench) if joint_reaction or stability else None
    u = np.zeros((time.size, len(plant.muscle_names)))
    reserve = np.zeros((time.size, len(plant.joint_names)))
    for k in range(time.size):
        guess = u[k - 1] if k else None
        u[k], reserve[k] = (solve_within_rim(states.sample(k), reaction, k, guess=guess) if stability
                            else solve(states.sample(k), guess=guess))
    optimum = StaticOptimum(time, u, reserve, plant.muscle_names, plant.joint_names)
    if reaction is not None:
        forces = [states.capacity.sample(k).force(u[k]) for k in range(time.size)]
        optimum.gh_force = np.array([reaction.force(k, f) for k, f in enumerate(forces)])
        optimum.gh_angle = np.array([reaction.angle(k, f) for k, f in enumerate(forces)])
    if stability:
        optimum.outside_rim = np.array([np.any(G @ u[k] > h + 1e-6) for k, (G, h) in enumerate(
            reaction.rim_constraint(k, states.capacity.psi[k], states.capacity.passive[k])
            for k in range(time.size))])
    return optimum


def at_rest(parameters: dict[str, Any], q: np.ndarray, wrench: np.ndarray | None = None,
            model: Path = HUMAN_MODEL) -> StaticOptimum:
    """The static optimum that holds the posture q at rest: gravity, the payload and the hand wrench
    (``model``: the human FMU's model file)."""
    plant = HumanPlant(parameters, model)
    zero = np.zeros((1, len(q)))
    hand = np.zeros((1, 6)) if wrench is None else np.asarray(wrench, float).reshape(1, 6)
    return optimize(plant, np.zeros(1), np.asarray(q, float).reshape(1, -1), zero, hand, qdd=zero)


# ---- from a run's results ---------------------------------------------------------------------------

def _scenario(result) -> dict:
    scenario = result.scenario
    return scenario.model_dump(mode="json", by_alias=True) if hasattr(scenario, "model_dump") else scenario


def _recorded(result, name: str) -> bool:
    return any(c == name or c.startswith(name + "[") for c in result.frame.columns)


def _source(scenario: dict, target: str) -> str | None:
    """What fed the input ``target`` (master.paper.topology.wiring)."""
    return next((link.source for link in topology.wiring(scenario) if link.target == target), None)


def hand_wrench(result) -> np.ndarray:
    """F_Hc + F_hand on the hand over the run (samples x 6): the wrench the port applied, the recorded
    input, the recorded output that feeds it, or its constant value, whichever comes first."""
    scenario = _scenario(result)
    rows = len(result.frame)
    total = np.zeros((rows, 6))
    for name in HAND_INPUTS:
        target = f"{HUMAN}.{name}"
        candidates = ([f"{HUMAN}.{APPLIED[name]}"] if name in APPLIED else []) + [target]
        recorded = [n for n in candidates if _recorded(result, n)]
        source = recorded[0] if recorded else _source(scenario, target)
        if source is not None:
            if not _recorded(result, source):
                raise UsageError(f"{target} comes from {source}, which the run did not record: record it "
                                 "to compute the static optimum")
            total += result.vector(source)
        else:
            total += np.asarray(scenario.get("parameters", {}).get(HUMAN, {}).get(name, np.zeros(6)), float)
    return total


def from_result(result, stability: bool = False, joint_reaction: bool = True) -> StaticOptimum:
    """The static optimum of a run's recorded motion (human.q_H, human.qd_H) and hand wrenches, with
    its glenohumeral joint reaction unless ``joint_reaction`` is False (the muscles' activations are
    the same); with ``stability`` inside DAS3's glenoid rim."""
    scenario = _scenario(result)
    if HUMAN not in scenario.get("fmus", {}):
        raise UsageError(f"the run has no FMU instance {HUMAN!r}: nothing to optimize")
    for name in ("q_H", "qd_H"):
        if not _recorded(result, f"{HUMAN}.{name}"):
            raise UsageError(f"the run did not record {HUMAN}.{name}: record it to compute the static optimum")
    # A run of a subject names its scaled FMU, with the model file beside it (master/paper/subject.py).
    model = model_of(Path(scenario["fmus"][HUMAN])) if scenario.get("subject") else HUMAN_MODEL
    plant = HumanPlant(scenario.get("parameters", {}).get(HUMAN, {}), model)
    time = result.frame["time"].to_numpy()
    return optimize(plant, time, result.vector(f"{HUMAN}.q_H"), result.vector(f"{HUMAN}.qd_H"),
                    hand_wrench(result), joint_reaction=joint_reaction, stability=stability)


def correlation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pearson's correlation over time of each column of a with the same column of b (NaN where either
    does not vary)."""
    da, db = a - a.mean(axis=0), b - b.mean(axis=0)
    norm = np.sqrt((da * da).sum(axis=0) * (db * db).sum(axis=0))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(norm > 0, (da * db).sum(axis=0) / np.where(norm > 0, norm, 1), np.nan)


def effort_table(optimum: StaticOptimum, result) -> pd.DataFrame:
    """Per muscle: ξ of the static optimum, and where the run recorded them the controller's ξ
    (its last human.xi) and the correlation of its u with the optimum's over time."""
    table = pd.DataFrame({"muscle": optimum.muscle_names, "xi_static": optimum.effort(),
                          "peak_u_static": optimum.u.max(axis=0)})
    if _recorded(result, f"{HUMAN}.u"):
        u = result.vector(f"{HUMAN}.u")
        table["xi_controller"] = np.trapezoid(u, optimum.time, axis=0) if optimum.time.size > 1 else 0.0
        table["correlation"] = correlation(u, optimum.u)
    return table


def write(optimum: StaticOptimum, result, out_dir: Path) -> list[Path]:
    """``static_optimization.csv`` and ``static_optimization_effort.csv`` in out_dir."""
    samples = pd.DataFrame(optimum.u, columns=[f"u.{name}" for name in optimum.muscle_names])
    samples.insert(0, "time", optimum.time)
    reserves = pd.DataFrame(optimum.reserve, columns=[f"reserve.{name}" for name in optimum.joint_names])
    parts = [samples, reserves]
    if optimum.gh_force is not None:
        parts.append(pd.DataFrame(np.column_stack([optimum.gh_force, optimum.gh_angle]),
                                  columns=["F_GH[1]", "F_GH[2]", "F_GH[3]", "GH_angle"]))
    paths = [out_dir / "static_optimization.csv", out_dir / "static_optimization_effort.csv"]
    with output_folder.FolderLock(out_dir):   # beside a run's results: not while it writes them
        for path, table in zip(paths, (pd.concat(parts, axis=1), effort_table(optimum, result))):
            output_folder.replace_text(path, table.to_csv(index=False, float_format="%.6g"))
    return paths


# ---- the command --------------------------------------------------------------------------------------

def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``exocosim static-opt``."""
    parser.add_argument("results", type=Path, help="a run's result file (.csv or .parquet)")
    parser.add_argument("--out", type=Path, default=None,
                        help="folder of the CSV files (default: the result file's)")
    parser.add_argument("--gh-stability", action="store_true",
                        help="keep the glenohumeral force inside DAS3's glenoid rim (DAS3's criterion)")


def command(args: argparse.Namespace) -> int:
    """Run ``exocosim static-opt``; returns the exit code."""
    from master.cosim import results

    result = results.load(args.results)
    out_dir = args.out or args.results.parent
    try:
        with output_folder.FolderLock(out_dir):   # said before the optimum is computed, not after
            optimum = from_result(result, stability=args.gh_stability)
            paths = write(optimum, result, out_dir)
    except OSError as error:
        raise UsageError(f"cannot write the static optimum: {error}") from None
    effort = optimum.effort()
    top = np.argsort(effort)[::-1][:5]
    print(f"static optimum of {optimum.time.size} samples: total effort {effort.sum():.2f} s; most loaded: "
          + ", ".join(f"{optimum.muscle_names[i]} {effort[i]:.2f} s" for i in top))
    needed = optimum.reserves_needed()
    print("reserves needed (share of samples): " + (", ".join(f"{k} {100 * v:.1f} %" for k, v in needed.items())
                                                    if needed else "none"))
    force = np.linalg.norm(optimum.gh_force, axis=1)
    print(f"glenohumeral force: peak {force.max():.0f} N, largest angle from the glenoid axis "
          f"{optimum.gh_angle.max():.1f} deg"
          + (f"; outside DAS3's glenoid rim at {100 * optimum.outside_rim.mean():.1f} % of the samples"
             if optimum.outside_rim is not None else ""))
    for path in paths:
        print(f"written: {path}")
    return EXIT_OK
