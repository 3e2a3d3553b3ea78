"""Generate the exoskeleton's MuJoCo model (resources/exoskeleton.xml) from the 3rd Arm's MDH table.

    python fmu_sources/exoskeleton/make_model.py [--out PATH]

Kinematics: the modified Denavit-Hartenberg table (Khalil-Kleinfinger) of the KAS5 "3rd Arm"
(Schappler, Lilge, Haddadin, IFToMM WC 2019, and its companion code KAS5m2_parameter_mdh.m).
The MDH transform of joint j is T_j = Rx(alpha_j) Tx(a_j) Rz(theta_j + q_j) Tz(d_j). Rz(q) and Tz(d)
commute, so T_j = [Rx(alpha_j) Tx(a_j) Rz(theta_j) Tz(d_j)] Rz(q_j): each MuJoCo body is MDH frame j,
placed in its parent at pos = (a, -d sin(alpha), d cos(alpha)) and quat = Rx(alpha) Rz(theta), with
its hinge about the body's own z axis through its origin. Body frames therefore coincide with the
MDH frames for every q. The gear-coupled frame 6 of the 7-joint table is kept rigid (q6' = 0), and
MDH joint 7 is the paper's forearm rotation q6.

Dynamics: the source's guessed values (each link 0.4 kg, a thin rod with its centre of mass at
mid-length) and its drill (4.2 kg at the tool frame, the body `tool`). Sites: `handle` (E_c) and
`tool_tip` (E_e) on the tool frame, and the two ends of the gravity spring, a spatial tendon.
docs/exoskeleton.md explains every choice.

Values that are FMU parameters (base pose, payload, spring, friction, tool tip) are taken from the
start values in model.yaml, so this file and the FMU's defaults agree; the FMU applies the parameters
to the loaded model at initialization.
"""

from __future__ import annotations

import argparse
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import yaml

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "resources" / "exoskeleton.xml"

# Lengths of the KAS5 main chain [m] (the companion code, from the CAD model).
L1, L2, L3, L5, L11, L12, L15, L19 = 0.1010, 0.1480, 0.0480, 0.2574, 0.0430, 0.0430, 0.2658, 0.0500

# MDH rows (body, joint or None, alpha, a, theta offset, d). Frame 6 is rigid (q6' = 0).
MDH = [
    ("link1", "q1", 0.0, 0.0, -math.pi / 2, L1),
    ("link2", "q2", -math.pi / 2, 0.0, math.pi / 2, L2),
    ("link3", "q3", math.pi / 2, 0.0, 0.0, L3),
    ("link4", "q4", 0.0, L5, 0.0, 0.0),
    ("link5", "q5", 0.0, L11, 0.0, 0.0),
    ("link6", None, 0.0, L12, math.pi / 2, 0.0),
    ("link7", "q6", math.pi / 2, 0.0, 0.0, L15),
]

# Joint ranges [deg] of the 6-joint variant (KAS5_const, model 6: the 7-joint limits without q6').
JOINT_RANGE_DEG = {"q1": (-90, 45), "q2": (-45, 90), "q3": (-45, 180), "q4": (0, 90), "q5": (0, 90),
                   "q6": (-180, 180)}

# The source's guessed link masses: 0.4 kg each, thin rods, centre of mass at mid-length. Rod axis
# and length in the body frame; the moment about the rod axis is 1 % of the transverse one, as there.
LINK_MASS = 0.4
LINK_ROD = {"link1": ("z", -L1), "link2": ("z", -L2), "link3": ("x", L5), "link4": ("x", L11),
            "link5": ("x", L12), "link6": ("y", -L15)}

# Reflected rotor inertia of each joint [kg m^2]. Motor and gear data are not public: 0.005 kg m^2
# is a 1e-6 kg m^2 rotor behind a 1:70 gear. It also keeps the forearm rotation (whose own link has
# no mass in the source) well conditioned when the payload is removed.
ARMATURE = 0.005

# Tool frame in MDH frame 7, l19 along z7: x distal along the forearm axis z7, y = x7, z = y7. The
# drill, the tool tip and (until the FMU aligns it with the hand at initialization) the handle frame
# E_c use it. The hand's coupling frame H_c also has x distal along the hand.
TOOL_POS = (0.0, 0.0, L19)
TOOL_AXES = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]).T  # columns x, y, z

TIMESTEP = 0.001


def quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(R, dtype=float).ravel())
    return quat


def rot_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def mdh_body_frame(alpha: float, a: float, theta: float, d: float) -> tuple[np.ndarray, np.ndarray]:
    """Position and quaternion of MDH frame j in frame j-1 at q_j = 0."""
    pos = np.array([a, -d * math.sin(alpha), d * math.cos(alpha)])
    return pos, quat_from_matrix(rot_x(alpha) @ rot_z(theta))


def spring_anchor_pos(anchor: float, angle: float) -> np.ndarray:
    """Spring anchor in MDH frame 2: `anchor` from the q3 axis, `angle` ahead of up.

    At q1 = q2 = 0 'up' is -x2 and 'ahead' is z2; the anchor lies in the plane of frame 3's origin
    (l3 along the q3 axis z3 = -y2), where the crank point also lies.
    """
    return np.array([-anchor * math.cos(angle), -L3, anchor * math.sin(angle)])


def rod_inertia(axis: str, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Centre of mass and principal moments of a thin rod from the body origin along `axis`."""
    k = "xyz".index(axis)
    com = np.zeros(3)
    com[k] = length / 2
    transverse = LINK_MASS * length**2 / 12
    moments = np.full(3, transverse)
    moments[k] = 0.01 * transverse
    return com, moments


def fmt(values) -> str:
    """MJCF number list; round-off below 1e-12 (e.g. cos(pi/2)) is written as 0."""
    return " ".join("0" if abs(v) < 1e-12 else f"{float(v):.10g}" for v in values)


def parameter_defaults(path: Path = HERE / "model.yaml") -> dict:
    """Start values of the FMU's parameters, by name."""
    with open(path) as f:
        data = yaml.safe_load(f)
    return {v["name"]: v.get("start") for v in data["variables"] if v["causality"] == "parameter"}


def build(params: dict) -> ET.Element:
    """The MJCF tree of the exoskeleton with the given parameter values."""
    root = ET.Element("mujoco", model="exoskeleton")
    ET.SubElement(root, "compiler", angle="radian", inertiafromgeom="false", autolimits="false")
    option = ET.SubElement(root, "option", timestep=f"{TIMESTEP}", integrator="implicitfast",
                           gravity="0 0 -9.81")
    ET.SubElement(option, "flag", contact="disable", energy="enable")
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "joint", type="hinge", axis="0 0 1", limited="false",
                  armature=f"{ARMATURE}")
    ET.SubElement(default, "geom", contype="0", conaffinity="0", group="1",
                  rgba="0.45 0.47 0.5 1")
    ET.SubElement(default, "site", size="0.01", group="2")

    world = ET.SubElement(root, "worldbody")
    base_pose = params["base_pose"]
    parent = ET.SubElement(world, "body", name="base", pos=fmt(base_pose[:3]),
                           quat=fmt(base_pose[3:]))
    ET.SubElement(parent, "geom", type="sphere", size="0.04")
    friction = dict(zip(JOINT_RANGE_DEG, params["friction"]))
    for body, joint, alpha, a, theta, d in MDH:
        pos, quat = mdh_body_frame(alpha, a, theta, d)
        element = ET.SubElement(parent, "body", name=body, pos=fmt(pos), quat=fmt(quat))
        if joint:
            lo, hi = (math.radians(x) for x in JOINT_RANGE_DEG[joint])
            ET.SubElement(element, "joint", name=joint, range=fmt((lo, hi)),
                          damping=fmt([friction[joint]]))
        if body in LINK_ROD:
            axis, length = LINK_ROD[body]
            com, moments = rod_inertia(axis, length)
            ET.SubElement(element, "inertial", pos=fmt(com), mass=f"{LINK_MASS}",
                          diaginertia=fmt(moments))
            end = np.zeros(3)
            end["xyz".index(axis)] = length
            ET.SubElement(element, "geom", type="capsule", size="0.02", fromto=fmt([0, 0, 0, *end]))
        parent = element
    add_spring_sites(world, params)
    add_tool(parent, params)

    tendon = ET.SubElement(root, "tendon")
    spring = ET.SubElement(tendon, "spatial", name="spring", width="0.006", rgba="0.8 0.2 0.2 1",
                           stiffness=fmt([params["spring_stiffness"]]),
                           springlength=fmt([params["spring_rest_length"]] * 2))
    ET.SubElement(spring, "site", site="spring_anchor")
    ET.SubElement(spring, "site", site="spring_crank")
    return root


def add_spring_sites(world: ET.Element, params: dict) -> None:
    """The gravity spring's anchor on link 2 and its crank point on the upper arm (link 3)."""
    anchor = spring_anchor_pos(params["spring_anchor"], params["spring_angle"])
    ET.SubElement(world.find(".//body[@name='link2']"), "site", name="spring_anchor", pos=fmt(anchor))
    ET.SubElement(world.find(".//body[@name='link3']"), "site", name="spring_crank",
                  pos=fmt([params["spring_crank"], 0, 0]))


def add_tool(link7: ET.Element, params: dict) -> None:
    """The tool frame on the forearm-rotation link: a welded body carrying the drill (payload),
    with the handle E_c at its origin and the tool tip E_e at tool_tip_offset."""
    tool = ET.SubElement(link7, "body", name="tool", pos=fmt(TOOL_POS),
                         quat=fmt(quat_from_matrix(TOOL_AXES)))
    ET.SubElement(tool, "inertial", pos=fmt(params["payload_offset"]),
                  mass=fmt([params["payload_mass"]]), diaginertia=fmt(params["payload_inertia"]))
    ET.SubElement(tool, "site", name="handle", rgba="0.1 0.7 0.1 1")
    ET.SubElement(tool, "site", name="tool_tip", pos=fmt(params["tool_tip_offset"]),
                  rgba="0.8 0.1 0.1 1")
    ET.SubElement(tool, "geom", type="box", size="0.08 0.03 0.04")
    ET.SubElement(tool, "geom", type="cylinder", size="0.006",
                  fromto=fmt([0.08, 0, 0, *params["tool_tip_offset"]]))


def mjcf(params: dict) -> str:
    """The text of resources/exoskeleton.xml for the given parameter values."""
    root = build(params)
    ET.indent(root)
    header = "<!-- Generated by fmu_sources/exoskeleton/make_model.py: do not edit. -->\n"
    return header + ET.tostring(root, encoding="unicode") + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="MJCF file to write")
    args = parser.parse_args(argv)
    args.out.write_text(mjcf(parameter_defaults()))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
