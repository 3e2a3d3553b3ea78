"""coupling.fmu: the virtual spring-damper of eq. (12)-(14) against independent computations."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

K_T = np.array([5000.0, 3000.0, 7000.0])
K_R = np.array([40.0, 60.0, 80.0])
D_T = np.array([50.0, 70.0, 90.0])
D_R = np.array([2.0, 3.0, 4.0])


def quat_wxyz(rotation: Rotation) -> np.ndarray:
    x, y, z, w = rotation.as_quat()
    return np.array([w, x, y, z])


def pose(p, rotation: Rotation) -> np.ndarray:
    return np.concatenate([p, quat_wxyz(rotation)])


def euler_rate_jacobian(phi) -> np.ndarray:
    """J_w of R = Rx(a) Ry(b) Rz(c) by finite differences of the rotation: w = J_w phi_dot."""
    J, eps = np.zeros((3, 3)), 1e-7
    R0 = Rotation.from_euler("XYZ", phi)
    for i in range(3):
        d = np.zeros(3)
        d[i] = eps
        # Angular velocity in the base (handle) frame: R_dot R^T.
        J[:, i] = (Rotation.from_euler("XYZ", phi + d) * R0.inv()).as_rotvec() / eps
    return J


def reference_wrench(p_H, R_H, p_E, R_E, tw_H, tw_E):
    """Eq. (13)-(14) in numpy: wrench on the human at H_c, world frame."""
    R_E_m = R_E.as_matrix()
    r_world = p_H - p_E
    r_local = R_E_m.T @ r_world
    r_rate = tw_H[:3] - tw_E[:3] - np.cross(tw_E[3:], r_world)
    f = -R_E_m @ (K_T * r_local) - R_E_m @ (D_T * (R_E_m.T @ r_rate))
    phi = (R_E.inv() * R_H).as_euler("XYZ")
    m_local = -np.linalg.solve(euler_rate_jacobian(phi).T, K_R * phi)
    w_rel = tw_H[3:] - tw_E[3:]
    m = R_E_m @ m_local - R_E_m @ (D_R * (R_E_m.T @ w_rel))
    return np.concatenate([f, m]), r_local, phi


@pytest.fixture
def coupling(open_fmu):
    fmu = open_fmu("coupling")
    fmu["k_t"], fmu["k_r"], fmu["d_t"], fmu["d_r"] = K_T, K_R, D_T, D_R
    return fmu.initialize()


def set_inputs(fmu, hand_pose, handle_pose, hand_twist=np.zeros(6), handle_twist=np.zeros(6)):
    fmu["hand_pose"], fmu["handle_pose"] = hand_pose, handle_pose
    fmu["hand_twist"], fmu["handle_twist"] = hand_twist, handle_twist


def random_configuration(rng):
    R_E = Rotation.random(random_state=rng)
    R_H = R_E * Rotation.from_rotvec(rng.normal(0, 0.3, 3))
    p_E = rng.normal(0, 0.3, 3)
    p_H = p_E + rng.normal(0, 0.01, 3)
    return p_H, R_H, p_E, R_E, rng.normal(0, 0.5, 6), rng.normal(0, 0.5, 6)


def test_wrench_matches_numpy_reference_for_random_poses(coupling):
    rng = np.random.default_rng(1)
    for _ in range(50):
        p_H, R_H, p_E, R_E, tw_H, tw_E = random_configuration(rng)
        set_inputs(coupling, pose(p_H, R_H), pose(p_E, R_E), tw_H, tw_E)
        expected, r_local, phi = reference_wrench(p_H, R_H, p_E, R_E, tw_H, tw_E)
        np.testing.assert_allclose(coupling["F_Hc"], expected, rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose(coupling["r"], r_local, atol=1e-12)
        np.testing.assert_allclose(coupling["phi"], phi, atol=1e-12)


def test_spring_wrench_is_the_negative_gradient_of_its_energy(coupling):
    """Force = -dV/dp_H and moment = -dV/dtheta_H (a small world rotation of the hand)."""
    rng = np.random.default_rng(2)
    p_H, R_H, p_E, R_E, _, _ = random_configuration(rng)

    def energy(p, R):
        set_inputs(coupling, pose(p, R), pose(p_E, R_E))
        return coupling["energy"]

    set_inputs(coupling, pose(p_H, R_H), pose(p_E, R_E))
    wrench = coupling["F_Hc"]
    eps = 1e-6
    for i in range(3):
        d = np.zeros(3)
        d[i] = eps
        dV_dp = (energy(p_H + d, R_H) - energy(p_H - d, R_H)) / (2 * eps)
        dV_dtheta = (energy(p_H, Rotation.from_rotvec(d) * R_H)
                     - energy(p_H, Rotation.from_rotvec(-d) * R_H)) / (2 * eps)
        assert wrench[i] == pytest.approx(-dV_dp, rel=1e-5, abs=1e-6)
        assert wrench[3 + i] == pytest.approx(-dV_dtheta, rel=1e-5, abs=1e-6)


def test_zero_offset_gives_zero_wrench(coupling):
    rng = np.random.default_rng(3)
    R = Rotation.random(random_state=rng)
    p = rng.normal(0, 0.3, 3)
    twist = rng.normal(0, 0.5, 6)
    set_inputs(coupling, pose(p, R), pose(p, R), twist, twist)
    assert np.abs(coupling["F_Hc"]).max() < 1e-9
    assert np.abs(coupling["F_Ec"]).max() < 1e-9
    assert coupling["energy"] == pytest.approx(0, abs=1e-15)


def test_wrenches_are_equal_and_opposite_about_a_common_point(coupling):
    rng = np.random.default_rng(4)
    for _ in range(20):
        p_H, R_H, p_E, R_E, tw_H, tw_E = random_configuration(rng)
        set_inputs(coupling, pose(p_H, R_H), pose(p_E, R_E), tw_H, tw_E)
        F_H, F_E = coupling["F_Hc"], coupling["F_Ec"]
        np.testing.assert_allclose(F_H[:3], -F_E[:3], atol=1e-12)
        # Moments about the world origin: the pair exerts no net moment (eq. 12).
        net = F_H[3:] + np.cross(p_H, F_H[:3]) + F_E[3:] + np.cross(p_E, F_E[:3])
        assert np.abs(net).max() < 1e-9 * (1 + np.abs(F_H).max())


def test_power_balance_of_spring_and_damper(coupling):
    """Delivered power = -dV/dt - dissipated power, along a smooth relative motion."""
    w_H, v_H = np.array([0.3, -0.2, 0.5]), np.array([0.1, 0.05, -0.02])
    w_E, v_E = np.array([-0.1, 0.4, 0.2]), np.array([-0.03, 0.02, 0.04])
    R_H0, R_E0 = Rotation.from_rotvec([0.1, 0.2, 0.0]), Rotation.from_rotvec([0.0, 0.1, 0.3])
    p_H0, p_E0 = np.array([0.01, 0.0, -0.005]), np.zeros(3)

    def at(t):
        hand = pose(p_H0 + v_H * t, Rotation.from_rotvec(w_H * t) * R_H0)
        handle = pose(p_E0 + v_E * t, Rotation.from_rotvec(w_E * t) * R_E0)
        set_inputs(coupling, hand, handle, np.r_[v_H, w_H], np.r_[v_E, w_E])
        return coupling["energy"], coupling["power"], coupling["power_damping"]

    dt = 1e-6
    for t in (0.0, 0.05, 0.1):
        dV_dt = (at(t + dt)[0] - at(t - dt)[0]) / (2 * dt)
        _, power, damping = at(t)
        assert damping >= 0
        assert power == pytest.approx(-dV_dt - damping, rel=1e-5, abs=1e-7)


def test_euler_singularity_is_clamped_and_reported(coupling):
    R_H = Rotation.from_euler("XYZ", [0.1, np.pi / 2 - 1e-4, 0.2])
    set_inputs(coupling, pose(np.zeros(3), R_H), pose(np.zeros(3), Rotation.identity()))
    wrench = coupling["F_Hc"]
    assert np.all(np.isfinite(wrench))
    assert coupling["near_singularity"]
    assert any("singularity" in m for m in coupling.messages)
    # Away from it the flag is off again.
    set_inputs(coupling, pose(np.zeros(3), Rotation.from_rotvec([0.1, 0, 0])),
               pose(np.zeros(3), Rotation.identity()))
    assert not coupling["near_singularity"]


def test_paper_defaults(open_fmu):
    fmu = open_fmu("coupling").initialize()
    np.testing.assert_allclose(fmu["k_t"], 5000.0)
    np.testing.assert_allclose(fmu["k_r"], 2860.0 * 180 / np.pi, rtol=1e-8)


def test_negative_stiffness_is_rejected(open_fmu):
    fmu = open_fmu("coupling")
    with pytest.raises(Exception):
        fmu["k_t"] = [-1.0, 5000.0, 5000.0]
    assert any("k_t[1]" in m and "outside" in m for m in fmu.messages)
    # The instance stays usable after a rejected value.
    fmu["k_t"] = [1000.0, 1000.0, 1000.0]
    fmu.initialize()
    np.testing.assert_allclose(fmu["k_t"], 1000.0)


def test_nan_input_is_rejected(coupling):
    with pytest.raises(Exception):
        coupling["hand_pose"] = [np.nan, 0, 0, 1, 0, 0, 0]
    assert any("not a finite number" in m for m in coupling.messages)


def test_the_transmission_line_presents_the_spring_to_a_side_at_rest(open_fmu):
    """line_delay = 2 h: the hand moves at v away from a handle at rest, the handle receives the
    wave plus the damper, k v t + d v, at every fourth step exactly (the line's round trip); the
    spring's force -k (x_E - x_H) of a spring stretched by v t (eq. 13 with R_E = I)."""
    fmu = open_fmu("coupling")
    h, v, k, d = 1e-3, 0.02, 5000.0, 100.0
    fmu["k_t"], fmu["d_t"], fmu["line_delay"] = k, d, 2 * h
    set_inputs(fmu, pose(np.zeros(3), Rotation.identity()), pose(np.zeros(3), Rotation.identity()))
    fmu.initialize()
    np.testing.assert_array_equal(fmu["F_Ec"], 0.0)  # the line starts at the spring's wrench
    np.testing.assert_allclose(fmu["port_damping"][:3], k * 2 * h + d)
    np.testing.assert_array_equal(fmu["port_stiffness"], 0.0)
    for n in range(1, 401):
        t = n * h
        set_inputs(fmu, pose(np.array([v * (t - h), 0, 0]), Rotation.identity()),
                   pose(np.zeros(3), Rotation.identity()), np.r_[v, 0, 0, 0, 0, 0])
        fmu.step(h)
        fmu.time = t
        if n % 4 == 0:
            assert fmu["F_Ec"][0] == pytest.approx(k * v * t + d * v, rel=1e-12)
    np.testing.assert_array_equal(fmu["F_Ec"][1:], 0.0)
