"""exoskeleton.fmu: the 3rd Arm of eq. (1)-(2) checked against physical facts and independent
computations (the published MDH table, MuJoCo's own inverse dynamics, finite-difference virtual
work, energy balance)."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

SOURCE = Path(__file__).resolve().parents[2] / "fmu_sources" / "exoskeleton"
MODEL_FILE = SOURCE / "resources" / "exoskeleton.xml"
S = np.array([0, 1, 1, 1, 1, 0.0])  # motor-driven joints q2..q5 (eq. 2)


def load_make_model():
    spec = importlib.util.spec_from_file_location("make_model", SOURCE / "make_model.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


make_model = load_make_model()
DEFAULTS = make_model.parameter_defaults()
Q_NOMINAL = np.array(DEFAULTS["q_E0"])
RANGE = mujoco.MjModel.from_xml_path(str(MODEL_FILE)).jnt_range.copy()


def start(fmu, **params):
    """(Re)start the instance with the given parameters (by base name) and initialize it."""
    fmu.slave.reset()
    fmu.time = 0.0
    for name, value in params.items():
        fmu[name] = value
    return fmu.initialize()


@pytest.fixture
def exo(open_fmu):
    return open_fmu("exoskeleton")


def run(fmu, duration, h=0.01, record=("q_E",)):
    """Step for `duration` with communication step h; the recorded outputs after every step."""
    rows = []
    for _ in range(int(round(duration / h))):
        fmu.step(h)
        rows.append(np.concatenate([np.atleast_1d(fmu[name]) for name in record]))
    return np.array(rows)


def random_postures(rng, n, margin=0.15):
    """Postures inside the joint ranges, at least `margin` rad from every limit."""
    return rng.uniform(RANGE[:, 0] + margin, RANGE[:, 1] - margin, size=(n, 6))


def rotation(pose) -> Rotation:
    w, x, y, z = pose[3:7]
    return Rotation.from_quat([x, y, z, w])


# ---- the model file ---------------------------------------------------------------------------


def test_model_file_is_generated_from_the_declared_defaults():
    assert MODEL_FILE.read_text() == make_model.mjcf(DEFAULTS), \
        "run python fmu_sources/exoskeleton/make_model.py"


def mdh_tool_frame(q):
    """World pose of the tool frame from the published MDH table (Khalil-Kleinfinger), base at the
    default base_pose: T_j = Rx(alpha) Tx(a) Rz(theta + q) Tz(d); frame 6 rigid; l19 along z7."""
    table = [(0, 0, -math.pi / 2, 0.1010), (-math.pi / 2, 0, math.pi / 2, 0.1480),
             (math.pi / 2, 0, 0, 0.0480), (0, 0.2574, 0, 0), (0, 0.0430, 0, 0),
             (0, 0.0430, math.pi / 2, 0), (math.pi / 2, 0, 0, 0.2658)]
    angles = [q[0], q[1], q[2], q[3], q[4], 0.0, q[5]]

    def transform(R, p):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, p
        return T

    T = transform(rotation(DEFAULTS["base_pose"]).as_matrix(), DEFAULTS["base_pose"][:3])
    for (alpha, a, theta, d), qj in zip(table, angles):
        T = T @ transform(Rotation.from_euler("x", alpha).as_matrix(), [a, 0, 0])
        T = T @ transform(Rotation.from_euler("z", theta + qj).as_matrix(), [0, 0, d])
    T = T @ transform(np.eye(3), [0, 0, 0.05])
    z7, x7, y7 = T[:3, 2], T[:3, 0], T[:3, 1]
    return T[:3, 3], np.column_stack([z7, x7, y7])  # tool axes: x distal along z7, y = x7, z = y7


def test_handle_and_tool_tip_follow_the_mdh_table(exo):
    for q in random_postures(np.random.default_rng(2), 5, margin=0.0):
        start(exo, q_E0=q, mode=1)
        position, axes = mdh_tool_frame(q)
        handle, tool = exo["handle_pose"], exo["tool_pose"]
        np.testing.assert_allclose(handle[:3], position, atol=1e-12)
        np.testing.assert_allclose(rotation(handle).as_matrix(), axes, atol=1e-12)
        tip = position + axes @ np.array(DEFAULTS["tool_tip_offset"])
        np.testing.assert_allclose(tool[:3], tip, atol=1e-12)


# ---- gravity compensation (eq. 2) ---------------------------------------------------------------


def mujoco_gravity_and_spring(q, payload_mass, spring_stiffness):
    """g_E and tau_s from MuJoCo's recursive Newton-Euler (qfrc_bias at rest) and passive forces,
    on the model file with the payload mass and spring stiffness replaced."""
    m = mujoco.MjModel.from_xml_path(str(MODEL_FILE))
    m.body_mass[m.body("tool").id] = payload_mass
    m.tendon_stiffness[m.tendon("spring").id] = spring_stiffness
    d = mujoco.MjData(m)
    d.qpos[:] = q
    mujoco.mj_forward(m, d)
    return d.qfrc_bias.copy(), -d.qfrc_spring.copy()


@pytest.mark.parametrize("mass_estimate, stiffness_estimate", [(4.2, 3500.0), (2.0, 5000.0)])
def test_motor_torques_are_eq2_from_the_estimates(exo, mass_estimate, stiffness_estimate):
    for q in random_postures(np.random.default_rng(3), 4):
        start(exo, q_E0=q, payload_mass_estimate=mass_estimate,
              spring_stiffness_estimate=stiffness_estimate)
        g_hat, tau_s_hat = mujoco_gravity_and_spring(q, mass_estimate, stiffness_estimate)
        np.testing.assert_allclose(exo["tau_m"], S * (tau_s_hat + g_hat), atol=1e-9)
        _, tau_s = mujoco_gravity_and_spring(q, DEFAULTS["payload_mass"],
                                             DEFAULTS["spring_stiffness"])
        np.testing.assert_allclose(exo["tau_s"], tau_s, atol=1e-9)


def test_gravity_compensation_holds_any_posture_for_2_s(exo):
    """Exact estimates, no external wrench: q2..q5 are held by the motors, q1 (vertical axis) and
    q6 (payload on its axis) feel no gravity; every joint drifts less than 1e-9 rad in 2 s."""
    for q in [Q_NOMINAL, *random_postures(np.random.default_rng(4), 3)]:
        start(exo, q_E0=q)
        drift = np.abs(run(exo, 2.0) - q).max()
        assert drift < 1e-9, f"posture {q}: drift {drift:.2e} rad"


def test_back_drivable_joints_move_only_when_gravity_acts_on_them(exo):
    """(Upright base and centred payload: both hold, see the test above.)"""
    tilt = Rotation.from_euler("x", 20, degrees=True).as_quat()[[3, 0, 1, 2]]
    start(exo, base_pose=[*DEFAULTS["base_pose"][:3], *tilt])  # q1's axis 20 deg off vertical
    q = run(exo, 1.0)
    assert abs(q[-1, 0] - Q_NOMINAL[0]) > 0.05
    start(exo, payload_offset=[0, 0.03, 0.03])  # payload off the q6 axis: gravity turns q6
    q = run(exo, 1.0)
    assert abs(q[-1, 5] - Q_NOMINAL[5]) > 0.05


def test_spring_is_a_crank_balancer_carrying_the_shoulder_at_the_nominal_posture(exo):
    """Zero-free-length spring between an anchor b from the q3 axis (angle beta ahead of up) and a
    crank point a along the upper arm: tau_s3 = -k a b sin(q3 + beta), whatever q1, q2 are."""
    k, a, b = DEFAULTS["spring_stiffness"], DEFAULTS["spring_crank"], DEFAULTS["spring_anchor"]
    beta = DEFAULTS["spring_angle"]
    for q in [Q_NOMINAL, *random_postures(np.random.default_rng(5), 3)]:
        start(exo, q_E0=q)
        expected = np.zeros(6)
        expected[2] = -k * a * b * math.sin(q[2] + beta)
        np.testing.assert_allclose(exo["tau_s"], expected, atol=1e-12)
    start(exo)
    # at the nominal drilling posture the motor of q3 adds less than 2 % of what the spring carries
    assert abs(exo["tau_m"][2]) < 0.02 * abs(exo["tau_s"][2])


# ---- passive dynamics --------------------------------------------------------------------------


def energy_error(exo, internal_step, **params):
    start(exo, mode=1, friction=np.zeros(6), limit_damping=0.0, internal_step=internal_step,
          **params)
    e0 = exo["energy"]
    record = run(exo, 0.5, record=("energy", "q_E"))
    return np.abs(record[:, 0] - e0).max(), record[:, 1:]


def test_controller_off_the_arm_falls_and_conserves_energy(exo):
    """Without friction the system (gravity, spring, elastic limits) is conservative: the energy
    error of MuJoCo's first-order integration shrinks in proportion to the step."""
    coarse, _ = energy_error(exo, 1e-3)
    fine, q = energy_error(exo, 1e-4)
    elbow = q[:, 3] + q[:, 4]
    assert Q_NOMINAL[3] + Q_NOMINAL[4] - elbow.min() > 1.0  # the forearm drops
    assert fine < 0.3  # J, while some 20 J go from potential to kinetic energy and back
    assert fine < 0.2 * coarse


def test_friction_only_dissipates(exo):
    start(exo, mode=1, internal_step=1e-4)
    energy = run(exo, 0.5, record=("energy",))[:, 0]
    assert np.all(np.diff(energy) < 1e-3) and energy[-1] < energy[0] - 1.0


# ---- wrenches at E_c and E_e --------------------------------------------------------------------


def finite_difference_jacobian(exo, pose_output, q, eps=1e-6):
    """6x6 Jacobian (linear; angular) of a pose output by central differences over q_E0."""
    J = np.zeros((6, 6))
    for j in range(6):
        poses = []
        for sign in (1, -1):
            dq = np.zeros(6)
            dq[j] = sign * eps
            start(exo, q_E0=q + dq)
            poses.append(exo[pose_output])
        J[:3, j] = (poses[0][:3] - poses[1][:3]) / (2 * eps)
        J[3:, j] = (rotation(poses[0]) * rotation(poses[1]).inv()).as_rotvec() / (2 * eps)
    return J


def joint_torque_response(exo, q, wrench_input, wrench, h=1e-4):
    """Joint torques measured from one step from rest: with gravity compensated and no friction,
    the velocity after the step is h M^-1 tau, so tau = M qd / h (M from the model file)."""
    start(exo, q_E0=q, friction=np.zeros(6), internal_step=h)
    exo[wrench_input] = wrench
    exo.step(h)
    m = mujoco.MjModel.from_xml_path(str(MODEL_FILE))
    d = mujoco.MjData(m)
    d.qpos[:] = q
    mujoco.mj_forward(m, d)
    M = np.zeros((6, 6))
    mujoco.mj_fullM(m, d, M)
    return M @ exo["qd_E"] / h


@pytest.mark.parametrize("wrench_input, pose_output", [("F_Ec", "handle_pose"),
                                                       ("F_Ee", "tool_pose")])
def test_a_wrench_produces_the_joint_torques_of_virtual_work(exo, wrench_input, pose_output):
    rng = np.random.default_rng(6)
    q = Q_NOMINAL + rng.uniform(-0.1, 0.1, 6)
    wrench = np.concatenate([rng.normal(0, 10, 3), rng.normal(0, 1, 3)])
    J = finite_difference_jacobian(exo, pose_output, q)
    measured = joint_torque_response(exo, q, wrench_input, wrench)
    np.testing.assert_allclose(measured, J.T @ wrench, rtol=1e-5, atol=1e-6)


def test_joint_limit_is_elastic_and_the_joint_returns_inside(exo):
    """q2 = 0 and the forearm horizontal: a vertical moment at the handle acts on q1 alone. With
    gravity and spring cancelled by the motors, the push's work tau (q1 - q1_0) is all that can
    go into kinetic and limit energy, so q1 penetrates its upper limit by at most d with
    1/2 k d^2 = tau (q_max - q1_0 + d). Released, the stop pushes it back inside."""
    q0 = np.array([0.6, 0.0, 0.4, 0.5, math.pi / 2 - 0.9, 0.0])
    k, tau = DEFAULTS["limit_stiffness"], 3.0
    start(exo, q_E0=q0)
    exo["F_Ec"] = [0, 0, 0, 0, 0, tau]
    pushed = run(exo, 0.5, h=0.001)
    depth = pushed[:, 0] - RANGE[0, 1]
    travel = RANGE[0, 1] - q0[0]
    bound = (tau + math.sqrt(tau**2 + 2 * k * tau * travel)) / k
    assert 0.2 * bound < depth.max() <= bound
    exo["F_Ec"] = np.zeros(6)
    released = run(exo, 3.0, h=0.001)  # the other joints, set moving by the push, drift on
    assert RANGE[0, 0] < released[-1, 0] < RANGE[0, 1]


# ---- initialization ----------------------------------------------------------------------------


def test_initial_ik_places_the_handle_at_a_reachable_pose(exo):
    """Targets made by forward kinematics are reachable with their orientation; the same
    positions with a turned orientation are reached in position, and the handle frame is turned
    onto the request (align_handle_frame) while ik_residual reports what the joints missed."""
    rng = np.random.default_rng(7)
    for q in random_postures(rng, 4, margin=0.3):
        start(exo, q_E0=q)
        reachable = exo["handle_pose"]
        turned = np.concatenate([reachable[:3], (rotation(reachable) * Rotation.from_rotvec(
            rng.normal(0, 0.3, 3))).as_quat()[[3, 0, 1, 2]]])
        for target, exact in ((reachable, True), (turned, False)):
            start(exo, init_from_handle_pose=True, handle_pose_init=target)
            handle = exo["handle_pose"]
            error_mm = 1e3 * np.linalg.norm(handle[:3] - target[:3])
            assert error_mm < 0.1
            assert exo["ik_residual"][0] == pytest.approx(error_mm, abs=1e-9)
            assert abs(np.dot(handle[3:], target[3:])) == pytest.approx(1, abs=1e-12)
            if exact:
                assert exo["ik_residual"][1] < 0.01  # deg

            start(exo, init_from_handle_pose=True, handle_pose_init=target, align_handle_frame=False)
            missed = (rotation(exo["handle_pose"]).inv() * rotation(target)).magnitude()
            assert exo["ik_residual"][1] == pytest.approx(math.degrees(missed), abs=1e-6)


def test_position_only_ik_reaches_the_position(exo):
    target = [0.33, -0.17, 0.05, 1, 0, 0, 0]
    start(exo, init_from_handle_pose=True, handle_pose_init=target, ik_orientation_weight=0.0)
    assert np.linalg.norm(exo["handle_pose"][:3] - target[:3]) < 1e-7


def test_unreachable_handle_pose_is_a_clear_error(exo):
    with pytest.raises(Exception):
        start(exo, init_from_handle_pose=True, handle_pose_init=[1.0, -0.2, 0.0, 1, 0, 0, 0])
    assert any("out of the exoskeleton's reach" in m for m in exo.messages)


@pytest.mark.parametrize("name, value, message", [
    ("base_pose", [0, 0, 0, 1, 1, 0, 0], "not a unit quaternion"),
    ("q_E0", [0, 0, 0, 2.0, 0, 0], "outside the joint range"),
    ("payload_inertia", [0.1, 0.01, 0.01], "not physical"),
])
def test_bad_parameters_are_clear_errors(exo, name, value, message):
    with pytest.raises(Exception):
        start(exo, **{name: value})
    assert any(message in m for m in exo.messages), exo.messages


def test_a_diverging_simulation_is_a_clear_error(exo):
    start(exo)
    exo["F_Ec"] = [1e12, 0, 0, 0, 0, 0]
    with pytest.raises(Exception):
        exo.step(0.01)
    assert any("diverged" in m for m in exo.messages)


# ---- FMU state -----------------------------------------------------------------------------------


def test_rollback_and_serialization_reproduce_a_moving_trajectory_bit_identically(exo, open_fmu):
    """Controller off and the handle frame turned at initialization: a state restored in the same
    instance or deserialized into a fresh, uninitialized one replays the trajectory exactly."""
    target = [0.36, -0.21, 0.02, *Rotation.from_euler("y", -40, degrees=True).as_quat()[[3, 0, 1, 2]]]
    start(exo, mode=1, init_from_handle_pose=True, handle_pose_init=target)
    record = ("q_E", "qd_E", "handle_pose", "tool_twist", "energy")
    run(exo, 0.05, h=0.005, record=record)
    state = exo.slave.getFMUstate()
    serialized = exo.slave.serializeFMUstate(state)
    t_saved = exo.time
    first = run(exo, 0.1, h=0.005, record=record)
    assert np.ptp(first[:, :6], axis=0).max() > 0.01  # it moves

    exo.slave.setFMUstate(state)
    exo.time = t_saved
    np.testing.assert_array_equal(run(exo, 0.1, h=0.005, record=record), first)

    fresh = open_fmu("exoskeleton")
    restored = fresh.slave.deSerializeFMUstate(serialized)
    fresh.slave.setFMUstate(restored)
    fresh.time = t_saved
    np.testing.assert_array_equal(run(fresh, 0.1, h=0.005, record=record), first)
    fresh.slave.freeFMUstate(restored)
    exo.slave.freeFMUstate(state)
