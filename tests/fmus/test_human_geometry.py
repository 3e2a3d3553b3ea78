"""The human MJCF model (fmu_sources/human/resources/human.xml) against its source, DAS4 in OpenSim 4.6.

Each of the 42 muscle elements is compared with its representative DAS element (muscle_mapping.csv):
the element uses that element's path, so their musculotendon lengths and moment arms should agree up
to the wrap approximations described in docs/human_model.md. OpenSim's postures set DAS4's coupled
midcarpal coordinate to half the wrist flexion, as DAS4's CoordinateCouplerConstraint does.
"""

from __future__ import annotations

import csv
import importlib.util
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest

from master.fmu import declaration
from tests.conftest import REFERENCE

HUMAN = Path(__file__).resolve().parents[2] / "fmu_sources" / "human"
MODEL = HUMAN / "resources" / "human.xml"
MAPPING = HUMAN / "muscle_mapping.csv"
OSIM = REFERENCE / "das4_v4.osim"


def _load_converter():
    spec = importlib.util.spec_from_file_location("convert_osim", HUMAN / "convert_osim.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module   # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


CONVERTER = _load_converter()
C = CONVERTER.C  # OpenSim -> MuJoCo axes, as the converter uses them
DECLARATION = declaration.load(HUMAN / "model.yaml")
JOINTS = DECLARATION.names("joint")
SEGMENTS = {"clavicle": "clavicle_r", "scapula": "scapula_r", "humerus": "humerus_r", "ulna": "ulna_r",
            "radius": "radius_r", "hand": "palm"}

needs_osim = pytest.mark.skipif(not OSIM.is_file(), reason=f"reference model {OSIM} not found")


def mapping_rows() -> list[dict]:
    with open(MAPPING, newline="") as handle:
        return list(csv.DictReader(line for line in handle if not line.startswith("#")))


@pytest.fixture(scope="module")
def mj():
    model = mujoco.MjModel.from_xml_path(str(MODEL))
    return model, mujoco.MjData(model)


def workspace_postures(model: mujoco.MjModel, count: int = 24) -> np.ndarray:
    """Postures spread over the drilling workspace around the home posture (fixed seed).

    The girdle varies by +-0.08 rad about home (it glides little while the arm moves in front of the
    body); the upper arm over elevation planes from abduction to flexion and 0.3-1.3 rad elevation,
    the elbow over 35-120 deg, the forearm over most of pronation, the wrist over +-29 deg.
    """
    rng = np.random.default_rng(20180101)
    home = model.key("home").qpos
    lower = [0.7, 0.3, -0.9, 0.6, 0.4, -0.5]
    upper = [1.6, 1.3, 0.3, 2.1, 1.9, 0.5]
    postures = []
    for _ in range(count):
        q = home.copy()
        q[:6] += rng.uniform(-0.08, 0.08, 6)
        q[6:] = rng.uniform(lower, upper)
        postures.append(np.clip(q, model.jnt_range[:, 0] + 1e-3, model.jnt_range[:, 1] - 1e-3))
    return np.array(postures)


def tendon_jacobian(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """Dense d(tendon length)/dq from MuJoCo's sparse ten_J."""
    jacobian = np.zeros((model.ntendon, model.nv))
    mujoco.mju_sparse2dense(jacobian, data.ten_J, model.ten_J_rownnz, model.ten_J_rowadr, model.ten_J_colind)
    return jacobian


class Das4:
    """DAS4 in OpenSim, posed by the MuJoCo joint values."""

    def __init__(self):
        import opensim

        opensim.Logger.setLevelString("error")
        self.model = opensim.Model(str(OSIM))
        rows = mapping_rows()
        for row in rows:   # the wraps the mapping leaves out of an element's path
            wraps = self.model.getMuscles().get(row["representative"]).getGeometryPath().getWrapSet()
            for name in row["without_wraps"].split():
                names = [wraps.get(i).getWrapObjectName() for i in range(wraps.getSize())]
                wraps.remove(names.index(name))
        self.state = self.model.initSystem()
        self.coordinates = self.model.getCoordinateSet()
        self.elements = [row["element"] for row in rows]
        self.muscles = [self.model.getMuscles().get(row["representative"]) for row in rows]

    def pose(self, q: np.ndarray) -> None:
        for name, value in zip(JOINTS, q):
            if name == "RC_x":   # DAS4: radiocarpal flexion, midcarpal coupled at half of it
                self.coordinates.get("flexion").setValue(self.state, value, False)
                self.coordinates.get("proximal_distal_r3").setValue(self.state, 0.5 * value, False)
            else:
                self.coordinates.get(name).setValue(self.state, value, False)
        self.model.realizePosition(self.state)

    def lengths(self) -> np.ndarray:
        return np.array([m.getLength(self.state) for m in self.muscles])

    def moment_arms(self, q: np.ndarray) -> np.ndarray:
        """r = -dl/dq: OpenSim's solver for DAS3's coordinates, central differences for the coupled wrist."""
        arms = np.zeros((len(self.muscles), len(JOINTS)))
        self.pose(q)
        for j, name in enumerate(JOINTS[:-1]):
            coordinate = self.coordinates.get(name)
            arms[:, j] = [m.computeMomentArm(self.state, coordinate) for m in self.muscles]
        h = 1e-5
        for sign in (1.0, -1.0):
            shifted = q.copy()
            shifted[-1] += sign * h
            self.pose(shifted)
            arms[:, -1] -= sign * self.lengths() / (2 * h)
        self.pose(q)
        return arms

    def origin(self, body: str) -> np.ndarray:
        p = self.model.getBodySet().get(body).getPositionInGround(self.state)
        return C @ np.array([p.get(k) for k in range(3)])


@pytest.fixture(scope="module")
def comparison(mj):
    """Lengths, moment arms and segment origins of both models over the workspace postures."""
    if not OSIM.is_file():
        pytest.skip(f"reference model {OSIM} not found")
    model, data = mj
    das4 = Das4()
    postures = workspace_postures(model)
    result = {"mj_length": [], "os_length": [], "mj_arm": [], "os_arm": [], "origin_error": []}
    for q in postures:
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        result["mj_length"].append(data.ten_length.copy())
        result["mj_arm"].append(-tendon_jacobian(model, data))
        result["os_arm"].append(das4.moment_arms(q))
        result["os_length"].append(das4.lengths())
        result["origin_error"].append([np.linalg.norm(das4.origin(b) - data.body(s).xpos)
                                       for s, b in SEGMENTS.items()])
    return {"elements": das4.elements, **{k: np.array(v) for k, v in result.items()}}


# --------------------------------------------------------------------------------------------------
# Against OpenSim


@needs_osim
def test_segment_origins_match_opensim(comparison):
    errors = comparison["origin_error"]          # postures x segments [m]
    # DAS3's chain is reproduced exactly; the hand's single wrist hinge stands in for DAS4's
    # two-stage flexion (2.5 mm at the end of the range, less within the +-0.5 rad used here)
    assert errors[:, :5].max() < 1e-6
    assert errors[:, 5].max() < 1.0e-3


@needs_osim
def test_musculotendon_lengths_match_opensim(comparison):
    relative = np.abs(comparison["mj_length"] - comparison["os_length"]) / comparison["os_length"]
    worst = relative.max(axis=0)
    largest = sorted(zip(comparison["elements"], worst), key=lambda item: -item[1])[:5]
    report = ", ".join(f"{element} {100 * w:.1f} %" for element, w in largest)
    print(f"\nlargest length differences: {report}")
    assert worst.max() < 0.05, report


@needs_osim
def test_moment_arms_match_opensim(comparison):
    """>= 90 % of the (element, DoF) pairs with |r| > 5 mm agree within 3 mm or 20 % at every posture."""
    reference, ours = comparison["os_arm"], comparison["mj_arm"]
    relevant = np.abs(reference) > 0.005
    error = np.abs(ours - reference)
    within = (error <= 0.003) | (error <= 0.2 * np.abs(reference))
    pairs, outside = 0, []
    for i, element in enumerate(comparison["elements"]):
        for j, joint in enumerate(JOINTS):
            mask = relevant[:, i, j]
            if not mask.any():
                continue
            pairs += 1
            if not within[mask, i, j].all():
                k = np.flatnonzero(mask)[np.argmax(error[mask, i, j])]
                outside.append(f"{element}/{joint}: {within[mask, i, j].mean():.0%} of {mask.sum()} postures "
                               f"within, worst {1000 * ours[k, i, j]:+.1f} mm vs OpenSim "
                               f"{1000 * reference[k, i, j]:+.1f} mm")
    print(f"\n{pairs - len(outside)} of {pairs} (element, DoF) pairs within tolerance; outside:")
    print("  " + "\n  ".join(outside))
    assert pairs >= 150
    assert (pairs - len(outside)) / pairs >= 0.90


# --------------------------------------------------------------------------------------------------
# The model itself


def test_muscle_jacobian_is_minus_length_gradient(mj):
    """J_M = -dl_M/dq: MuJoCo's tendon Jacobian against central differences of the tendon lengths."""
    model, data = mj
    h = 1e-6
    for q in workspace_postures(model, 4):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        jacobian_m = -tendon_jacobian(model, data)
        numeric = np.zeros_like(jacobian_m)
        for j in range(model.nv):
            for sign in (1.0, -1.0):
                data.qpos[:] = q
                data.qpos[j] += sign * h
                mujoco.mj_kinematics(model, data)
                mujoco.mj_tendon(model, data)
                numeric[:, j] -= sign * data.ten_length / (2 * h)
        np.testing.assert_allclose(jacobian_m, numeric, atol=1e-6)


def test_joints_tendons_and_sites(mj):
    """The model file's hinges and tendons are model.yaml's joints and muscles, in order."""
    model, _ = mj
    assert [model.joint(j).name for j in range(model.njnt)] == JOINTS
    assert [model.tendon(i).name for i in range(model.ntendon)] == DECLARATION.names("muscle")
    assert all(model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE) and all(model.jnt_limited)
    assert [model.body(b).name for b in range(1, model.nbody)] == list(SEGMENTS)
    assert model.ntendon == 42 and model.nuser_tendon == 6
    assert [model.tendon(i).name for i in range(model.ntendon)] == [r["element"] for r in mapping_rows()]
    fmax, optimal, slack, pennation, vmax, passive_slack = model.tendon_user.T
    assert np.all(fmax > 0) and np.all(optimal > 0) and np.all(slack > 0) and np.all(vmax == 10)
    assert np.all((pennation >= 0) & (pennation < 0.5))
    assert set(np.round(passive_slack, 3)) <= {1.0, 1.1, 1.15, 1.2, 1.3, 1.4, 1.5, 1.6}
    for name in ("hand_grip", "TS", "AI", "conoid_clavicle", "conoid_scapula", "thorax_ellipsoid"):
        model.site(name)
    ellipsoid = model.site("thorax_ellipsoid")
    assert ellipsoid.type == mujoco.mjtGeom.mjGEOM_ELLIPSOID
    # DAS3 radii (0.147, 0.2079, 0.0944) along OpenSim's x, y, z become MuJoCo's x, z, y
    # DAS3 real-time model, thorax frame: centre (0, -0.1486, 0.0591), radii (0.147, 0.2079, 0.0944).
    np.testing.assert_allclose(ellipsoid.size, np.abs(C @ [0.147, 0.2079, 0.0944]))
    np.testing.assert_allclose(ellipsoid.pos, C @ [0.0, -0.1486, 0.0591], atol=1e-12)
    assert model.opt.timestep == 0.0005 and model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert not model.geom_contype.any() and not model.geom_conaffinity.any()


@needs_osim
def test_passive_slack_is_where_the_representatives_passive_curve_rises(mj):
    """DAS stretches one passive force-length curve per element by a passive slack length."""
    model, _ = mj
    root = ET.parse(OSIM).getroot()
    for row, value in zip(mapping_rows(), model.tendon_user[:, 5]):
        curve = root.find(f".//*[@name='{row['representative']}']"
                          "//SimmSpline[@name='passive_force_length_curve']")
        x = [float(v) for v in curve.find("x").text.split()]
        y = [float(v) for v in curve.find("y").text.split()]
        start = next(x[i] for i in range(len(y) - 1) if y[i] == 0 and y[i + 1] > 0)
        assert value == pytest.approx(start, abs=1e-9), row["element"]


def test_group_strength_is_kept(mj):
    """Each element carries its group's total Fmax; together they hold every DAS3 element once."""
    table = REFERENCE / "das3_muscles.csv"
    if not table.is_file():
        pytest.skip(f"reference table {table} not found")
    with open(table, newline="") as handle:
        das3 = {row["name"]: float(row["Fmax_N"]) for row in csv.DictReader(handle)}
    model, _ = mj
    rows = mapping_rows()
    sources = [s for row in rows for s in row["sources"].split()]
    assert len(sources) == len(set(sources)) and set(das3) <= set(sources)
    assert sorted(set(sources) - set(das3)) == ["ECRB", "ECRL", "ECU", "FCR", "FCU"]
    for i, row in enumerate(rows):
        if row["element"] not in ("ECRB", "ECRL", "ECU", "FCR", "FCU"):
            total = sum(das3[s] for s in row["sources"].split())
            assert model.tendon_user[i, 0] == pytest.approx(total, abs=0.01)


def _distance_to_ellipsoid(point, centre, radii) -> float:
    """Signed distance from the ellipsoid surface, first order in the algebraic distance."""
    scaled = (point - centre) / radii
    f = np.linalg.norm(scaled)
    gradient = scaled / (radii * f)
    return float((f - 1.0) / np.linalg.norm(gradient))


def test_home_posture(mj):
    """Pre-drilling posture: scapula on the thorax, elbow ~90 deg, grip in front of and 0.1-0.2 m
    below the shoulder."""
    model, data = mj
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    ellipsoid = model.site("thorax_ellipsoid")
    for point in ("TS", "AI"):
        assert abs(_distance_to_ellipsoid(data.site(point).xpos, ellipsoid.pos, ellipsoid.size)) < 0.002
    assert np.all(data.qpos >= model.jnt_range[:, 0]) and np.all(data.qpos <= model.jnt_range[:, 1])
    assert abs(data.joint("EL_x").qpos[0] - np.pi / 2) < 0.2
    grip = data.site("hand_grip").xpos - data.body("humerus").xpos
    assert grip[0] > 0.3 and -0.2 <= grip[2] <= -0.1


@pytest.fixture(scope="module")
def converter():
    return CONVERTER


@needs_osim
def test_converter_output_is_committed(converter, tmp_path):
    """The committed human.xml is what convert_osim.py makes of the reference model and the mapping."""
    assert converter.main(["--osim", str(OSIM), "--out", str(tmp_path / "human.xml")]) == 0
    assert (tmp_path / "human.xml").read_text() == MODEL.read_text()


@needs_osim
def test_converter_reports_bad_input(converter, tmp_path, capsys):
    assert converter.main(["--osim", str(tmp_path / "missing.osim"), "--out", str(tmp_path / "a.xml")]) == 2
    bad = tmp_path / "mapping.csv"
    bad.write_text(MAPPING.read_text().replace("delt_mid,delt_scap_8,8.6326", "delt_mid,delt_scap_8,8.0"))
    assert converter.main(["--osim", str(OSIM), "--mapping", str(bad), "--out", str(tmp_path / "b.xml")]) == 1
    errors = capsys.readouterr().err.splitlines()
    assert "missing.osim not found" in errors[0] and "delt_mid" in errors[1]
    assert not (tmp_path / "a.xml").exists() and not (tmp_path / "b.xml").exists()
