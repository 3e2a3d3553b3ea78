"""OpenSim's static optimum and glenohumeral joint reaction for the drilling task, as committed data.

    python fmu_sources/human/opensim_static_optimization.py [--osim PATH] [--mapping PATH]
                                                            [--out DIR] [--every SECONDS] [--passive]
    python fmu_sources/human/opensim_static_optimization.py --passive        # NAME_passive.csv
    python fmu_sources/human/opensim_static_optimization.py --check-passive  # its path forces checked

Runs the shipped scenarios scenarios/drilling.yaml (with the exoskeleton) and
scenarios/drilling_without_exoskeleton.yaml (the drill in the hand), then OpenSim 4.6's
StaticOptimization and JointReaction analyses on DAS4 (das4_v4.osim) for each run's motion, and writes
one file per scenario (opensim_static_optimization/NAME.csv) with, at every ``--every`` seconds of the
run: the run's joint angles, velocities and accelerations and the loads it applied (the inputs of
exocosim's own static optimum, master/paper/static_optimization.py), and OpenSim's activation of each
DAS4 muscle, its reserve torques and the glenohumeral reaction force.

How DAS4 is set up in OpenSim so that it does the same task:

- muscles: the DAS4 muscles that the 42 elements stand for (the sources of muscle_mapping.csv: DAS3's
  shoulder and elbow elements and DAS4's five wrist muscles), the wraps the mapping leaves out left
  out too; DAS4's finger muscles are removed, its finger and wrist-deviation coordinates and its
  thorax locked (the human model has neither);
- motion: the 12 joint angles of the run map one to one onto DAS4's coordinates (convert_osim.py); the
  wrist flexion drives DAS4's radiocarpal flexion, whose CoordinateCouplerConstraint moves the midcarpal
  joint; the run's 100 Hz record is the motion file, so OpenSim differentiates a fine record;
- external loads: the wrench on the hand (F_Hc + F_hand at the grip point H_c, as exocosim's static
  optimum takes it) on DAS4's palm; the drill without the exoskeleton as a body welded to the palm (the
  scenario's payload mass, centre of mass and inertia);
- the girdle: DAS4 in OpenSim has no scapulothoracic contact and no conoid ligament, so the forces the
  human model's contact (at TS and AI) and conoid ligament apply along the run are applied to DAS4's
  scapula and clavicle as external forces at the same points: the girdle is posed, and loaded, alike;
- reserves: one CoordinateActuator per joint with optimal force r_0 = RESERVE_TORQUE, so that a reserve
  costs in OpenSim's sum of squared activations what it costs in exocosim's static optimum;
- StaticOptimization as OpenSim defines it: sum of squared activations, the muscles' active
  force-length-velocity capacity with a rigid tendon, no passive fibre force (it overrides each
  muscle's force with activation times that capacity);
- ``--passive`` (opensim_static_optimization/NAME_passive.csv): the same with each muscle's passive
  fibre force in the dynamics, as exocosim's static optimum has it: beside each muscle a Ligament on a
  copy of its path whose tension is the muscle's passive fibre force along the tendon with a rigid
  tendon, from DAS4's own passive curve and the muscle's pennation (passive_curve). A Ligament is no
  actuator, so StaticOptimization leaves it in the dynamics it solves and JointReaction includes it;
  the inverse dynamics below leaves it out. The file also holds each muscle's musculotendon length
  and passive force at the samples. ``--check-passive`` prints the path forces against OpenSim's own
  muscles in equilibrium at activation 0 with their tendons made rigid, at the committed reference's
  postures (within PASSIVE_TOLERANCE F_max, or exit status 1);
- JointReaction: the force DAS4's scapula applies to the humerus at the glenohumeral centre, from
  StaticOptimization's forces, written in the human model's world frame (x anterior, y left, z up);
- DAS4 lumped as the human model lumps it: StaticOptimization once more with each element's
  representative alone, carrying the element's parameters (das4_model's ``lumped``), to tell the
  effect of the lumping from that of the rest of the model (master/paper/opensim_comparison.py);
- InverseDynamics of the posed DAS4 without its muscles, against exocosim's required muscle torque:
  the run prints how far the two models' loads differ.

``--moment-arms`` prints DAS4's glenohumeral moment arms of the deltoid and its neighbours at the
committed references' first posture instead (docs/human_model.md).

Every vector is written in the human model's frame convention (convert_osim.py: OpenSim v -> C v).
"""

from __future__ import annotations

import csv
import re
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import convert_osim

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
OUT_DIR = HERE / "opensim_static_optimization"
SCENARIOS = ("drilling", "drilling_without_exoskeleton")
EVERY = 0.1                 # [s] between analysed samples
JOINTS = convert_osim.JOINT_ORDER
WRIST_FLEXION = "flexion"   # DAS4's radiocarpal flexion, the human model's RC_x
MIDCARPAL, MIDCARPAL_RATIO = "proximal_distal_r3", 0.5   # DAS4's coupler: midcarpal = half the flexion
LOCKED_PREFIXES = ("TH_", "deviation", "proximal_distal_r1", "cmc_", "mp_", "ip_", "2", "3", "4", "5")
GIRDLE_SITES = (("TS", "scapula_r"), ("AI", "scapula_r"), ("conoid_scapula", "scapula_r"),
                ("conoid_clavicle", "clavicle_r"))
HAND_BODY = "palm"
GH_JOINT = "gh3"            # the last of DAS4's three glenohumeral joints; its child is the humerus
C = convert_osim.C


@dataclass
class Task:
    """A run's motion and loads at the analysed samples, and its full record for OpenSim."""

    name: str
    time: np.ndarray          # all recorded samples [s]
    q: np.ndarray             # samples x 12 [rad]
    qd: np.ndarray            # [rad/s]
    qdd: np.ndarray           # [rad/s^2], qd differentiated as exocosim's static optimum does
    wrench: np.ndarray        # samples x 6: F_Hc + F_hand at H_c, world [N, N m]
    girdle: np.ndarray        # samples x 4 x 3: forces at GIRDLE_SITES, world [N]
    parameters: dict          # the human FMU's parameters of the scenario
    analysed: np.ndarray      # indices of the analysed samples


def task(name: str, every: float) -> Task:
    """Run the shipped scenario NAME and collect its motion and loads."""
    from master import run_file
    from master.paper import opensim_comparison, static_optimization
    from master.paper.human_plant import HumanPlant

    result = run_file(REPO / "scenarios" / f"{name}.yaml")
    if not result.completed:
        raise RuntimeError(f"{name}: {result.message}")
    time = result.frame["time"].to_numpy()
    q, qd = result.vector("human.q_H"), result.vector("human.qd_H")
    parameters = opensim_comparison.human_parameters(name)
    plant = HumanPlant(parameters)
    phase = time / every
    analysed = np.flatnonzero(np.abs(phase - np.round(phase)) < 1e-6)
    return Task(name, time, q, qd, np.gradient(qd, time, axis=0), static_optimization.hand_wrench(result),
                plant.girdle_forces(q, qd), parameters, analysed)


# ---- DAS4 in OpenSim ----------------------------------------------------------------------------------

def _mapping(path: Path) -> list[dict]:
    with open(path, newline="") as handle:
        return list(csv.DictReader(line for line in handle if not line.startswith("#")))


def _site_points() -> dict:
    """The human model's sites in their OpenSim body frames [m]."""
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(HERE / "resources" / "human.xml"))
    names = [s for s, _ in GIRDLE_SITES] + ["hand_grip"]
    points = {}
    for name in names:
        site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)
        points[name] = C.T @ m.site_pos[site]
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, m.site_quat[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "hand_grip")])
    points["hand_grip_axes"] = C.T @ rotation.reshape(3, 3)   # the grip frame's axes in the palm frame
    return points


def _quiet(opensim) -> None:
    """OpenSim's errors only, and no opensim.log in the working folder."""
    opensim.Logger.setLevelString("error")
    opensim.Logger.removeFileSink()


def das4_model(osim: Path, mapping: Path, parameters: dict, reserve_torque: float, lumped: bool = False,
               passive: bool = False):
    """DAS4 set up for the task (see the module's docstring). lumped: only each element's
    representative, named as the element and with the element's parameters in the human model
    (F_max of its group, l_opt, l_slack, pennation, v_max): the model's lumping done in OpenSim, to
    tell the effect of the lumping from that of the rest of the model. passive: each muscle's passive
    fibre force as a path force beside it (add_passive_forces)."""
    import opensim

    _quiet(opensim)
    model = opensim.Model(str(osim))
    rows = _mapping(mapping)
    kept = {row["representative"] if lumped else name for row in rows for name in row["sources"].split()}
    forces = model.updForceSet()
    for i in reversed(range(forces.getSize())):
        if opensim.Muscle.safeDownCast(forces.get(i)) and forces.get(i).getName() not in kept:
            forces.remove(i)
    muscles = model.getMuscles()
    for row in rows:
        for source in (s for s in row["sources"].split() if s in kept):
            wraps = muscles.get(source).getGeometryPath().getWrapSet()
            for wrap in row["without_wraps"].split():
                names = [wraps.get(i).getWrapObjectName() for i in range(wraps.getSize())]
                if wrap in names:
                    wraps.remove(names.index(wrap))
    if lumped:
        _lump(model, rows)
    if passive:
        add_passive_forces(model)
    coordinates = model.updCoordinateSet()
    for i in range(coordinates.getSize()):
        coordinate = coordinates.get(i)
        if coordinate.getName().startswith(LOCKED_PREFIXES) and coordinate.getName() not in JOINTS:
            coordinate.setDefaultValue(0.0)
            coordinate.setDefaultLocked(True)
    for name in JOINTS:
        actuator = opensim.CoordinateActuator(name if name != "RC_x" else WRIST_FLEXION)
        actuator.setName(f"reserve_{name}")
        actuator.setOptimalForce(reserve_torque)
        actuator.setMinControl(-1e6)
        actuator.setMaxControl(1e6)
        model.addForce(actuator)
    _add_payload(model, parameters)
    model.finalizeConnections()
    return model


def _lump(model, rows: list[dict]) -> None:
    """Each element's representative takes the element's name and parameters (see das4_model)."""
    from master.paper.human_plant import HumanPlant

    plant = HumanPlant()
    p = plant.muscles
    for row in rows:
        i = plant.muscle_names.index(row["element"])
        muscle = model.getMuscles().get(row["representative"])
        muscle.setName(row["element"])
        muscle.setMaxIsometricForce(float(p.f_max[i]))
        muscle.setOptimalFiberLength(float(p.l_opt[i]))
        muscle.setTendonSlackLength(float(p.l_slack[i]))
        muscle.setPennationAngleAtOptimalFiberLength(float(p.pennation[i]))
        muscle.setMaxContractionVelocity(float(p.v_max[i]))


PASSIVE_SUFFIX = "_passive"   # the name of a muscle's passive path force: muscle + suffix
FIBRE_STEP = 0.0025           # [l_opt] between the knots of a passive path force's curve where f_P bends,
FLAT_STEP, FLAT_END = 0.02, 3.0   # beyond its last bend, where f_P is flat and only cos(alpha) changes,
FIBRE_END = 5.0               # and its last knot


def passive_curve(muscle) -> tuple[float, np.ndarray, np.ndarray]:
    """A muscle's passive fibre force along its tendon as a function of its musculotendon length
    with a rigid tendon, as knots of a Ligament's curve: the resting length L_0 [m] (where the
    fibres reach the length at which the muscle's passive curve leaves zero) and the knots (L / L_0,
    F / F_max). The fibres keep their thickness w = l_opt sin(alpha_opt) (Schutte1993Muscle_Deprecated's
    pennation), so at normalised fibre length l: L = l_slack + sqrt((l l_opt)^2 - w^2) and
    F = F_max f_P(l) cos(alpha), cos(alpha) = sqrt(1 - (w / (l l_opt))^2), f_P the muscle's own
    passive_force_length_curve evaluated by OpenSim."""
    import opensim

    curve = opensim.Function.safeDownCast(muscle.getPropertyByName("passive_force_length_curve").getValueAsObject())
    spline = opensim.SimmSpline.safeDownCast(curve)
    knots = [(spline.getX(i), spline.getY(i)) for i in range(spline.getSize())]
    first = next(i for i, (_, y) in enumerate(knots) if y > 0)
    onset = knots[first - 1][0]
    l_opt, l_slack = muscle.getOptimalFiberLength(), muscle.getTendonSlackLength()
    width = l_opt * np.sin(muscle.getPennationAngleAtOptimalFiberLength())
    bend = knots[-2][0] + 0.05
    fibre = np.unique(np.concatenate([np.arange(onset, bend, FIBRE_STEP), np.arange(bend, FLAT_END, FLAT_STEP),
                                      [x for x, _ in knots[first:-1]], [FIBRE_END]]))
    length = l_slack + np.sqrt((fibre * l_opt) ** 2 - width ** 2)
    force = np.array([curve.calcValue(opensim.Vector(1, float(l))) for l in fibre])
    force = force * np.sqrt(1.0 - (width / (fibre * l_opt)) ** 2)
    return float(length[0]), length / length[0], force


def add_passive_forces(model) -> None:
    """Beside each muscle, a Ligament on a copy of its path (wraps included) whose tension is the
    muscle's passive fibre force along the tendon with a rigid tendon (passive_curve): a force
    StaticOptimization does not override, so that its dynamics and JointReaction's carry the
    passive forces exocosim's static optimum carries. The fibres' parallel damping is left out."""
    import opensim

    muscles = model.getMuscles()
    for i in range(muscles.getSize()):
        muscle = muscles.get(i)
        resting, x, y = passive_curve(muscle)
        spline = opensim.SimmSpline()
        for a, b in zip(x, y):
            spline.addPoint(float(a), float(b))
        ligament = opensim.Ligament()
        ligament.setName(muscle.getName() + PASSIVE_SUFFIX)
        ligament.set_path(muscle.getPath())
        ligament.set_resting_length(resting)
        ligament.set_pcsa_force(muscle.getMaxIsometricForce())
        ligament.setForceLengthCurve(spline)
        model.addForce(ligament)


def passive_tensions(model, state, names: list[str]) -> np.ndarray:
    """The tensions of the muscles' passive path forces in a realized state [N]."""
    import opensim

    forces = model.getForceSet()
    return np.array([opensim.Ligament.safeDownCast(forces.get(name + PASSIVE_SUFFIX)).getTension(state)
                     for name in names])


PASSIVE_TOLERANCE = 1e-3   # [F_max]: a passive path force against its muscle's passive force
CHECK_EVERY = 1.0          # [s] between the postures of the check
RIGID = 1000.0             # the tendon's stiffness factor that makes OpenSim's muscle's tendon rigid


def rigid_tendons(model) -> None:
    """Each muscle's tendon force-length curve RIGID times as stiff (its strains divided by RIGID), so
    that OpenSim's own equilibrium of the muscle is that with a rigid tendon."""
    import opensim

    muscles = model.getMuscles()
    for i in range(muscles.getSize()):
        curve = muscles.get(i).updPropertyByName("tendon_force_length_curve")
        spline = opensim.SimmSpline.safeDownCast(opensim.Function.safeDownCast(curve.getValueAsObject()))
        stiff = opensim.SimmSpline()
        for k in range(spline.getSize()):
            stiff.addPoint(spline.getX(k) / RIGID, spline.getY(k))
        curve.setValueAsObject(stiff)


def _pose(model, state, q: np.ndarray) -> None:
    """DAS4's coordinates at the human model's 12 joint angles q, the midcarpal coordinate at the
    share of the wrist flexion DAS4's coupler gives it."""
    coordinates = model.getCoordinateSet()
    for joint, value in zip(JOINTS, q):
        coordinates.get(WRIST_FLEXION if joint == "RC_x" else joint).setValue(state, float(value), False)
    coordinates.get(MIDCARPAL).setValue(state, MIDCARPAL_RATIO * float(q[JOINTS.index("RC_x")]), False)


def _equilibrium_passive(model, state, q: np.ndarray, muscles: list[str]) -> np.ndarray:
    """OpenSim's own passive fibre force along the tendon of each muscle, in equilibrium at
    activation 0 at the posture q [N]."""
    _pose(model, state, q)
    for name in muscles:
        model.getMuscles().get(name).setActivation(state, 0.0)
    model.equilibrateMuscles(state)
    model.realizeDynamics(state)
    return np.array([model.getMuscles().get(name).getPassiveFiberForceAlongTendon(state) for name in muscles])


def check_passive(name: str, osim: Path, mapping: Path, folder: Path) -> bool:
    """The passive path forces (add_passive_forces) against OpenSim's own muscles in equilibrium at
    activation 0 with a rigid tendon (rigid_tendons), at the committed reference's postures every
    CHECK_EVERY seconds; prints the largest difference and, for scale, the muscles' passive force with
    DAS4's own compliant tendons. True where every muscle is within PASSIVE_TOLERANCE F_max."""
    from master.paper import opensim_comparison

    reference = opensim_comparison.load(name, folder)
    phase = reference.time / CHECK_EVERY
    postures = reference.q[np.abs(phase - np.round(phase)) < 1e-6]
    rigid = das4_model(osim, mapping, {}, 1.0, passive=True)
    rigid_tendons(rigid)
    muscles = [rigid.getMuscles().get(i).getName() for i in range(rigid.getMuscles().getSize())]
    fmax = np.array([rigid.getMuscles().get(m).getMaxIsometricForce() for m in muscles])
    _, tension = passive_along(rigid, postures, muscles)
    state = rigid.initSystem()
    muscle = np.array([_equilibrium_passive(rigid, state, q, muscles) for q in postures])
    compliant = das4_model(osim, mapping, {}, 1.0)
    state = compliant.initSystem()
    own = np.array([_equilibrium_passive(compliant, state, q, muscles) for q in postures])
    error = np.abs(tension - muscle) / fmax
    worst = np.unravel_index(np.argmax(error), error.shape)
    print(f"{name}: {len(postures)} postures x {len(muscles)} muscles: passive path force against OpenSim's muscle "
          f"with a rigid tendon: largest difference {error.max():.1e} F_max ({muscles[worst[1]]}, "
          f"{np.abs(tension - muscle)[worst]:.3f} N), summed passive force {tension.sum(axis=1).min():.0f}-"
          f"{tension.sum(axis=1).max():.0f} N (OpenSim's muscles {muscle.sum(axis=1).min():.0f}-"
          f"{muscle.sum(axis=1).max():.0f} N; with DAS4's compliant tendons {own.sum(axis=1).min():.0f}-"
          f"{own.sum(axis=1).max():.0f} N)")
    return bool(error.max() <= PASSIVE_TOLERANCE)


def _add_payload(model, parameters: dict) -> None:
    """The drill as a body welded to the palm: the human FMU's payload (mass, inertia about its centre
    in the grip frame, centre offset from the grip point in the grip frame)."""
    import opensim

    mass = float(parameters.get("payload_mass", 0.0))
    if mass <= 0:
        return
    points = _site_points()
    axes = points["hand_grip_axes"]
    centre = points["hand_grip"] + axes @ np.asarray(parameters.get("payload_offset", [0, 0, 0]), float)
    inertia = axes @ np.diag(np.asarray(parameters.get("payload_inertia", [0, 0, 0]), float)) @ axes.T
    body = opensim.Body("payload", mass, opensim.Vec3(0.0),
                        opensim.Inertia(inertia[0, 0], inertia[1, 1], inertia[2, 2],
                                        inertia[0, 1], inertia[0, 2], inertia[1, 2]))
    model.addBody(body)
    palm = model.getBodySet().get(HAND_BODY)
    model.addJoint(opensim.WeldJoint("payload_weld", palm, opensim.Vec3(*centre), opensim.Vec3(0.0),
                                     body, opensim.Vec3(0.0), opensim.Vec3(0.0)))


def _write_storage(path: Path, time: np.ndarray, columns: dict, name: str, in_degrees: bool = False) -> None:
    """An OpenSim .mot/.sto file of the columns."""
    labels = list(columns)
    data = np.column_stack([time] + [columns[k] for k in labels])
    with open(path, "w") as handle:
        handle.write(f"{name}\nversion=1\nnRows={len(time)}\nnColumns={len(labels) + 1}\n"
                     f"inDegrees={'yes' if in_degrees else 'no'}\nendheader\n")
        handle.write("\t".join(["time"] + labels) + "\n")
        for row in data:
            handle.write("\t".join(f"{v:.12g}" for v in row) + "\n")


def _motion_columns(job: Task) -> dict:
    """The coordinates of the motion file: the 12 joints, and DAS4's midcarpal coordinate at half the
    wrist flexion as its CoordinateCouplerConstraint gives it (OpenSim's tools take a coordinate the
    file leaves out at its default, which would bend the midcarpal joint away from the wrist's pose)."""
    columns = {}
    for j, name in enumerate(JOINTS):
        columns[WRIST_FLEXION if name == "RC_x" else name] = job.q[:, j]
    columns[MIDCARPAL] = MIDCARPAL_RATIO * job.q[:, JOINTS.index("RC_x")]
    return columns


def _external_loads(job: Task, folder: Path) -> Path:
    """The external loads file (and its data) of the hand wrench and the girdle's forces."""
    import opensim

    points = _site_points()
    columns = {}
    loads = opensim.ExternalLoads()
    entries = [("hand", HAND_BODY, points["hand_grip"], job.wrench[:, :3], job.wrench[:, 3:])]
    entries += [(site, body, points[site], job.girdle[:, k], None) for k, (site, body) in enumerate(GIRDLE_SITES)]
    for name, body, point, force, moment in entries:
        force_os = force @ C        # C^T f of each row: world -> OpenSim ground
        for axis, label in enumerate("xyz"):
            columns[f"{name}_v{label}"] = force_os[:, axis]
            columns[f"{name}_p{label}"] = np.full(len(job.time), point[axis])
            if moment is not None:
                columns[f"{name}_m{label}"] = (moment @ C)[:, axis]
        load = opensim.ExternalForce()
        load.setName(name)
        load.set_applied_to_body(body)
        load.set_force_expressed_in_body("ground")
        load.set_point_expressed_in_body(body)
        load.set_force_identifier(f"{name}_v")
        load.set_point_identifier(f"{name}_p")
        if moment is not None:
            load.set_torque_identifier(f"{name}_m")
        loads.cloneAndAppend(load)
    data = folder / "external_loads.mot"
    _write_storage(data, job.time, columns, "external_loads")
    loads.setDataFileName(str(data))
    xml = folder / "external_loads.xml"
    loads.printToXML(str(xml))
    return xml


def _analyze(job: Task, folder: Path, analysis, model: str, name: str | None = None) -> None:
    """Run one analysis over the task's motion with AnalyzeTool, from a setup file as OpenSim's own
    tools read it (the model, motion and external loads of the folder)."""
    import opensim

    name = name or model
    tool = opensim.AnalyzeTool()
    tool.setName(name)
    tool.setModelFilename(str(folder / f"{model}.osim"))
    tool.setResultsDir(str(folder))
    tool.setCoordinatesFileName(str(folder / "motion.mot"))
    tool.setExternalLoadsFileName(str(folder / "external_loads.xml"))
    tool.setLowpassCutoffFrequency(-1)
    tool.setInitialTime(float(job.time[0]))
    tool.setFinalTime(float(job.time[-1]))
    tool.setReplaceForceSet(False)
    tool.updAnalysisSet().cloneAndAppend(analysis)
    setup = folder / f"{name}_setup.xml"
    tool.printToXML(str(setup))
    if not opensim.AnalyzeTool(str(setup)).run():
        raise RuntimeError(f"{job.name}: OpenSim's {name} failed")


def _read_storage(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path) as handle:
        lines = handle.read().splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == "endheader") + 1
    labels = lines[start].split("\t")
    return labels, np.array([[float(v) for v in line.split("\t")] for line in lines[start + 1:] if line.strip()])


def _at(labels: list[str], data: np.ndarray, times: np.ndarray, columns: list[str]) -> np.ndarray:
    """The columns of a storage at the given times (its nearest rows)."""
    rows = [int(np.argmin(np.abs(data[:, 0] - t))) for t in times]
    if np.max(np.abs(data[rows, 0] - times)) > 1e-6:
        raise RuntimeError("OpenSim's output misses analysed samples")
    return data[np.ix_(rows, [labels.index(c) for c in columns])]


def _static_optimum(job: Task, folder: Path, model, name: str, reserve_torque: float) -> tuple:
    """OpenSim's StaticOptimization of the model (written to folder/NAME.osim) over the task: the
    muscles' names, their activations, the reserve torques at the analysed samples [N m] and whether
    OpenSim's optimizer found no solution there (its warning; the activations are then its last
    iterate)."""
    import opensim

    model.printToXML(str(folder / f"{name}.osim"))
    muscles = [model.getMuscles().get(i).getName() for i in range(model.getMuscles().getSize())]
    so = opensim.StaticOptimization()
    so.setName("so")
    so.setStepInterval(_step(job))
    so.setUseMusclePhysiology(True)
    so.setActivationExponent(2)
    so.setConvergenceCriterion(1e-8)
    so.setMaxIterations(1000)
    log = folder / f"{name}_so.log"
    opensim.Logger.setLevelString("warn")
    opensim.Logger.addFileSink(str(log))
    try:
        _analyze(job, folder, so, name)
    finally:
        opensim.Logger.removeFileSink()
        opensim.Logger.setLevelString("error")
    labels, activation = _read_storage(folder / f"{name}_so_activation.sto")
    times = job.time[job.analysed]
    reserve = _at(labels, activation, times, [f"reserve_{j}" for j in JOINTS]) * reserve_torque
    failed = [float(t) for t in re.findall(r"could not find a solution at time = ([0-9]+(?:\.[0-9]+)?)",
                                           log.read_text())]
    unsolved = np.array([any(abs(t - f) < 1e-6 for f in failed) for t in times])
    return muscles, _at(labels, activation, times, muscles), reserve, unsolved


def _step(job: Task) -> int:
    """AnalyzeTool's steps (rows of the motion) between analysed samples."""
    return int(job.analysed[1] - job.analysed[0]) if job.analysed.size > 1 else 1


def _gh_reaction(job: Task, folder: Path, name: str) -> np.ndarray:
    """OpenSim's JointReaction from the static optimum NAME's forces: the force of the scapula on the
    humerus at the analysed samples, in OpenSim's ground (samples x 3) [N]."""
    import opensim

    jr = opensim.JointReaction()
    jr.setName("jr")
    jr.setStepInterval(_step(job))
    jr.setForcesFileName(str(folder / f"{name}_so_force.sto"))
    for setter, value in ((jr.setJointNames, GH_JOINT), (jr.setOnBody, "child"), (jr.setInFrame, "ground")):
        values = opensim.ArrayStr()
        values.append(value)
        setter(values)
    _analyze(job, folder, jr, name, f"{name}_jr")
    labels, reaction = _read_storage(folder / f"{name}_jr_jr_ReactionLoads.sto")
    return _at(labels, reaction, job.time[job.analysed],
               [f"{GH_JOINT}_on_humerus_r_in_ground_f{a}" for a in "xyz"])


def analyse(job: Task, osim: Path, mapping: Path, reserve_torque: float, passive: bool = False) -> dict:
    """OpenSim's static optimum of DAS4 (activations, reserves, GH force) and of DAS4 lumped into the
    model's elements (activations) at the task's analysed samples, and OpenSim's inverse dynamics;
    passive: with the muscles' passive fibre forces as path forces (add_passive_forces), whose
    tensions and paths' lengths at the samples the result holds too."""
    import opensim

    _quiet(opensim)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        model = _prepare(job, folder, osim, mapping, reserve_torque, passive)
        muscles, u, reserve, unsolved = _static_optimum(job, folder, model, "das4", reserve_torque)
        gh = _gh_reaction(job, folder, "das4")
        if passive:   # the inverse dynamics without the passive path forces too
            das4_model(osim, mapping, job.parameters, reserve_torque).printToXML(str(folder / "das4.osim"))
        tau = _inverse_dynamics(job, folder, job.time[job.analysed])
        lumped = das4_model(osim, mapping, job.parameters, reserve_torque, lumped=True, passive=passive)
        elements, u_lumped, _, unsolved_lumped = _static_optimum(job, folder, lumped, "lumped", reserve_torque)
    fmax = [model.getMuscles().get(i).getMaxIsometricForce() for i in range(len(muscles))]
    result = {"muscles": muscles, "fmax": fmax, "u": u, "reserve": reserve, "gh": gh @ C.T, "tau": tau,
              "elements": elements, "u_lumped": u_lumped, "unsolved": unsolved, "unsolved_lumped": unsolved_lumped}
    if passive:
        result["length"], result["passive"] = passive_along(model, job.q[job.analysed], muscles)
    return result


def passive_along(model, q: np.ndarray, muscles: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """The muscles' musculotendon lengths [m] and the tensions of their passive path forces [N] at the
    postures q (samples x 12) of a model with passive path forces (samples x muscles each)."""
    state = model.initSystem()
    lengths, tensions = [], []
    for posture in q:
        _pose(model, state, posture)
        model.realizeDynamics(state)
        lengths.append([model.getMuscles().get(name).getLength(state) for name in muscles])
        tensions.append(passive_tensions(model, state, muscles))
    return np.array(lengths), np.array(tensions)


def _prepare(job: Task, folder: Path, osim: Path, mapping: Path, reserve_torque: float, passive: bool = False):
    """The motion and external loads files of the task in folder; DAS4 set up for it (das4_model)."""
    _write_storage(folder / "motion.mot", job.time, _motion_columns(job), "motion")
    _external_loads(job, folder)
    return das4_model(osim, mapping, job.parameters, reserve_torque, passive=passive)


def inverse_dynamics(job: Task, osim: Path, mapping: Path) -> np.ndarray:
    """OpenSim's inverse dynamics of DAS4 posed for the task, without muscles and reserves, at the
    analysed samples (samples x 12) [N m]."""
    import opensim

    from master.paper.static_optimization import RESERVE_TORQUE

    _quiet(opensim)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        _prepare(job, folder, osim, mapping, RESERVE_TORQUE).printToXML(str(folder / "das4.osim"))
        return _inverse_dynamics(job, folder, job.time[job.analysed])


def _inverse_dynamics(job: Task, folder: Path, times: np.ndarray) -> np.ndarray:
    """OpenSim's inverse dynamics of the task without the muscles and reserves: the joint torques the
    muscles must make (samples x 12) [N m], to check that both models carry the same loads."""
    import opensim

    tool = opensim.InverseDynamicsTool()
    tool.setName("id")
    tool.setModelFileName(str(folder / "das4.osim"))
    tool.setCoordinatesFileName(str(folder / "motion.mot"))
    tool.setExternalLoadsFileName(str(folder / "external_loads.xml"))
    tool.setLowpassCutoffFrequency(-1)
    excluded = opensim.ArrayStr()
    for group in ("Muscles", "Actuators"):
        excluded.append(group)
    tool.setExcludedForces(excluded)
    tool.setResultsDir(str(folder))
    tool.setOutputGenForceFileName("id.sto")
    tool.setStartTime(float(job.time[0]))
    tool.setEndTime(float(job.time[-1]))
    setup = folder / "id_setup.xml"
    tool.printToXML(str(setup))
    if not opensim.InverseDynamicsTool(str(setup)).run():
        raise RuntimeError(f"{job.name}: OpenSim's inverse dynamics failed")
    labels, data = _read_storage(folder / "id.sto")
    return _at(labels, data, times, [f"{WRIST_FLEXION}_force" if j == "RC_x" else f"{j}_moment" for j in JOINTS])


def load_difference(job: Task, tau_opensim: np.ndarray) -> np.ndarray:
    """Per analysed sample and joint: exocosim's required muscle torque (master/paper/human_plant.py)
    minus OpenSim's inverse dynamics [N m]."""
    from master.paper.human_plant import HumanPlant

    k = job.analysed
    plant = HumanPlant(job.parameters)
    return plant.along(job.q[k], job.qd[k], job.qdd[k], job.wrench[k]).tau_required - tau_opensim


def write(job: Task, reference: dict, path: Path) -> None:
    """The task's inputs and OpenSim's results at the analysed samples (with the passive path forces:
    each muscle's musculotendon length and passive force too)."""
    k = job.analysed
    columns = {"time": job.time[k]}
    for name, values in (("q", job.q), ("qd", job.qd), ("qdd", job.qdd)):
        columns.update({f"{name}.{j}": values[k, i] for i, j in enumerate(JOINTS)})
    columns.update({f"wrench.{i + 1}": job.wrench[k, i] for i in range(6)})
    columns.update({f"gh.{a}": reference["gh"][:, i] for i, a in enumerate("xyz")})
    columns.update({f"reserve.{j}": reference["reserve"][:, i] for i, j in enumerate(JOINTS)})
    columns.update({name: reference[name].astype(float) for name in ("unsolved", "unsolved_lumped")})
    columns.update({f"u.{m}": reference["u"][:, i] for i, m in enumerate(reference["muscles"])})
    columns.update({f"u_lumped.{m}": reference["u_lumped"][:, i] for i, m in enumerate(reference["elements"])})
    for name in ("length", "passive"):
        if name in reference:
            columns.update({f"{name}.{m}": reference[name][:, i] for i, m in enumerate(reference["muscles"])})
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as handle:
        handle.write(f"# OpenSim 4.6 StaticOptimization and JointReaction on DAS4 for scenarios/{job.name}.yaml; "
                     "written by fmu_sources/human/opensim_static_optimization.py, do not edit. q [rad], "
                     "qd [rad/s], qdd [rad/s^2], wrench on the hand at H_c (world; N, N m), gh: force of the "
                     "scapula on the humerus (world; N), reserve [N m], u: activation of each DAS4 muscle, "
                     "u_lumped: of each element of DAS4 lumped into the human model's elements, unsolved "
                     "(unsolved_lumped): 1 where OpenSim's optimizer found no solution (of u, u_lumped)"
                     + ("; with each muscle's passive fibre force as a path force (--passive): length: its "
                        "musculotendon length [m], passive: that force [N]" if "passive" in reference else "")
                     + ".\n")
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(list(columns))
        for row in np.column_stack(list(columns.values())):
            writer.writerow([f"{v:.6g}" for v in row])


def write_muscles(reference: dict, mapping: Path, path: Path) -> None:
    """The DAS4 muscles of the reference, the element each belongs to and its F_max."""
    element = {source: row["element"] for row in _mapping(mapping) for source in row["sources"].split()}
    with open(path, "w", newline="") as handle:
        handle.write("# The DAS4 muscles of OpenSim's static optimum (das4_v4.osim): the human model's element "
                     "each is a source of (muscle_mapping.csv) and its max_isometric_force [N]; written by "
                     "fmu_sources/human/opensim_static_optimization.py, do not edit.\n")
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["muscle", "element", "fmax"])
        for name, fmax in zip(reference["muscles"], reference["fmax"]):
            writer.writerow([name, element[name], f"{fmax:.6g}"])


SHOULDER_MUSCLES = ("delt_clav_1", "delt_clav_2", "delt_clav_3", "delt_clav_4", "delt_scap_9", "delt_scap10",
                    "delt_scap11", "supra_3", "infra_3", "infra_5", "ter_min_3", "coracobr_1")
GH_COORDINATES = ("GH_y", "GH_z", "GH_yy")


def print_moment_arms(name: str, osim: Path, folder: Path) -> None:
    """DAS4's glenohumeral moment arms of the deltoid and the muscles that share its work, at the
    first analysed sample of a committed reference, beside the GH torques the task requires there
    (exocosim's inverse dynamics) and OpenSim's activation: the numbers of docs/human_model.md."""
    import opensim

    from master.paper import opensim_comparison
    from master.paper.human_plant import HumanPlant

    reference = opensim_comparison.load(name, folder)
    q = reference.q[0]
    plant = HumanPlant(opensim_comparison.human_parameters(name))
    tau = plant.at(q, reference.qd[0], reference.qdd[0], reference.wrench[0]).tau_required
    required = tau[[JOINTS.index(c) for c in GH_COORDINATES]]
    _quiet(opensim)
    model = opensim.Model(str(osim))
    state = model.initSystem()
    _pose(model, state, q)
    coordinates = model.getCoordinateSet()
    model.realizePosition(state)
    print(f"{name}, t = {reference.time[0]:g} s: required GH torque "
          + ", ".join(f"{c} {t:.1f}" for c, t in zip(GH_COORDINATES, required)) + " N m")
    for muscle_name in SHOULDER_MUSCLES:
        muscle = model.getMuscles().get(muscle_name)
        arms = np.array([muscle.computeMomentArm(state, coordinates.get(c)) for c in GH_COORDINATES])
        cosine = arms @ required / (np.linalg.norm(arms) * np.linalg.norm(required))
        u = reference.u[0, reference.muscles.index(muscle_name)]
        print(f"  {muscle_name:12s} r [mm] " + " ".join(f"{1000 * a:6.1f}" for a in arms)
              + f"   cos(r, tau) {cosine:5.2f}   u (OpenSim) {u:.3f}")


def main(argv: list | None = None) -> int:
    import argparse

    from master.paper.static_optimization import RESERVE_TORQUE

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--osim", type=Path, default=convert_osim.DEFAULT_OSIM, help="DAS4 OpenSim model")
    parser.add_argument("--mapping", type=Path, default=HERE / "muscle_mapping.csv", help="muscle mapping table")
    parser.add_argument("--out", type=Path, default=OUT_DIR, help="folder of the CSV files")
    parser.add_argument("--every", type=float, default=EVERY, help="seconds between analysed samples")
    parser.add_argument("--scenario", action="append", choices=SCENARIOS,
                        help="only this scenario (repeatable; default: both)")
    parser.add_argument("--moment-arms", action="store_true",
                        help="print DAS4's GH moment arms at the committed references' postures instead")
    parser.add_argument("--passive", action="store_true",
                        help="with the muscles' passive fibre forces as path forces (writes NAME_passive.csv)")
    parser.add_argument("--check-passive", action="store_true",
                        help="check the passive path forces against OpenSim's own muscles instead")
    args = parser.parse_args(argv)
    for path in (args.osim, args.mapping):
        if not path.is_file():
            print(f"error: {path} not found", file=sys.stderr)
            return 2
    if args.every <= 0:
        print("error: --every must be positive", file=sys.stderr)
        return 2
    try:
        import opensim  # noqa: F401  (the test extra)
    except ImportError:
        print("error: the opensim package is not installed (pip install opensim==4.6)", file=sys.stderr)
        return 2
    if args.moment_arms:
        for name in args.scenario or SCENARIOS:
            print_moment_arms(name, args.osim, args.out)
        return 0
    if args.check_passive:
        checks = [check_passive(name, args.osim, args.mapping, args.out) for name in args.scenario or SCENARIOS]
        return 0 if all(checks) else 1
    for name in args.scenario or SCENARIOS:
        start = time.perf_counter()
        job = task(name, args.every)
        reference = analyse(job, args.osim, args.mapping, RESERVE_TORQUE, args.passive)
        finite = np.isfinite(reference["u"]).all(axis=1) & np.isfinite(reference["gh"]).all(axis=1)
        if not finite.all():
            print(f"{name}: OpenSim gives non-finite values at t = "
                  + ", ".join(f"{t:g}" for t in job.time[job.analysed][~finite]) + " s", file=sys.stderr)
            if not args.passive or not finite.any():
                return 1
            # where OpenSim's optimizer gives up with the passive forces: kept as samples without a solution
            reference["unsolved"] = reference["unsolved"] | ~finite
        path = args.out / f"{name}{PASSIVE_SUFFIX if args.passive else ''}.csv"
        write(job, reference, path)
        write_muscles(reference, args.mapping, args.out / "muscles.csv")
        difference = np.abs(load_difference(job, reference["tau"]))
        print(f"{name}: {job.analysed.size} samples, largest reserve {np.abs(reference['reserve']).max():.2g} "
              f"N m; required torques of exocosim and OpenSim differ by {np.median(difference):.3f} N m "
              f"(median), {difference.max():.2f} N m (largest, {JOINTS[int(np.argmax(difference.max(axis=0)))]}); "
              f"wrote {path} in {time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
