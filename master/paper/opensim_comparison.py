"""exocosim's static optimum against OpenSim's on DAS4 for the same motion and loads.

The referee is committed data (fmu_sources/human/opensim_static_optimization/, written by
fmu_sources/human/opensim_static_optimization.py): for each of the drilling scenarios, the run's motion
and hand wrench at every analysed sample, OpenSim 4.6's StaticOptimization on DAS4 (activation of each
DAS4 muscle, with the human model's thorax-contact and conoid forces applied to DAS4's girdle) and its
JointReaction at the glenohumeral joint. This module recomputes exocosim's own static optimum
(master/paper/static_optimization.py) at the same samples and compares the two element by element:

- DAS4's muscles are grouped into the model's 42 elements (muscle_mapping.csv), an element's activation
  being its sources' F_max-weighted mean, u_e = sum_i F_i u_i / sum_i F_i (the activation at which the
  element, whose F_max is the group's total, pulls as the group does at equal force-length-velocity);
- ξ_e = ∫ u_e dt over the analysed samples (trapezoid) on both sides; Pearson's correlation of ξ across
  the 42 elements, and each element's rank;
- two intermediate sides tell the causes apart (:meth:`Comparison.correlations`, :func:`causes`):
  exocosim's static optimum without passive force (OpenSim's StaticOptimization has none) and
  OpenSim's on DAS4 lumped into the model's elements;
- like with like (:func:`load` with ``passive=True``): against OpenSim's StaticOptimization with each
  DAS4 muscle's passive fibre force as a path force in its dynamics (NAME_passive.csv, every 1 s),
  exocosim's static optimum with its passive force; :func:`passive_notes` and
  :func:`das4_passive_torque` give the passive forces and girdle torques of both;
- the glenohumeral force (:func:`compare_gh`): OpenSim's JointReaction against exocosim's F_GH
  (master/paper/glenohumeral.py) at the same samples, both the force of the scapula on the humerus in
  the world frame, of exocosim's static optimum without passive force (the like of OpenSim's), with
  it (the model's own), and of OpenSim's activations on exocosim's elements and joint reaction: the
  last tells the geometry (paths, girdle posture, inertia) from the recruitment.

    python -m master.paper.opensim_comparison [--runs DRILLING.csv WITHOUT_EXOSKELETON.csv]

prints the tables of docs/human_model.md (with the runs' results: the controller's ξ and F_GH too).
"""

from __future__ import annotations

import csv
import sys
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

import master.locations as locations
from master.cosim import scenario as scenario_file
from master.paper import glenohumeral, static_optimization
from master.paper.human_plant import HUMAN_MODEL, HumanPlant

REFERENCE_DIR = locations.fmu_sources() / "human" / "opensim_static_optimization"
# DAS4's moment arms at the references' postures one a second (master/paper/muscle_groups.py reads it too)
GROUPS_CSV = locations.fmu_sources() / "human" / "opensim_groups.csv"
SCENARIOS = ("drilling", "drilling_without_exoskeleton")
LABELS = {"drilling": "with the exoskeleton", "drilling_without_exoskeleton": "without the exoskeleton"}


@dataclass
class Reference:
    """OpenSim's static optimum of one scenario and the motion and loads it was computed for."""

    name: str
    time: np.ndarray        # analysed samples [s]
    q: np.ndarray           # samples x 12 [rad]
    qd: np.ndarray          # [rad/s]
    qdd: np.ndarray         # [rad/s^2]
    wrench: np.ndarray      # samples x 6: on the hand at H_c, world [N, N m]
    gh: np.ndarray          # samples x 3: force of the scapula on the humerus, world [N]
    reserve: np.ndarray     # samples x 12: OpenSim's reserve torques [N m]
    u: np.ndarray           # samples x DAS4 muscles: OpenSim's activations
    u_lumped: pd.DataFrame  # samples x elements: OpenSim's activations of DAS4 lumped into the elements
    muscles: list[str]      # the DAS4 muscles
    element_of: list[str]   # the element each muscle is a source of
    fmax: np.ndarray        # the muscles' F_max [N]
    passive: bool = False   # OpenSim's dynamics with DAS4's passive fibre forces (the --passive reference)
    length: np.ndarray | None = None         # samples x muscles: musculotendon lengths [m] (passive only)
    passive_force: np.ndarray | None = None  # samples x muscles: passive fibre force along the tendon [N]
    unsolved: np.ndarray | None = None       # samples: where OpenSim's optimizer found no solution

    def at(self, time: np.ndarray) -> Reference:
        """The reference at some of its samples (those nearest to ``time``, which must be among them)."""
        rows = np.array([int(np.argmin(np.abs(self.time - t))) for t in time])
        if np.abs(self.time[rows] - time).max() > 1e-6:
            raise ValueError(f"{self.name}: not all of the times are samples of the reference")

        def pick(values):
            return None if values is None else values[rows]

        return replace(self, time=self.time[rows], q=self.q[rows], qd=self.qd[rows], qdd=self.qdd[rows],
                       wrench=self.wrench[rows], gh=self.gh[rows], reserve=self.reserve[rows], u=self.u[rows],
                       u_lumped=self.u_lumped.iloc[rows].reset_index(drop=True), length=pick(self.length),
                       passive_force=pick(self.passive_force), unsolved=pick(self.unsolved))

    def element_activation(self, elements: list[str]) -> np.ndarray:
        """samples x elements: each element's sources' F_max-weighted mean activation."""
        result = np.zeros((len(self.time), len(elements)))
        owner = np.asarray(self.element_of)
        for j, element in enumerate(elements):
            members = owner == element
            if not members.any():
                raise ValueError(f"{element}: no DAS4 muscle of the reference stands for it")
            result[:, j] = self.u[:, members] @ self.fmax[members] / self.fmax[members].sum()
        return result


PASSIVE = "_passive"   # the file name's suffix of the references with passive fibre forces


def load(name: str, folder: Path = REFERENCE_DIR, passive: bool = False) -> Reference:
    """The committed reference of scenario ``name``: OpenSim's StaticOptimization as OpenSim defines
    it, without passive fibre force, or (passive) with each DAS4 muscle's passive fibre force as a
    path force in the dynamics (fmu_sources/human/opensim_static_optimization.py --passive). Samples
    at which OpenSim gives non-finite activations or GH force are left out."""
    frame = pd.read_csv(folder / f"{name}{PASSIVE if passive else ''}.csv", comment="#")
    with open(folder / "muscles.csv", newline="") as handle:
        rows = list(csv.DictReader(line for line in handle if not line.startswith("#")))

    def block(prefix: str) -> np.ndarray:
        return frame[[c for c in frame.columns if c.startswith(prefix + ".")]].to_numpy()

    muscles = [c[2:] for c in frame.columns if c.startswith("u.")]
    by_name = {row["muscle"]: row for row in rows}
    # where OpenSim's optimizer gives up it may leave non-finite values: those samples are left out
    frame = frame[np.isfinite(frame.drop(columns=[c for c in frame.columns if not c.startswith(("u", "gh."))]))
                  .all(axis=1)].reset_index(drop=True)
    return Reference(name=name, time=frame["time"].to_numpy(), q=block("q"), qd=block("qd"), qdd=block("qdd"),
                     wrench=block("wrench"), gh=block("gh"), reserve=block("reserve"), u=block("u"),
                     u_lumped=frame[[c for c in frame.columns if c.startswith("u_lumped.")]].rename(
                         columns=lambda c: c.split(".", 1)[1]),
                     muscles=muscles, element_of=[by_name[m]["element"] for m in muscles],
                     fmax=np.array([float(by_name[m]["fmax"]) for m in muscles]), passive=passive,
                     length=block("length") if passive else None,
                     passive_force=block("passive") if passive else None,
                     unsolved=frame["unsolved"].to_numpy() > 0 if "unsolved" in frame else None)


def human_parameters(name: str) -> dict:
    """The human FMU's parameters of the shipped scenario ``name``."""
    scenario = scenario_file.load(locations.scenarios() / f"{name}.yaml", [])
    parameters = scenario.model_dump(mode="json", by_alias=True).get("parameters") or {}
    return parameters.get(static_optimization.HUMAN) or {}


def exocosim_optimum(reference: Reference, passive: bool = True, model: Path = HUMAN_MODEL,
                     without_passive_of: tuple[str, ...] = ()) -> static_optimization.StaticOptimum:
    """exocosim's static optimum at the reference's samples (same motion, accelerations and wrench);
    passive=False: without the muscles' passive force, as OpenSim's StaticOptimization;
    without_passive_of: without the passive force of these elements only (their passive slack length
    beyond reach). model: the human MJCF model (default: the FMU's own)."""
    plant = HumanPlant(human_parameters(reference.name), model=model)
    if without_passive_of:
        slack = plant.muscles.passive_slack.copy()
        slack[[plant.muscle_names.index(e) for e in without_passive_of]] = np.inf
        plant.muscles = replace(plant.muscles, passive_slack=slack)
    return static_optimization.optimize(plant, reference.time, reference.q, reference.qd, reference.wrench,
                                        qdd=reference.qdd, passive=passive)


def _ranks(values: np.ndarray) -> np.ndarray:
    """1 for the largest."""
    order = np.argsort(-values, kind="stable")
    ranks = np.empty(len(values), int)
    ranks[order] = np.arange(1, len(values) + 1)
    return ranks


@dataclass
class Comparison:
    """Per element: ξ of exocosim's static optimum and of OpenSim's, for one scenario."""

    name: str
    elements: list[str]
    xi_exocosim: np.ndarray   # [s]
    xi_opensim: np.ndarray    # [s], DAS4's muscles grouped into the elements
    xi_active: np.ndarray     # [s], exocosim's static optimum without passive force (as OpenSim's)
    xi_lumped: np.ndarray     # [s], OpenSim's static optimum of DAS4 lumped into the elements
    passive: bool = False     # OpenSim's side with DAS4's passive fibre forces (Reference.passive)

    @property
    def correlation(self) -> float:
        """Pearson's correlation of ξ across the elements, exocosim's static optimum and OpenSim's."""
        return _pearson(self.xi_exocosim, self.xi_opensim)

    def correlations(self) -> dict[str, float]:
        """The correlation of ξ across the elements of each pair that tells a cause apart: the
        lumping (OpenSim lumped against OpenSim), the rest of the model (exocosim against OpenSim
        lumped, without passive force on both sides where OpenSim has none), the passive force
        (exocosim against exocosim without it)."""
        if self.passive:
            return {"exocosim / OpenSim": self.correlation,
                    "OpenSim lumped / OpenSim": _pearson(self.xi_lumped, self.xi_opensim),
                    "exocosim / OpenSim lumped": _pearson(self.xi_exocosim, self.xi_lumped),
                    "exocosim / exocosim active": _pearson(self.xi_exocosim, self.xi_active)}
        return {"exocosim / OpenSim": self.correlation,
                "OpenSim lumped / OpenSim": _pearson(self.xi_lumped, self.xi_opensim),
                "exocosim active / OpenSim lumped": _pearson(self.xi_active, self.xi_lumped),
                "exocosim active / OpenSim": _pearson(self.xi_active, self.xi_opensim),
                "exocosim / exocosim active": _pearson(self.xi_exocosim, self.xi_active)}

    @property
    def steps(self) -> dict[str, tuple[str, str]]:
        """The steps from exocosim's static optimum to OpenSim's that causes() weighs."""
        return CAUSES_PASSIVE if self.passive else CAUSES

    def table(self) -> pd.DataFrame:
        """One row per element: both ξ, their ranks and their difference."""
        return pd.DataFrame({"element": self.elements, "xi_exocosim": self.xi_exocosim,
                             "xi_opensim": self.xi_opensim, "rank_exocosim": _ranks(self.xi_exocosim),
                             "rank_opensim": _ranks(self.xi_opensim),
                             "difference": self.xi_exocosim - self.xi_opensim,
                             "xi_active": self.xi_active, "xi_lumped": self.xi_lumped})


def _pearson(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.corrcoef(a, b)[0, 1])


def compare(reference: Reference, model: Path = HUMAN_MODEL) -> Comparison:
    """exocosim's static optimum (on the human model ``model``) against OpenSim's for one reference."""
    optimum = exocosim_optimum(reference, model=model)
    names = optimum.muscle_names

    def effort(u: np.ndarray) -> np.ndarray:
        return np.trapezoid(u, reference.time, axis=0)

    return Comparison(reference.name, names, optimum.effort(), effort(reference.element_activation(names)),
                      exocosim_optimum(reference, passive=False, model=model).effort(),
                      effort(reference.u_lumped[names].to_numpy()), reference.passive)


def passive_causes(reference: Reference, elements: list[tuple[str, ...]], model: Path = HUMAN_MODEL) -> list[float]:
    """The correlation of ξ across the elements, exocosim's static optimum against OpenSim's, with the
    passive force of each tuple of ``elements`` left out in turn: which elements' passive force sets the
    gap between exocosim and exocosim without passive force."""
    xi_opensim = None
    correlations = []
    for leave_out in elements:
        optimum = exocosim_optimum(reference, model=model, without_passive_of=leave_out)
        if xi_opensim is None:
            xi_opensim = np.trapezoid(reference.element_activation(optimum.muscle_names), reference.time, axis=0)
        correlations.append(_pearson(optimum.effort(), xi_opensim))
    return correlations


def gh_agreement(opensim_gh: np.ndarray, exocosim_gh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per sample: the relative difference of the GH force's magnitude (exocosim / OpenSim - 1) and the
    angle between the two forces [deg]. Both are the force of the scapula on the humerus in the world
    frame (samples x 3) [N]; exocosim's is the human model's glenohumeral reaction at the samples."""
    a, b = np.asarray(opensim_gh, float), np.asarray(exocosim_gh, float)
    na, nb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
    cosine = np.clip(np.sum(a * b, axis=1) / (na * nb), -1.0, 1.0)
    return nb / na - 1.0, np.degrees(np.arccos(cosine))


GH_MAGNITUDE = 0.10   # the GH force's magnitude within 10 % of OpenSim's along the task
GH_ANGLE = 10.0       # [deg]: its direction within 10 deg of OpenSim's


@dataclass
class GhComparison:
    """exocosim's glenohumeral force against OpenSim's JointReaction at a reference's samples, for
    each way of loading the model's joint reaction (``sides``: label -> samples x 3, world [N])."""

    name: str
    time: np.ndarray
    opensim: np.ndarray
    sides: dict[str, np.ndarray]
    inertial: np.ndarray                # samples x 3: the model's GH force without muscle force [N]
    muscle_force: dict[str, np.ndarray]  # per side the model computes: summed element force [N]
    elements: list[str]
    shift: np.ndarray   # per element: its part of like - GH_GEOMETRY along OpenSim's force, mean [N]
    like: str           # the side whose problem is OpenSim's: GH_ACTIVE, or GH_MODEL with passive force

    def agreement(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """Per sample: relative magnitude difference and angle [deg] of side against OpenSim."""
        return gh_agreement(self.opensim, self.sides[side])

    def within_target(self, side: str) -> np.ndarray:
        """Per sample: whether side's GH force is within GH_MAGNITUDE and GH_ANGLE of OpenSim's."""
        magnitude, angle = self.agreement(side)
        return (np.abs(magnitude) <= GH_MAGNITUDE) & (angle <= GH_ANGLE)

    def muscle_part(self, side: str) -> np.ndarray:
        """Per sample: |F_GH| less the part without muscle force, of side or of OpenSim's [N]."""
        force = self.opensim if side == OPENSIM else self.sides[side]
        return np.linalg.norm(force - self.inertial, axis=1)


SHIFTS = 6   # elements named per scenario
GH_ACTIVE = "static optimum without passive force"
GH_MODEL = "static optimum"
GH_GEOMETRY = "OpenSim's DAS4 activations, grouped"
GH_LUMPED = "OpenSim's activations of DAS4 lumped"
GH_CONTROLLER = "controller (the run)"
OPENSIM = "OpenSim"


def compare_gh(reference: Reference, run_gh: np.ndarray | None = None, model: Path = HUMAN_MODEL) -> GhComparison:
    """exocosim's GH force against OpenSim's at the reference's samples (same motion, accelerations
    and wrench): of exocosim's static optimum without passive force (as OpenSim's StaticOptimization)
    and with it; of the model's joint reaction loaded with OpenSim's activations (DAS4's grouped into
    the elements, F_max-weighted, and those of DAS4 lumped in OpenSim) at the elements' active force,
    which leaves only the geometry and the loads to differ; and of the run's controller (``run_gh``,
    the FMU's F_GH at the reference's samples), where given. Against a reference with DAS4's passive
    fibre forces (Reference.passive) the static optimum with passive force is the like of OpenSim's
    and OpenSim's activations load the elements with their passive force too. model: the human MJCF
    model (default: the FMU's own)."""
    plant = HumanPlant(human_parameters(reference.name), model=model)
    motion = (reference.q, reference.qd, reference.qdd, reference.wrench)
    states = plant.along(*motion)
    reaction = glenohumeral.joint_reaction(plant, *motion)
    names = plant.muscle_names
    activations = {}
    for label, passive in ((GH_ACTIVE, False), (GH_MODEL, True)):
        activations[label] = (static_optimization.optimize(plant, reference.time, reference.q, reference.qd,
                                                            reference.wrench, qdd=reference.qdd, passive=passive).u,
                              passive)
    activations[GH_GEOMETRY] = reference.element_activation(names), reference.passive
    activations[GH_LUMPED] = reference.u_lumped[names].to_numpy(), reference.passive
    sides, muscle_force, forces = {}, {}, {}
    for label, (u, passive) in activations.items():
        capacity = [states.capacity.sample(k) for k in range(len(reference.time))]
        if not passive:
            capacity = [replace(c, passive=np.zeros(len(names))) for c in capacity]
        forces[label] = np.array([c.force(u[k]) for k, c in enumerate(capacity)])
        sides[label] = np.array([reaction.force(k, f) for k, f in enumerate(forces[label])])
        muscle_force[label] = forces[label].sum(axis=1)
    if run_gh is not None:
        sides[GH_CONTROLLER] = np.asarray(run_gh, float)
    # F_GH = base - pull^T F: each element's share of the difference, along OpenSim's force
    like = GH_MODEL if reference.passive else GH_ACTIVE
    direction = reference.gh / np.linalg.norm(reference.gh, axis=1, keepdims=True)
    along = np.einsum("kmi,ki->km", reaction.pull, direction)
    shift = (-along * (forces[like] - forces[GH_GEOMETRY])).mean(axis=0)
    return GhComparison(reference.name, reference.time, reference.gh, sides, reaction.base, muscle_force,
                        names, shift, like)


def gh_table(comparisons: list[GhComparison]) -> str:
    """The GH force's agreement with OpenSim's per side and scenario: the magnitude's difference
    (median, largest), the share of the samples within both targets, the angle (median, largest)."""
    header = "| exocosim's GH force from |" + "".join(
        f" {LABELS.get(c.name, c.name)}: ΔF median / largest | within 10 % and 10° | angle median / largest |"
        for c in comparisons)
    lines = [header, "|---|" + "---|---|---|" * len(comparisons)]
    for side in comparisons[0].sides:
        cells = ""
        for c in comparisons:
            if side not in c.sides:
                cells += " - | - | - |"
                continue
            magnitude, angle = c.agreement(side)
            largest = magnitude[np.argmax(np.abs(magnitude))]
            cells += (f" {100 * np.median(magnitude):+.1f} / {100 * largest:+.1f} % |"
                      f" {100 * c.within_target(side).mean():.0f} % |"
                      f" {np.median(angle):.1f} / {angle.max():.1f}° |")
        lines.append(f"| {side} |{cells}")
    notes = []
    for c in comparisons:
        opensim, inertial = np.linalg.norm(c.opensim, axis=1), np.linalg.norm(c.inertial, axis=1)
        notes.append(f"- {LABELS.get(c.name, c.name)}: OpenSim's GH force {opensim.min():.0f}-{opensim.max():.0f} N; "
                     f"the model's without muscle force {inertial.min():.0f}-{inertial.max():.0f} N; the muscles' "
                     f"part (mean) OpenSim {c.muscle_part(OPENSIM).mean():.0f} N, under OpenSim's activations "
                     f"{c.muscle_part(GH_GEOMETRY).mean():.0f} N, {c.like} "
                     f"{c.muscle_part(c.like).mean():.0f} N; summed element force (mean) under OpenSim's "
                     f"activations {c.muscle_force[GH_GEOMETRY].mean():.0f} N, {c.like} "
                     f"{c.muscle_force[c.like].mean():.0f} N; the elements that move the GH force of the {c.like} "
                     f"from that under OpenSim's activations most (along OpenSim's, mean): "
                     + ", ".join(f"{c.elements[i]} {c.shift[i]:+.0f} N" for i in np.argsort(-np.abs(c.shift))[:SHIFTS]))
    return "\n".join(lines) + "\n\n" + "\n".join(notes)


CAUSES = {"passive force": ("xi_exocosim", "xi_active"), "curves, paths": ("xi_active", "xi_lumped"),
          "lumping, parameters": ("xi_lumped", "xi_opensim")}
# with OpenSim's passive fibre forces, exocosim's static optimum is like OpenSim's lumped one
CAUSES_PASSIVE = {"curves, paths": ("xi_exocosim", "xi_lumped"), "lumping, parameters": ("xi_lumped", "xi_opensim")}
NOTABLE = 0.1   # [s]: a difference of ξ below this is not given a cause


def causes(table: pd.DataFrame, steps: dict[str, tuple[str, str]] = CAUSES) -> list[str]:
    """Per element: the step of exocosim -> exocosim without passive force -> OpenSim on DAS4 lumped
    into the elements -> OpenSim on DAS4 (or those of ``steps``) that changes ξ most, where ξ differs
    by NOTABLE or more."""
    change = np.column_stack([table[a] - table[b] for a, b in steps.values()])
    largest = np.argmax(np.abs(change), axis=1)
    return [list(steps)[k] if abs(d) >= NOTABLE else "" for k, d in zip(largest, table["difference"])]


def markdown(comparisons: list[Comparison]) -> str:
    """The per-element table of docs/human_model.md: for each scenario, ξ of exocosim's static
    optimum and of OpenSim's (ranks in brackets), of exocosim's without passive force and of OpenSim's
    on DAS4 lumped into the elements, and the step that changes ξ most."""
    passive = comparisons[0].passive
    cells = (" exocosim (rank) | OpenSim (rank) |" + ("" if passive else " exocosim active |")
             + " OpenSim lumped | cause |")
    header = "| element |" + cells * len(comparisons)
    lines = [header, "|---|" + "---|" * (cells.count("|") * len(comparisons))]
    tables = [c.table() for c in comparisons]
    reasons = [causes(t, c.steps) for t, c in zip(tables, comparisons)]
    for i, element in enumerate(comparisons[0].elements):
        row = "".join(f" {t.xi_exocosim[i]:.2f} ({t.rank_exocosim[i]}) | {t.xi_opensim[i]:.2f} ({t.rank_opensim[i]}) |"
                      + ("" if passive else f" {t.xi_active[i]:.2f} |") + f" {t.xi_lumped[i]:.2f} | {r[i]} |"
                      for t, r in zip(tables, reasons))
        lines.append(f"| {element} |{row}")
    return "\n".join(lines)


def correlation_table(comparisons: list[Comparison], without: list[Comparison] | None = None) -> str:
    """The correlations of ξ across the elements that tell the causes apart, one column per scenario.
    without: the same scenarios against OpenSim's StaticOptimization without passive fibre force,
    where ``comparisons`` are against OpenSim's with it: their correlation is the second line, and
    OpenSim's with against without passive force a further one."""
    header = "| correlation of ξ across the 42 elements |" + "".join(f" {LABELS.get(c.name, c.name)} |"
                                                                 for c in comparisons)
    lines = [header, "|---|" + "---|" * len(comparisons)]
    pairs = [c.correlations() for c in comparisons]
    if without:
        for p, c, w in zip(pairs, comparisons, without):
            p["exocosim / OpenSim without passive force"] = w.correlation
            p["OpenSim / OpenSim without passive force"] = _pearson(c.xi_opensim, w.xi_opensim)
        order = ["exocosim / OpenSim", "exocosim / OpenSim without passive force"]
        pairs = [{k: p[k] for k in order + [k for k in p if k not in order]} for p in pairs]
    for pair in pairs[0]:
        lines.append(f"| {pair} |" + "".join(f" {p[pair]:.3f} |" for p in pairs))
    return "\n".join(lines)


def passive_notes(references: dict[str, Reference], model: Path = HUMAN_MODEL) -> str:
    """Per scenario of the references with passive fibre forces: their samples, where OpenSim's
    optimizer found no solution, the reserves both static optima need, the passive forces summed
    over DAS4's muscles and over the model's elements."""
    lines = []
    for name, reference in references.items():
        plant = HumanPlant(human_parameters(name), model=model)
        states = plant.along(reference.q, reference.qd, reference.qdd, reference.wrench)
        optimum = exocosim_optimum(reference, model=model)
        opensim = np.abs(reference.reserve).max(axis=0)
        ours = np.abs(optimum.reserve).max(axis=0)
        unsolved = reference.unsolved if reference.unsolved is not None else np.zeros(len(reference.time), bool)
        lines.append(f"- {LABELS.get(name, name)}: {len(reference.time)} samples (every "
                     f"{np.median(np.diff(reference.time)):g} s), OpenSim's optimizer without a solution at "
                     f"{int(unsolved.sum())}; largest reserve OpenSim {opensim.max():.2f} N m "
                     f"({plant.joint_names[int(np.argmax(opensim))]}), exocosim {ours.max():.2f} N m "
                     f"({plant.joint_names[int(np.argmax(ours))]}); passive force summed over DAS4's muscles "
                     f"{reference.passive_force.sum(axis=1).min():.0f}-"
                     f"{reference.passive_force.sum(axis=1).max():.0f} N, "
                     f"over the model's elements {np.clip(states.capacity.passive, 0, None).sum(axis=1).min():.0f}-"
                     f"{np.clip(states.capacity.passive, 0, None).sum(axis=1).max():.0f} N")
        das4, times = das4_passive_torque(reference)
        rows = [int(np.argmin(np.abs(reference.time - t))) for t in times]
        model_torque = np.einsum("kmj,km->kj", states.J_M[rows], states.capacity.passive[rows])
        girdle = [j for j, joint in enumerate(plant.joint_names) if joint.startswith(("SC_", "AC_"))]
        lines.append("  passive joint torque at the girdle (mean over the samples), DAS4 / the model: " + ", ".join(
            f"{plant.joint_names[j]} {das4[:, j].mean():+.1f} / {model_torque[:, j].mean():+.1f}" for j in girdle)
            + " N m")
    return "\n".join(lines)


def das4_passive_torque(reference: Reference) -> tuple[np.ndarray, np.ndarray]:
    """DAS4's passive joint torques, sum_i F_P,i r_i (samples x 12) [N m], at the reference's samples
    for which fmu_sources/human/opensim_groups.csv holds DAS4's moment arms r = -dl/dq, and those
    samples' times: the passive forces of a reference with them (Reference.passive)."""
    groups = pd.read_csv(GROUPS_CSV, comment="#")
    groups = groups[groups.scenario == reference.name]
    arms = [c for c in groups.columns if c.startswith("r_")]
    times, torques = [], []
    for time, rows in groups.groupby("time"):
        k = int(np.argmin(np.abs(reference.time - time)))
        if abs(reference.time[k] - time) > 1e-6:
            continue
        r = rows.set_index("muscle").loc[reference.muscles, arms].to_numpy()
        torques.append(reference.passive_force[k] @ r)
        times.append(time)
    return np.array(torques), np.array(times)


# The elements of the muscles EMG studies of arm-support devices record (docs/human_model.md) and of
# those the static optima load most.
EMG_ELEMENTS = ("delt_ant", "delt_mid", "trap_upper", "tric_lat", "tric_long", "supra", "infra_upper",
                "infra_lower", "ter_min", "serr_ant_lower", "coracobr", "bic_short")


def emg_table(comparisons: dict[str, Comparison], controller: dict[str, np.ndarray] | None = None,
              passive: dict[str, Comparison] | None = None) -> str:
    """ξ with / without the exoskeleton and its change [%] of the EMG-recorded and most loaded
    elements: exocosim's static optimum, the controller (its ξ at the end of each run, where given:
    scenario name -> ξ per element) and OpenSim's static optimum on DAS4 (and, where given, that
    with DAS4's passive fibre forces: ``passive``, scenario name -> comparison)."""
    with_, without = (comparisons[name] for name in SCENARIOS)
    sides = [("static optimum", with_.xi_exocosim, without.xi_exocosim)]
    if controller:
        sides.append(("controller", controller[SCENARIOS[0]], controller[SCENARIOS[1]]))
    sides.append(("OpenSim DAS4", with_.xi_opensim, without.xi_opensim))
    if passive:
        sides.append(("OpenSim DAS4 with passive force", *(passive[name].xi_opensim for name in SCENARIOS)))
    lines = ["| element |" + "".join(f" {name}: with / without [s] (change) |" for name, _, _ in sides),
             "|---|" + "---|" * len(sides)]
    for element in EMG_ELEMENTS:
        i = with_.elements.index(element)
        cells = ""
        for _, a, b in sides:
            change = f"{100 * (a[i] / b[i] - 1):+.0f} %" if b[i] > 0.01 else "-"
            cells += f" {a[i]:.2f} / {b[i]:.2f} ({change}) |"
        lines.append(f"| {element} |{cells}")
    return "\n".join(lines)


# The elements whose passive force acts on the shoulder girdle most (docs/human_model.md).
GIRDLE_PASSIVE = ("lev_scap", "rhomb_minor", "rhomb_major", "serr_ant_upper", "serr_ant_middle", "serr_ant_lower")


def passive_table(model: Path = HUMAN_MODEL) -> str:
    """The correlation of ξ (exocosim / OpenSim) with each scapular element's passive force left out,
    and with all of theirs, one column per scenario."""
    rows = [(e,) for e in GIRDLE_PASSIVE] + [GIRDLE_PASSIVE]
    columns = [passive_causes(load(name), rows, model) for name in SCENARIOS]
    lines = ["| passive force left out |" + "".join(f" {LABELS[n]} |" for n in SCENARIOS),
             "|---|" + "---|" * len(SCENARIOS)]
    for i, row in enumerate(rows):
        label = row[0] if len(row) == 1 else "all six"
        lines.append(f"| {label} |" + "".join(f" {c[i]:.3f} |" for c in columns))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    import argparse

    from master.cosim import results

    parser = argparse.ArgumentParser(description="exocosim's static optimum against OpenSim's on DAS4")
    parser.add_argument("--runs", nargs=2, type=Path, metavar=("DRILLING", "WITHOUT_EXOSKELETON"),
                        help="result files of the two scenarios' runs: adds the controller's ξ")
    parser.add_argument("--model", type=Path, default=HUMAN_MODEL,
                        help="human MJCF model of exocosim's side (default: the FMU's own)")
    parser.add_argument("--passive-causes", action="store_true",
                        help="also the correlation with each scapular element's passive force left out")
    args = parser.parse_args(argv)
    if not args.model.is_file():
        print(f"error: {args.model} not found", file=sys.stderr)
        raise SystemExit(2)
    comparisons = {name: compare(load(name), args.model) for name in SCENARIOS}
    passive_references = {name: load(name, passive=True) for name in SCENARIOS}
    passive = {name: compare(reference, args.model) for name, reference in passive_references.items()}
    # OpenSim's StaticOptimization without passive force at the samples of the one with it
    matched = {name: compare(load(name).at(reference.time), args.model)
               for name, reference in passive_references.items()}
    controller, run_gh = None, dict.fromkeys(SCENARIOS)
    if args.runs:
        runs = {name: results.load(path) for name, path in zip(SCENARIOS, args.runs)}
        controller = {name: run.vector(f"{static_optimization.HUMAN}.xi")[-1] for name, run in runs.items()}
        run_gh = {name: _at_samples(run, f"{static_optimization.HUMAN}.F_GH", load(name).time)
                  for name, run in runs.items()}
    print("Like with like: OpenSim's StaticOptimization with DAS4's passive fibre forces in its dynamics")
    print()
    print(correlation_table(list(passive.values()), list(matched.values())))
    print()
    print(passive_notes(passive_references, args.model))
    print()
    print(markdown(list(passive.values())))
    print()
    print(gh_table([compare_gh(reference, _at_samples_of(run_gh[name], load(name).time, reference.time), args.model)
                    for name, reference in passive_references.items()]))
    print()
    print("OpenSim's StaticOptimization as OpenSim defines it (no passive fibre force)")
    print()
    print(correlation_table(list(comparisons.values())))
    print()
    print(markdown(list(comparisons.values())))
    print()
    print(emg_table(comparisons, controller, passive))
    print()
    print(gh_table([compare_gh(load(name), run_gh[name], args.model) for name in SCENARIOS]))
    if args.passive_causes:
        print()
        print(passive_table(args.model))
    for name in SCENARIOS:
        print(f"{name}: OpenSim's largest reserve {np.abs(load(name).reserve).max():.1e} N m, "
              f"with passive force {np.abs(load(name, passive=True).reserve).max():.1e} N m")


def _at_samples_of(values: np.ndarray | None, time: np.ndarray, times: np.ndarray) -> np.ndarray | None:
    """Rows of values (one per sample of ``time``) at the nearest samples to ``times``."""
    if values is None:
        return None
    return values[[int(np.argmin(np.abs(time - t))) for t in times]]


def _at_samples(run, name: str, times: np.ndarray) -> np.ndarray:
    """A run's vector output at the given times (its nearest records)."""
    time = run.frame["time"].to_numpy()
    rows = [int(np.argmin(np.abs(time - t))) for t in times]
    return run.vector(name)[rows]


if __name__ == "__main__":
    main()
