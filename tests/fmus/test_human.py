"""human.fmu, the plant: the muscle law, the scapulothoracic contact and the musculoskeletal
dynamics of eq. (3)-(4), checked against independent computations.

The muscle and contact laws are pure C files; they are compiled on their own and called through
ctypes, so their mathematical properties are tested directly. The FMU is then tested for what the
whole plant must do: J_M = -dl_M/dq, energy conservation, equilibrium under a static optimization,
the payload's weight, and bounded scapular penetration.
"""

from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd
import pytest
from scipy.optimize import lsq_linear, minimize

from master.fmu import build, declaration

HUMAN = build.SOURCES / "human"
MODEL_FILE = HUMAN / "resources" / "human.xml"
MODES = {"activation": 1, "passive": 2, "latent": 3, "joint": 4}


# ---- the C laws through ctypes ------------------------------------------------------------------

class MuscleParameters(ctypes.Structure):
    _fields_ = [*[(n, ctypes.c_double) for n in ("f_max", "l_opt", "l_slack", "pennation", "v_max",
                                                 "passive_slack", "fibre_damping")],
                ("curves", ctypes.c_int)]

    def __init__(self, *args, fibre_damping: float = 0.1, **kwargs):
        """As the FMU sets it: DAS's fibre damping unless given."""
        super().__init__(*args, fibre_damping=fibre_damping, **kwargs)

    @classmethod
    def from_user(cls, user, strength: float = 1.0) -> "MuscleParameters":
        """From one row of the model file's tendon user data."""
        return cls(user[0] * strength, *user[1:6], curves=int(user[6]))


class MuscleState(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in ("force", "psi", "fibre_length", "fibre_speed",
                                               "stiffness", "damping")]


class ThoraxContact(ctypes.Structure):
    _fields_ = [("centre", ctypes.c_double * 3), ("rotation", ctypes.c_double * 9),
                ("radii", ctypes.c_double * 3), ("stiffness", ctypes.c_double),
                ("smoothing", ctypes.c_double), ("damping", ctypes.c_double)]


class PointContact(ctypes.Structure):
    _fields_ = [("force", ctypes.c_double * 3), ("depth", ctypes.c_double),
                ("energy", ctypes.c_double), ("stiffness", ctypes.c_double * 9),
                ("damping", ctypes.c_double * 9)]


class Ligament(ctypes.Structure):
    _fields_ = [("stiffness", ctypes.c_double), ("rest_length", ctypes.c_double)]


class LigamentForce(ctypes.Structure):
    _fields_ = [("force", ctypes.c_double * 3), ("tension", ctypes.c_double),
                ("energy", ctypes.c_double), ("stiffness", ctypes.c_double * 9)]


@pytest.fixture(scope="module")
def laws(tmp_path_factory) -> ctypes.CDLL:
    """muscle.c and scapula.c compiled into a library of their own."""
    library = tmp_path_factory.mktemp("laws") / "liblaws.so"
    # variables.h holds the laws' constants, declared in model.yaml
    declaration.write_generated(declaration.load(HUMAN / "model.yaml"), library.parent)
    sources = [HUMAN / "muscle.c", HUMAN / "scapula.c", build.SHARED / "rotation.c"]
    subprocess.run(["cc", "-std=c11", "-O2", "-shared", "-fPIC", "-pthread", "-I", str(build.SHARED),
                    "-I", str(library.parent), *map(str, sources), "-o", str(library), "-lm"],
                   check=True)
    lib = ctypes.CDLL(str(library))
    double = ctypes.c_double
    lib.muscle_active_force_length.restype = double
    lib.muscle_active_force_length.argtypes = [ctypes.c_int, double]
    lib.muscle_force_velocity.restype = double
    lib.muscle_force_velocity.argtypes = [double]
    lib.muscle_passive_force_length.restype = double
    lib.muscle_passive_force_length.argtypes = [ctypes.c_int, double, double]
    lib.muscle_evaluate.argtypes = [ctypes.POINTER(MuscleParameters), double, double, double,
                                    ctypes.POINTER(MuscleState)]
    lib.muscle_passive_energy.restype = double
    lib.muscle_passive_energy.argtypes = [ctypes.POINTER(MuscleParameters), double]
    lib.thorax_contact.argtypes = [ctypes.POINTER(ThoraxContact), ctypes.c_double * 3,
                                   ctypes.c_double * 3, ctypes.POINTER(PointContact)]
    lib.ligament_evaluate.argtypes = [ctypes.POINTER(Ligament), ctypes.c_double * 3,
                                      ctypes.c_double * 3, ctypes.POINTER(LigamentForce)]
    return lib


def vec3(x) -> ctypes.Array:
    return (ctypes.c_double * 3)(*map(float, x))


# A deltoid-like element (DAS3 delt_scap numbers are of this size).
DELTOID = MuscleParameters(f_max=500.0, l_opt=0.11, l_slack=0.06, pennation=0.3, v_max=10.0,
                           passive_slack=1.0)


def muscle(lib, p: MuscleParameters, u: float, length: float, velocity: float = 0.0):
    out = MuscleState()
    lib.muscle_evaluate(ctypes.byref(p), u, length, velocity, ctypes.byref(out))
    return out


def optimal_length(p: MuscleParameters) -> float:
    """Musculotendon length at which the fibres have their optimal length (rigid tendon)."""
    return p.l_slack + p.l_opt * np.cos(p.pennation)


@pytest.mark.parametrize("pennation", [0.0, 0.2, 0.5])
@pytest.mark.parametrize("curves", [0, 1])
def test_isometric_force_at_optimal_length_is_fmax_cos_pennation(laws, pennation, curves):
    p = MuscleParameters(f_max=800.0, l_opt=0.09, l_slack=0.12, pennation=pennation, v_max=10.0,
                         passive_slack=1.0 if curves == 0 else 1.15, curves=curves)
    state = muscle(laws, p, 1.0, optimal_length(p))
    assert state.fibre_length == pytest.approx(1.0, abs=1e-12)
    # DAS's splines give 0.9989 (DAS3) and 1.0002 (DAS4's forearm) at the optimal fibre length.
    f_l = laws.muscle_active_force_length(curves, 1.0)
    assert f_l == pytest.approx(1.0, abs=2e-3)
    assert state.force == pytest.approx(800.0 * np.cos(pennation) * f_l, rel=1e-12)
    assert state.psi == pytest.approx(state.force, rel=1e-12)  # no passive force at l_opt


def test_force_falls_for_shortening_and_rises_for_lengthening(laws):
    length, speed_unit = optimal_length(DELTOID), DELTOID.v_max * DELTOID.l_opt
    speeds = np.linspace(-1.2, 1.2, 49) * speed_unit / np.cos(DELTOID.pennation)
    forces = np.array([muscle(laws, DELTOID, 1.0, length, v).force for v in speeds])
    assert np.all(np.diff(forces) >= 0) and np.all(np.diff(forces[forces > 0]) > 0)
    isometric = muscle(laws, DELTOID, 1.0, length).force
    assert forces[speeds < 0].max() < isometric < forces[speeds > 0].min()
    # At the maximum shortening velocity nothing is left; lengthening, the active force levels off
    # at 1.4 times isometric (Schutte 1992), with the parallel damping 0.1 F_max per v_max on top.
    assert muscle(laws, DELTOID, 1.0, length, -speed_unit / np.cos(DELTOID.pennation)).force \
        < 0.02 * isometric
    fast = muscle(laws, DELTOID, 1.0, length, speed_unit / np.cos(DELTOID.pennation))
    assert fast.psi / isometric == pytest.approx((1.4 + 0.016957) / (1 + 0.016957), rel=1e-4)
    assert fast.force - fast.psi == pytest.approx(0.1 * DELTOID.f_max * np.cos(DELTOID.pennation),
                                                  rel=1e-9)


def test_passive_force_only_beyond_optimal_length_and_growing(laws):
    lengths = optimal_length(DELTOID) + np.linspace(-0.04, 0.06, 101)
    passive = np.array([muscle(laws, DELTOID, 0.0, x).force for x in lengths])
    fibre = np.array([muscle(laws, DELTOID, 0.0, x).fibre_length for x in lengths])
    assert np.all(passive[fibre <= 1.0] == 0)
    assert np.all(np.diff(passive[fibre > 1.0]) > 0)
    # The spline passes through DAS's knots.
    for x, y in [(1.1, 0.035), (1.3, 0.26), (1.5, 1.17)]:
        assert laws.muscle_passive_force_length(0, x, 1.0) == pytest.approx(y, rel=1e-12)


def test_passive_curve_starts_at_the_passive_slack_length_and_levels_off_at_twice_fmax(laws):
    """As DAS's passive curves: stretched by the element's passive slack s, about 2 F_max beyond
    1.6 s."""
    for slack in (1.0, 1.3, 1.6):
        fibre = slack * np.linspace(0.5, 3.0, 501)
        f = np.array([laws.muscle_passive_force_length(0, x, slack) for x in fibre])
        assert np.all(f[fibre <= slack] == 0) and np.all(f >= 0)
        for x, y in [(1.2, 0.12), (1.4, 0.55), (1.6, 2.0)]:
            assert laws.muscle_passive_force_length(0, x * slack, slack) == pytest.approx(y, rel=1e-9)
        rising = (fibre > slack) & (fibre < 1.6 * slack)
        assert np.all(np.diff(f[rising]) > 0)
        assert np.all(np.abs(f[fibre >= 1.6 * slack] - 2.0) < 0.011)
    # DAS4's forearm curve starts at 1.15 l_opt and passes through 2 at 1.75.
    assert laws.muscle_passive_force_length(1, 1.15, 1.15) == 0.0
    assert laws.muscle_passive_force_length(1, 1.75, 1.15) == pytest.approx(2.0, rel=1e-9)
    # An element stretched to twice its optimal length (the anconeus at home) is on the level.
    long = MuscleParameters(f_max=362.0, l_opt=0.0202, l_slack=0.008, pennation=0.26, v_max=10.0,
                            passive_slack=1.0)
    s = muscle(laws, long, 0.0, 0.008 + 2.0 * 0.0202)
    cos_alpha = np.sqrt(1 - (0.0202 * np.sin(0.26) / (s.fibre_length * 0.0202)) ** 2)
    assert s.force == pytest.approx(2.0 * 362.0 * cos_alpha, rel=0.01)


def test_force_is_nonnegative_finite_and_linear_in_activation(laws):
    rng = np.random.default_rng(7)
    for _ in range(2000):
        p = MuscleParameters(f_max=rng.uniform(0, 2000), l_opt=rng.uniform(0.02, 0.3),
                             l_slack=rng.uniform(0, 0.3), pennation=rng.uniform(0, 1.2),
                             v_max=rng.uniform(5, 15), passive_slack=rng.uniform(1.0, 1.6),
                             curves=int(rng.integers(0, 2)))
        u, length, velocity = rng.uniform(-0.5, 1.5), rng.uniform(0, 0.8), rng.normal(0, 2)
        s = muscle(laws, p, u, length, velocity)
        assert np.isfinite(s.force) and s.force >= 0 and s.psi >= 0
        passive = muscle(laws, p, 0.0, length, velocity).force
        u_clipped = min(max(u, 0.0), 1.0)
        if passive > 0:
            assert s.force == pytest.approx(passive + u_clipped * s.psi, rel=1e-12, abs=1e-12)
        else:  # a slack element shortening: the damping is all its passive part, fibres do not push
            assert s.force <= u_clipped * s.psi * (1 + 1e-12)


@pytest.mark.parametrize("slack", [1.0, 1.3])
def test_passive_force_is_the_derivative_of_the_passive_energy(laws, slack):
    p = MuscleParameters(**{name: getattr(DELTOID, name) for name, _ in DELTOID._fields_})
    p.passive_slack = slack
    h_fibre = p.l_opt * np.sin(p.pennation)
    # Rising, and on the level (fibres beyond 1.70 s).
    for fibre in p.l_opt * slack * np.array([1.05, 1.2, 1.5, 1.8, 2.2]):
        length = p.l_slack + np.sqrt(fibre ** 2 - h_fibre ** 2)
        h = 1e-7
        energy = [laws.muscle_passive_energy(ctypes.byref(p), length + sign * h)
                  for sign in (-1, 1)]
        force = muscle(laws, p, 0.0, length).force
        assert force > 0
        assert (energy[1] - energy[0]) / (2 * h) == pytest.approx(force, rel=1e-6)


def test_muscle_stiffness_and_damping_are_the_derivatives_of_the_force(laws):
    """The implicit integration uses dF/dl and dF/dl_dot: finite differences of the force."""
    rng = np.random.default_rng(8)
    for _ in range(200):
        p = MuscleParameters(f_max=rng.uniform(100, 2000), l_opt=rng.uniform(0.03, 0.2),
                             l_slack=rng.uniform(0.01, 0.2), pennation=rng.uniform(0, 0.5),
                             v_max=10.0, passive_slack=rng.uniform(1.0, 1.6),
                             curves=int(rng.integers(0, 2)))
        u = rng.uniform(0, 1)
        length = optimal_length(p) * rng.uniform(0.7, 1.3)
        velocity = rng.uniform(-0.5, 0.5) * p.v_max * p.l_opt
        s, h = muscle(laws, p, u, length, velocity), 1e-7
        if s.force == 0:
            continue
        dl = (muscle(laws, p, u, length + h, velocity).force -
              muscle(laws, p, u, length - h, velocity).force) / (2 * h)
        dv = (muscle(laws, p, u, length, velocity + h).force -
              muscle(laws, p, u, length, velocity - h).force) / (2 * h)
        assert s.stiffness == pytest.approx(dl, rel=1e-5, abs=1e-3)
        assert s.damping == pytest.approx(dv, rel=1e-5, abs=1e-3)
        assert s.damping >= 0


OPENSIM_CURVES = HUMAN / "opensim_curves.csv"
# OpenSim's splines dip to -2e-4 below the passive slack length and beyond the forearm's active
# curve, where the model's are cut at zero; nothing else differs.
CURVE_TOLERANCE = 2e-4  # [F_max]


def opensim_curve_rows():
    """OpenSim 4.6's own muscles (opensim_curves.py), one row per element, fibre length 0.5-1.8
    l_opt, tendon strain and activation, and each element's parameters from the model file."""
    model = mujoco.MjModel.from_xml_path(str(MODEL_FILE))
    parameters = {model.tendon(i).name: MuscleParameters.from_user(model.tendon_user[i])
                  for i in range(model.ntendon)}
    reference = pd.read_csv(OPENSIM_CURVES)
    assert set(reference["element"]) == set(parameters)
    return reference, parameters


def test_force_length_curves_are_opensims_for_every_element(laws):
    reference, parameters = opensim_curve_rows()
    for row in reference.itertuples():
        p = parameters[row.element]
        assert laws.muscle_active_force_length(p.curves, row.fibre_length) == \
            pytest.approx(row.f_L, abs=CURVE_TOLERANCE), row
        assert laws.muscle_passive_force_length(p.curves, row.fibre_length, p.passive_slack) == \
            pytest.approx(row.f_P, abs=CURVE_TOLERANCE), row


def test_fibre_force_at_opensims_fibre_speed_is_the_tendon_force(laws):
    """OpenSim inverts the force-velocity law: for a fibre length, activation and tendon force it
    gives the fibre speed. At that speed the model's fibre force must be that tendon force, over
    fibre speeds from -0.6 to +1.9 v_max (where the tendon can hold the passive force)."""
    reference, parameters = opensim_curve_rows()
    held = reference[reference["fibre_force"] > reference["f_P"] + 1e-3]
    assert held["fibre_speed"].min() < -0.5 and held["fibre_speed"].max() > 1.5 and len(held) > 1000
    for row in held.itertuples():
        p = parameters[row.element]
        fibre = row.fibre_length * p.l_opt
        height = p.l_opt * np.sin(p.pennation)
        cos_alpha = np.sqrt(fibre ** 2 - height ** 2) / fibre
        length = p.l_slack + fibre * cos_alpha
        velocity = row.fibre_speed * p.v_max * p.l_opt / cos_alpha
        state = muscle(laws, p, row.activation, length, velocity)
        assert state.fibre_speed == pytest.approx(row.fibre_speed, rel=1e-9)
        assert state.force / (p.f_max * cos_alpha) == pytest.approx(row.fibre_force, abs=CURVE_TOLERANCE), row


def rotated_thorax(damping: float = 0.0) -> ThoraxContact:
    """The DAS3 thorax ellipsoid, turned and moved so no axis is special."""
    c, s = np.cos(0.4), np.sin(0.4)
    rotation = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array(
        [[1, 0, 0], [0, np.cos(0.3), -np.sin(0.3)], [0, np.sin(0.3), np.cos(0.3)]])
    return ThoraxContact(centre=vec3([0.01, -0.06, -0.15]),
                         rotation=(ctypes.c_double * 9)(*rotation.ravel()),
                         radii=vec3([0.147, 0.0944, 0.2079]), stiffness=20000.0,
                         smoothing=0.0007, damping=damping)


def contact(lib, thorax: ThoraxContact, p, v=(0, 0, 0)) -> PointContact:
    out = PointContact()
    lib.thorax_contact(ctypes.byref(thorax), vec3(p), vec3(v), ctypes.byref(out))
    return out


def surface_point(thorax: ThoraxContact, direction) -> tuple[np.ndarray, np.ndarray]:
    """The surface point in a direction (ellipsoid frame) and the outward normal, world frame."""
    R = np.array(thorax.rotation).reshape(3, 3)
    radii = np.array(thorax.radii)
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    local = d / np.linalg.norm(d / radii)
    normal = local / radii**2
    return np.array(thorax.centre) + R @ local, R @ (normal / np.linalg.norm(normal))


def test_contact_force_is_the_negative_gradient_of_its_energy(laws):
    thorax, rng = rotated_thorax(), np.random.default_rng(3)
    for _ in range(20):
        surface, normal = surface_point(thorax, rng.normal(size=3))
        p = surface + normal * rng.uniform(-0.01, 0.003)
        gradient = np.zeros(3)
        for a in range(3):
            e = np.zeros(3)
            e[a] = 1e-7
            gradient[a] = (contact(laws, thorax, p + e).energy -
                           contact(laws, thorax, p - e).energy) / 2e-7
        np.testing.assert_allclose(np.array(contact(laws, thorax, p).force), -gradient,
                                   rtol=1e-5, atol=1e-6)


def test_contact_and_ligament_stiffness_match_finite_differences(laws):
    """Near the surface the normal stiffness is nearly the whole derivative of the elastic force
    (the curvature of the distance function is left out); the damping matrix and the ligament's
    stiffness are exact."""
    elastic, damped, rng = rotated_thorax(), rotated_thorax(damping=2.0), np.random.default_rng(6)
    for _ in range(20):
        surface, normal = surface_point(elastic, rng.normal(size=3))
        p, v = surface - rng.uniform(0.0005, 0.004) * normal, rng.normal(0, 0.1, 3)
        K = np.array(contact(laws, elastic, p).stiffness).reshape(3, 3)
        D = np.array(contact(laws, damped, p, v).damping).reshape(3, 3)
        for a in range(3):
            e = np.zeros(3)
            e[a] = 1e-7
            dF = (np.array(contact(laws, elastic, p + e).force) -
                  np.array(contact(laws, elastic, p - e).force)) / 2e-7
            np.testing.assert_allclose(K[:, a], dF, atol=0.05 * 20000)
            dF = (np.array(contact(laws, damped, p, v + e).force) -
                  np.array(contact(laws, damped, p, v - e).force)) / 2e-7
            np.testing.assert_allclose(D[:, a], dF, rtol=1e-4, atol=1e-3)
    ligament, out = Ligament(stiffness=80000.0, rest_length=0.0174), LigamentForce()
    a, b = np.array([0.1, 0.2, 0.3]), np.array([0.1, 0.2, 0.3]) + [0.012, -0.008, 0.015]
    laws.ligament_evaluate(ctypes.byref(ligament), vec3(a), vec3(b), ctypes.byref(out))
    K = np.array(out.stiffness).reshape(3, 3)
    for i in range(3):
        e = np.zeros(3)
        e[i] = 1e-7
        plus, minus = LigamentForce(), LigamentForce()
        laws.ligament_evaluate(ctypes.byref(ligament), vec3(a), vec3(b + e), ctypes.byref(plus))
        laws.ligament_evaluate(ctypes.byref(ligament), vec3(a), vec3(b - e), ctypes.byref(minus))
        np.testing.assert_allclose(K[:, i], (np.array(plus.force) - np.array(minus.force)) / 2e-7,
                                   rtol=1e-5, atol=1e-3)


def test_contact_pushes_out_along_the_normal_with_the_stated_stiffness(laws):
    thorax, rng = rotated_thorax(), np.random.default_rng(4)
    for _ in range(20):
        surface, normal = surface_point(thorax, rng.normal(size=3))
        depth = 0.004  # well beyond the 0.7 mm smoothing
        c = contact(laws, thorax, surface - depth * normal)
        assert c.depth == pytest.approx(depth, rel=0.05)
        force = np.array(c.force)
        # k d to first order in d: the ellipsoid's curvature adds up to 10 % at 4 mm depth.
        assert np.linalg.norm(force) == pytest.approx(20000 * depth, rel=0.12)
        assert force @ normal / np.linalg.norm(force) > 0.99
        # Outside the force dies off: 1 cm out it is below 1 % of the 4 mm-deep value.
        assert np.linalg.norm(contact(laws, thorax, surface + 0.01 * normal).force) < 0.8


def test_contact_damping_only_dissipates(laws):
    thorax, rng = rotated_thorax(damping=3.0), np.random.default_rng(5)
    elastic = rotated_thorax()
    for _ in range(50):
        surface, normal = surface_point(thorax, rng.normal(size=3))
        p, v = surface - rng.uniform(0, 0.005) * normal, rng.normal(0, 0.3, 3)
        damping = np.array(contact(laws, thorax, p, v).force) - np.array(
            contact(laws, elastic, p, v).force)
        assert damping @ v <= 1e-12


def test_conoid_ligament_pulls_only_when_stretched(laws):
    ligament, out = Ligament(stiffness=80000.0, rest_length=0.0174), LigamentForce()
    a = np.array([0.1, 0.2, 0.3])
    for length in (0.010, 0.0174, 0.020, 0.030):
        direction = np.array([0.6, 0.0, 0.8])
        laws.ligament_evaluate(ctypes.byref(ligament), vec3(a), vec3(a + length * direction),
                               ctypes.byref(out))
        stretch = max(length - 0.0174, 0.0)
        assert out.tension == pytest.approx(80000 * stretch, abs=1e-9)
        np.testing.assert_allclose(np.array(out.force), -80000 * stretch * direction, atol=1e-9)
        assert out.energy == pytest.approx(0.5 * 80000 * stretch**2, abs=1e-12)


# ---- the model file's muscle-tendon parameters ----------------------------------------------------

SCENARIO_RESULTS = Path(__file__).resolve().parents[1] / "data" / "scenario_results"
DEMONSTRATION = build.SOURCES.parent / "scenarios" / "data" / "drilling_demo.csv"


def muscle_states(lib, model: mujoco.MjModel, postures: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Normalised fibre lengths and passive forces / F_max (u = 0, at rest), postures x muscles,
    by the FMU's muscle law from the model file's tendon lengths and parameters."""
    data = mujoco.MjData(model)
    fibre, passive = np.zeros((len(postures), model.ntendon)), np.zeros((len(postures), model.ntendon))
    parameters = [MuscleParameters.from_user(user) for user in model.tendon_user]
    for k, q in enumerate(postures):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_tendon(model, data)
        for i, p in enumerate(parameters):
            state = muscle(lib, p, 0.0, data.ten_length[i])
            fibre[k, i], passive[k, i] = state.fibre_length, state.force / p.f_max
    return fibre, passive


def paper_scenario_postures() -> np.ndarray:
    """The joint angles of every paper scenario's stored results and of the demonstration they track."""
    joints = [f"q_H[{j}]" for j in range(1, 13)]
    runs = [pd.read_csv(path)[[f"human.{j}" for j in joints]].to_numpy()
            for path in sorted(SCENARIO_RESULTS.glob("drilling*.csv"))]
    demonstration = pd.read_csv(DEMONSTRATION)[[f"q_demo[{j}]" for j in range(1, 13)]].to_numpy()
    assert len(runs) >= 6
    return np.vstack([*runs, demonstration])


def test_passive_muscle_forces_at_home_are_das4s_in_opensim(laws):
    """At home every element that keeps DAS's parameters carries the passive force DAS4's curve
    gives at OpenSim's fibre length (opensim_reference.csv, rigid tendon): no bound of its own."""
    model = mujoco.MjModel.from_xml_path(str(MODEL_FILE))
    _, passive = muscle_states(laws, model, model.key("home").qpos[None, :])
    reference = pd.read_csv(HUMAN / "opensim_reference.csv", comment="#")
    home = reference[reference["posture"] == "home"].set_index("element")
    mapping = pd.read_csv(HUMAN / "muscle_mapping.csv", comment="#").set_index("element")
    compared = 0
    for i in range(model.ntendon):
        name = model.tendon(i).name
        if mapping.loc[name, "operating_range"] == "recentred":
            continue
        p = MuscleParameters.from_user(model.tendon_user[i])
        fibre = home.loc[name, "fibre_length"]
        cos_alpha = np.sqrt(1 - (np.sin(p.pennation) / fibre) ** 2)
        expected = laws.muscle_passive_force_length(p.curves, fibre, p.passive_slack) * cos_alpha
        # the model's path lengths at home are within 2 mm of OpenSim's
        assert passive[0, i] == pytest.approx(expected, abs=0.02), name
        compared += 1
    assert compared >= 39


def test_fibres_stay_within_half_and_one_and_a_half_optimal_lengths_in_the_paper_scenarios(laws):
    model = mujoco.MjModel.from_xml_path(str(MODEL_FILE))
    fibre, _ = muscle_states(laws, model, paper_scenario_postures())
    outside = [f"{model.tendon(i).name} {fibre[:, i].min():.2f}-{fibre[:, i].max():.2f}"
               for i in range(model.ntendon) if fibre[:, i].min() < 0.5 or fibre[:, i].max() > 1.5]
    assert not outside


# ---- the FMU ------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    """The model file the FMU simulates, for independent kinematics and gravity."""
    return mujoco.MjModel.from_xml_path(str(MODEL_FILE))


@pytest.fixture
def human(open_fmu):
    """Factory: an initialized human FMU with the given parameters and inputs (by base name)."""
    def factory(**values):
        fmu = open_fmu("human")
        values.setdefault("mode", MODES["activation"])
        for name, value in values.items():
            fmu[name] = value
        return fmu.initialize()
    return factory


def hanging_arm(model: mujoco.MjModel) -> np.ndarray:
    """The shoulder girdle of the home posture with the arm hanging and the elbow bent a little."""
    q = model.key_qpos[0].copy()
    q[6:] = [0.0, 0.1, 0.0, 0.3, 1.2, 0.0]
    return q


def test_defaults_are_the_model_files_home_posture(model):
    from master.fmu import declaration
    decl = declaration.load(HUMAN / "model.yaml")
    for name in ("q_H0", "q_bar", "q_Hd"):
        np.testing.assert_allclose(decl.variable(name).start, model.key_qpos[0], atol=1e-9,
                                   err_msg=name)


def test_hand_pose_in_initialization_mode_is_that_of_q_H0(open_fmu, model):
    """An importer reads hand_pose before the start to place the exoskeleton's handle there."""
    q = hanging_arm(model)
    fmu = open_fmu("human")
    fmu["q_H0"] = q
    fmu.slave.setupExperiment(startTime=0)
    fmu.slave.enterInitializationMode()
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    site = data.site("hand_grip")
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, site.xmat)
    pose = fmu["hand_pose"]
    np.testing.assert_allclose(pose[:3], site.xpos, atol=1e-12)
    np.testing.assert_allclose(pose[3:], quat * np.sign(quat[0] * pose[3]), atol=1e-12)


def test_hand_twist_is_the_rate_of_the_hand_pose(human, model):
    """The semi-implicit integrator moves the pose with the velocity at the end of the step."""
    fmu, h = human(mode=MODES["passive"], q_H0=hanging_arm(model), internal_step=1e-5), 1e-5
    fmu.step(0.05)
    before = fmu["hand_pose"]
    fmu.step(h)
    after, twist = fmu["hand_pose"], fmu["hand_twist"]
    assert np.linalg.norm(twist[:3]) > 0.1
    # O(h) differences remain: the collapsing shoulder girdle turns at up to 20 rad/s.
    np.testing.assert_allclose((after[:3] - before[:3]) / h, twist[:3], rtol=1e-3, atol=2e-4)
    # Angular velocity from the quaternion rate: omega = 2 dq/dt q^-1 (world frame).
    w, x, y, z = (before[3:] + after[3:]) / 2
    dq = (after[3:] - before[3:]) / h
    omega = 2 * np.array([[-x, w, -z, y], [-y, z, w, -x], [-z, -y, x, w]]) @ dq
    np.testing.assert_allclose(omega, twist[3:], rtol=1e-3, atol=2e-4)


def test_muscle_jacobian_is_minus_the_derivative_of_the_muscle_lengths(open_fmu, model):
    rng, h = np.random.default_rng(11), 1e-6
    fmu = open_fmu("human")
    fmu.slave.setupExperiment(startTime=0)
    fmu.slave.enterInitializationMode()
    lo, hi = model.jnt_range.T
    for q in [model.key_qpos[0], hanging_arm(model), lo + rng.uniform(0.2, 0.8, 12) * (hi - lo)]:
        fmu["q_H0"] = q
        J = fmu["J_M"].reshape(42, 12)
        numeric = np.zeros((42, 12))
        for j in range(12):
            e = np.zeros(12)
            e[j] = h
            fmu["q_H0"] = q + e
            plus = fmu["l_M"]
            fmu["q_H0"] = q - e
            numeric[:, j] = -(plus - fmu["l_M"]) / (2 * h)
        np.testing.assert_allclose(J, numeric, atol=1e-6)  # moment arms are 1e-2 m


def test_forces_and_torques_follow_the_muscle_law(human, model, laws):
    rng = np.random.default_rng(12)
    u_in, strength = rng.uniform(-0.2, 1.2, 42), rng.uniform(0.5, 1.5, 42)
    fmu = human(q_H0=hanging_arm(model), u_in=u_in, strength=strength)
    fmu.step(0.02)  # moving: the force-velocity relation takes part
    u, F, psi = fmu["u"], fmu["F_M"], fmu["Psi"]
    np.testing.assert_array_equal(u, np.clip(u_in, 0, 1))
    lengths, speeds = fmu["l_M"], fmu["ld_M"]
    assert np.abs(speeds).max() > 0.01
    for i, user in enumerate(model.tendon_user):
        p = MuscleParameters.from_user(user, strength[i])
        expected = muscle(laws, p, u[i], lengths[i], speeds[i])
        assert F[i] == pytest.approx(expected.force, rel=1e-12, abs=1e-9)
        assert psi[i] == pytest.approx(expected.psi, rel=1e-12, abs=1e-9)
    np.testing.assert_allclose(fmu["tau_M"], fmu["J_M"].reshape(42, 12).T @ F, rtol=1e-12,
                               atol=1e-9)


def energy_balance(fmu, duration: float, h: float = 0.001, work_rate=None,
                   work: list | None = None) -> np.ndarray:
    """energy - limit_work - (work of the hand wrenches, appended to ``work``) at each
    communication point, relative to the start."""
    balance, done, power = [], 0.0, None
    for _ in range(int(round(duration / h)) + 1):
        if work_rate is not None:
            p = work_rate(fmu)
            done += 0.0 if power is None else 0.5 * h * (power + p)
            power = p
            if work is not None:
                work.append(done)
        balance.append(fmu["energy"] - fmu["limit_work"] - done)
        fmu.step(h)
    return np.array(balance) - balance[0]


CONSERVATIVE = {"mode": MODES["passive"], "damping_scale": 0.0, "contact_damping": 0.0}


def test_passive_arm_conserves_energy(human, model):
    """u = 0, no damping: gravity, passive fibres, scapulothoracic contact and conoid ligament are
    conservative, so the mechanical energy changes only by the work of the soft joint limits (the
    collapsing shoulder girdle lands on them). What is left is the integrator's error (the
    linearly implicit step dissipates a little), which shrinks in proportion to the step; a force
    that is not the gradient of its energy would leave a residual that does not. The first 0.2 s:
    later the falling arm passes GH_z = 0, where DAS3's y-z-y sequence is singular and the
    motions at different steps part."""
    deviations = []
    for step in (0.0005, 0.00025, 0.000125):
        fmu = human(q_H0=hanging_arm(model), internal_step=step, **CONSERVATIVE)
        deviations.append(np.abs(energy_balance(fmu, 0.2)).max())
        assert fmu["limit_work"] < -1.0  # the test exercises the limits
    # DAS's passive curves bend sharply where they level off (1.6 to 1.601 s), which the linearly
    # implicit step resolves only as the step shrinks: the residual falls by less than the step.
    assert deviations[0] < 0.75  # J
    assert deviations[1] < 0.8 * deviations[0] and deviations[2] < 0.8 * deviations[1]
    assert deviations[2] < 0.3


def test_work_of_the_hand_wrenches_is_the_energy_they_add(human, model):
    """F_Hc and F_hand act at H_c: their power is f.v + m.omega with the twist of H_c. The
    balance error shrinks with the step, as for the passive arm."""
    F_Hc, F_hand = np.array([3.0, -2.0, 6.0, 0.2, -0.1, 0.3]), np.array([-1.0, 4.0, 1.0, 0, 0.2, 0])
    rate = lambda f: (F_Hc + F_hand) @ f["hand_twist"]
    deviations = []
    for step in (0.00025, 0.0000625):
        fmu = human(q_H0=hanging_arm(model), F_Hc=F_Hc, F_hand=F_hand, internal_step=step,
                    **CONSERVATIVE)
        work = []
        deviations.append(np.abs(energy_balance(fmu, 0.5, work_rate=rate, work=work)).max())
        assert work[-1] > 2.0  # J
    assert deviations[1] < 0.6 * deviations[0] and deviations[1] < 0.4  # as above, DAS's sharp bend


GRAVITY = np.array([0.0, 0.0, -9.80665])


def plant_at(open_fmu, q, **params) -> dict[str, np.ndarray]:
    """J_M, the passive muscle forces, Psi and the scapula forces of the FMU at rest in q."""
    fmu = open_fmu("human")
    fmu["mode"], fmu["q_H0"] = MODES["activation"], q
    for name, value in params.items():
        fmu[name] = value
    fmu.initialize()
    return {"J_M": fmu["J_M"].reshape(42, 12), "F_passive": fmu["F_M"], "Psi": fmu["Psi"],
            "F_scapula": fmu["F_scapula"].reshape(3, 3)}


def site_jacobian(model, data, site: str) -> np.ndarray:
    jacp = np.zeros((3, 12))
    mujoco.mj_jacSite(model, data, jacp, None, model.site(site).id)
    return jacp


def static_optimum(open_fmu, model, q, payload: dict | None = None,
                   thorax_reactions: bool = False) -> np.ndarray:
    """min sum u^2 subject to J_M^T F_M(u) + h_H + g-forces = 0 at rest in q (scipy SLSQP).

    Gravity, the payload's weight and the scapula's point forces are computed here from the model
    file (MuJoCo's Python bindings); only J_M, F_M and Psi come from the FMU. With
    thorax_reactions the normal forces of the thorax on TS and AI and the conoid's tension are
    further unknowns (>= 0): the scapula still has to sink into the thorax and stretch the ligament
    to produce them."""
    plant = plant_at(open_fmu, q)
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    jac = {s: site_jacobian(model, data, s) for s in ("TS", "AI", "conoid_scapula",
                                                    "conoid_clavicle", "hand_grip")}
    F_s = plant["F_scapula"]
    tau_scapula = jac["TS"].T @ F_s[0] + jac["AI"].T @ F_s[1] + \
        (jac["conoid_scapula"] - jac["conoid_clavicle"]).T @ F_s[2]
    b = data.qfrc_bias - plant["J_M"].T @ plant["F_passive"] - tau_scapula
    if payload:
        site = data.site("hand_grip")
        point = site.xpos + site.xmat.reshape(3, 3) @ np.asarray(payload["payload_offset"])
        jacp = np.zeros((3, 12))
        mujoco.mj_jac(model, data, jacp, None, point, model.site("hand_grip").bodyid[0])
        b -= jacp.T @ (payload["payload_mass"] * GRAVITY)
    A = plant["J_M"].T * plant["Psi"]
    if thorax_reactions:
        thorax = data.site("thorax_ellipsoid")
        R, radii = thorax.xmat.reshape(3, 3), model.site("thorax_ellipsoid").size
        for s in ("TS", "AI"):
            x = R.T @ (data.site(s).xpos - thorax.xpos)
            normal = R @ (x / radii**2)
            A = np.column_stack([A, jac[s].T @ normal / np.linalg.norm(normal)])
        axis = data.site("conoid_clavicle").xpos - data.site("conoid_scapula").xpos
        A = np.column_stack([A, (jac["conoid_scapula"] - jac["conoid_clavicle"]).T @ axis
                             / np.linalg.norm(axis)])
    n = A.shape[1]
    upper = np.r_[np.ones(42), np.full(n - 42, np.inf)]
    start = lsq_linear(A, b, bounds=(0, upper)).x  # a feasible start for SLSQP
    result = minimize(lambda x: x[:42] @ x[:42], start,
                      jac=lambda x: np.r_[2 * x[:42], np.zeros(n - 42)],
                      constraints=[{"type": "eq", "fun": lambda x: A @ x - b, "jac": lambda x: A}],
                      bounds=[(0, 1)] * 42 + [(0, None)] * (n - 42), method="SLSQP",
                      options={"maxiter": 1000, "ftol": 1e-14})
    # N m; gravity torques are 1-20 N m
    assert np.abs(A @ result.x - b).max() < 0.05, "the posture cannot be held statically"
    return result.x[:42]


def hold(human, q, u, duration: float, **params) -> np.ndarray:
    """Joint angles at the end of each 50 ms of holding constant activations u from rest in q."""
    fmu = human(q_H0=q, u_in=u, **params)
    path = []
    for _ in range(int(round(duration / 0.05))):
        fmu.step(0.05)
        path.append(fmu["q_H"])
    return np.array(path)


DRILL = {"payload_mass": 1.5, "payload_inertia": [0.004, 0.006, 0.003],
         "payload_offset": [0.0, 0.06, 0.08]}


def equilibrium(open_fmu, human, model, q, payload: dict | None = None):
    """Activations that hold q and the posture they hold: the scapula first settles onto the
    thorax under activations found with free thorax reactions, then the optimum is found again
    where the contact forces are the ones the FMU produces."""
    params = payload or {}
    u = static_optimum(open_fmu, model, q, payload, thorax_reactions=True)
    for _ in range(3):
        q = hold(human, q, u, 0.1, **params)[-1]
        u = static_optimum(open_fmu, model, q, payload)
    return q, u


@pytest.mark.parametrize("payload", [None, DRILL], ids=["empty hand", "drill in the hand"])
def test_static_optimization_activations_hold_the_drilling_posture(open_fmu, human, model, payload):
    """Gravity, the payload's weight and the passive forces are balanced by J_M^T F_M: held for
    1 s in the home posture, every joint stays within 0.1 deg, with and without the drill;
    activations balanced without the drill's weight let the loaded arm move by degrees."""
    q, u = equilibrium(open_fmu, human, model, model.key_qpos[0].copy(), payload)
    drift = np.degrees(np.abs(hold(human, q, u, 1.0, **(payload or {})) - q).max(axis=0))
    assert drift.max() < 0.1, drift
    if payload:
        u_empty = static_optimum(open_fmu, model, q)
        drift_empty = np.degrees(np.abs(hold(human, q, u_empty, 1.0, **payload) - q).max(axis=0))
        assert drift_empty.max() > 1.0 and drift_empty.max() > 30 * drift.max()


def test_static_optimization_activations_hold_the_hanging_arm_until_it_tips(open_fmu, human, model):
    """With the arm hanging the least-effort optimum leaves the shoulder almost without active
    stiffness: an equilibrium, but not a stable one. It holds for 0.5 s, after which the departure
    grows exponentially; without activations the arm moves at once."""
    q, u = equilibrium(open_fmu, human, model, hanging_arm(model))
    path = hold(human, q, u, 0.5)
    assert np.degrees(np.abs(path - q)).max() < 0.1
    falling = hold(human, q, np.zeros(42), 0.1)
    assert np.degrees(np.abs(falling - q)).max() > 10.0


def test_payload_moves_like_a_body_fixed_in_the_hand(human, model):
    """From rest, the FMU's accelerations with the payload equal those of the model file with the
    payload added as a rigid child body of the hand (mass, centre and inertia), computed by MuJoCo
    on its own with the same scapula forces. Muscles are off (strength 0) so only the skeleton,
    gravity and h_H act."""
    q, h = hanging_arm(model), 1e-6
    fmu = human(q_H0=q, strength=np.zeros(42), damping_scale=0.0, internal_step=h, **DRILL)
    F_s = fmu["F_scapula"].reshape(3, 3)
    fmu.step(h)
    acceleration = fmu["qd_H"] / h

    spec = mujoco.MjSpec.from_file(str(MODEL_FILE))
    grip = spec.site("hand_grip")
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, np.asarray(grip.quat, float))
    body = spec.body("hand").add_body(
        pos=np.asarray(grip.pos) + rotation.reshape(3, 3) @ DRILL["payload_offset"],
        quat=grip.quat)
    body.mass, body.inertia, body.explicitinertial = DRILL["payload_mass"], \
        DRILL["payload_inertia"], True
    body.ipos, body.iquat = [0, 0, 0], [1, 0, 0, 0]  # centre of mass and axes at the body frame
    reference = spec.compile()
    data = mujoco.MjData(reference)
    data.qpos[:] = q
    mujoco.mj_forward(reference, data)  # mj_applyFT needs the com-based quantities
    for site, force in (("TS", F_s[0]), ("AI", F_s[1]), ("conoid_scapula", F_s[2]),
                        ("conoid_clavicle", -F_s[2])):
        s = data.site(site)
        mujoco.mj_applyFT(reference, data, force, np.zeros(3), s.xpos,
                          reference.site(site).bodyid[0], data.qfrc_applied)
    mujoco.mj_forward(reference, data)
    # The linearly implicit step shifts the first step's accelerations by a few 1e-4.
    np.testing.assert_allclose(acceleration, data.qacc, rtol=1e-3, atol=1e-2)
    without = human(q_H0=q, strength=np.zeros(42), damping_scale=0.0, internal_step=h)
    without.step(h)
    assert np.abs(without["qd_H"] / h - data.qacc).max() > 1.0  # rad/s^2: the payload matters


def test_scapula_stays_on_the_thorax_when_the_arm_drops(human, model):
    """The unsupported arm (u = 0) falls from the home posture and the shoulder girdle lands on
    the thorax: TS and AI sink in by less than 5 mm (with DAS3's contact stiffness)."""
    fmu = human(mode=MODES["passive"], q_H0=model.key_qpos[0])
    depths = []
    for _ in range(500):
        fmu.step(0.002)
        depths.append(fmu["scapula_depth"])
    deepest = np.max(depths, axis=0)
    assert deepest.max() > 0.0005  # the contact carries the girdle
    assert deepest.max() < 0.005, deepest


def test_conoid_tension_follows_the_model_files_geometry(human, model):
    """Tension k (L - L_0) along the line between the conoid sites; k and L_0 are DAS3's unless
    the model file gives <numeric> conoid_stiffness / conoid_rest_length."""
    def number(name, default):
        for i in range(model.nnumeric):
            if model.numeric(i).name == name:
                return float(model.numeric(i).data[0])
        return default
    k, rest = number("conoid_stiffness", 80000.0), number("conoid_rest_length", 0.0174)
    for q in (model.key_qpos[0], hanging_arm(model)):
        fmu = human(mode=MODES["passive"], q_H0=q)
        data = mujoco.MjData(model)
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        x = data.site("conoid_scapula").xpos - data.site("conoid_clavicle").xpos
        length = np.linalg.norm(x)
        expected = -k * max(length - rest, 0.0) * x / length
        np.testing.assert_allclose(fmu["F_scapula"].reshape(3, 3)[2], expected, atol=1e-9)


# ---- the glenohumeral joint reaction --------------------------------------------------------------

DISTAL = ("humerus", "ulna", "radius", "hand")


def distal_momentum(model: mujoco.MjModel, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Linear momentum of humerus, forearm and hand [N s] (MuJoCo's subtree velocity)."""
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = q, qd
    mujoco.mj_forward(model, data)
    mujoco.mj_subtreeVel(model, data)
    humerus = model.body("humerus").id
    return model.body_subtreemass[humerus] * data.subtree_linvel[humerus]


def muscle_pull_on_distal_chain(model: mujoco.MjModel, q: np.ndarray, F: np.ndarray) -> np.ndarray:
    """The muscles' net force on humerus, forearm and hand by virtual work (moving the chain
    rigidly: master/paper/glenohumeral.py), not by their paths' segments as gh_reaction.c."""
    from master.paper.glenohumeral import muscle_pull

    data = mujoco.MjData(model)
    data.qpos[:] = q
    return muscle_pull(model, data).T @ F


def test_gh_reaction_balances_the_distal_chain(human, model):
    """F_GH is the force the scapula must add to the muscles' pull, the hand wrench and gravity
    for the chain's momentum to change as it does: m a = F_GH + pull + f_hand + m g, with the
    momentum rate from the FMU's motion over one internal step and the pull by virtual work."""
    rng = np.random.default_rng(21)
    h = 0.0005
    F_hand = np.array([4.0, -10.0, 6.0, 0.3, 0.0, -0.2])
    fmu = human(q_H0=hanging_arm(model), u_in=rng.uniform(0, 0.3, 42), F_hand=F_hand,
                internal_step=h)
    fmu.step(0.02)  # moving
    before = distal_momentum(model, fmu["q_H"], fmu["qd_H"])
    fmu.step(h)
    after = distal_momentum(model, fmu["q_H"], fmu["qd_H"])
    mass = sum(model.body(b).mass[0] for b in DISTAL)
    pull = muscle_pull_on_distal_chain(model, fmu["q_H"], fmu["F_M"])
    expected = (after - before) / h - mass * GRAVITY - pull - F_hand[:3]
    assert np.linalg.norm(after - before) / h > 1.0  # the motion takes part (N)
    assert np.linalg.norm(pull) > 100.0
    np.testing.assert_allclose(fmu["F_GH"], expected, atol=0.02 * np.linalg.norm(expected))


def test_gh_angle_and_rim_are_measured_in_das3s_glenoid(human, model):
    """The angle and the stability value are those of -F_GH (the humerus's push on the glenoid)
    in DAS3's glenoid: the DSEM cadaver's direction from the GH centre to the glenoid centre and
    DAS3's scapular y made normal to it, carried by the landmarks GH centre, TS and AI (rebuilt
    here from the published numbers), and DAS3's rim half-angles 44.37 and 38.55 deg."""
    gh, glenoid = np.array([17.08, -1.92, 6.55]), np.array([15.14, -1.98, 7.81])
    aa, ts, ai = np.array([18.26, 0.75, 10.56]), np.array([7.50, -1.17, 15.60]), \
        np.array([10.16, -12.62, 15.67])

    def frame(o, a, b):
        x = (o - a) / np.linalg.norm(o - a)
        z = np.cross(x, o - b)
        z /= np.linalg.norm(z)
        return np.array([x, np.cross(z, x), z])

    x = (glenoid - gh) / np.linalg.norm(glenoid - gh)
    y = frame(aa, ts, ai)[1] - (frame(aa, ts, ai)[1] @ x) * x
    y /= np.linalg.norm(y)
    glenoid_frame = frame(gh, ts, ai) @ np.array([x, y, np.cross(x, y)]).T  # columns
    rng = np.random.default_rng(22)
    fmu = human(q_H0=hanging_arm(model), u_in=rng.uniform(0, 0.3, 42))
    fmu.step(0.01)
    data = mujoco.MjData(model)
    data.qpos[:] = fmu["q_H"]
    mujoco.mj_kinematics(model, data)
    axes = frame(data.body("humerus").xpos, data.site("TS").xpos, data.site("AI").xpos).T \
        @ glenoid_frame
    push = -fmu["F_GH"] / np.linalg.norm(fmu["F_GH"])
    f = axes.T @ push
    assert fmu["GH_angle"] == pytest.approx(np.degrees(np.arccos(f[0])), abs=1e-6)
    theta, phi = np.arcsin(f[1]), np.arctan2(f[2], f[0])
    rim = (theta / np.tan(np.radians(44.37))) ** 2 + (phi / np.tan(np.radians(38.55))) ** 2 - 1
    assert fmu["GH_rim"] == pytest.approx(rim, abs=1e-9)
    # The glenoid faces laterally, forwards and up in the thorax frame (x forwards, -y lateral).
    facing = -axes[:, 0]
    assert facing[1] < -0.5 and abs(facing @ [0, 0, 1]) < 0.6


def test_instances_starting_in_parallel_threads_fit_the_curves_once_alike(laws, tmp_path):
    """The muscle law fits its splines on first use, once per process (pthread_once): threads whose
    first call comes at the same instant (a master stepping its FMUs concurrently) all get the
    curves a single caller gets. Each copy of the library is a fresh process-wide first use."""
    import shutil
    import threading

    length, curves = 0.83, 1
    expected = laws.muscle_active_force_length(curves, length)
    for copy in range(20):
        path = tmp_path / f"liblaws_{copy}.so"
        shutil.copy(laws._name, path)
        lib = ctypes.CDLL(str(path))
        lib.muscle_active_force_length.restype = ctypes.c_double
        lib.muscle_active_force_length.argtypes = [ctypes.c_int, ctypes.c_double]
        start, got = threading.Barrier(8), []

        def first_call():
            start.wait()
            got.append(lib.muscle_active_force_length(curves, length))

        threads = [threading.Thread(target=first_call) for _ in range(8)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert got == [expected] * 8, copy
