"""What the human model's joint coordinates mean, for labels.

The coordinates are those of the Delft Shoulder and Elbow Model (DAS3/DAS4, das4_v4.osim) as the
human FMU's model keeps them (fmu_sources/human/resources/human.xml), in its qpos order, which is
the order of ``human.q_H``: three rotations each of the sternoclavicular (SC), acromioclavicular (AC)
and glenohumeral (GH) joints, then the elbow, the forearm and the wrist.
"""

from __future__ import annotations

JOINT_MEANINGS = {
    "SC_y": "clavicle protraction",
    "SC_z": "clavicle elevation",
    "SC_x": "clavicle axial rotation",
    "AC_y": "scapula protraction",
    "AC_z": "scapula lateral rotation",
    "AC_x": "scapula tilt",
    "GH_y": "plane of elevation",
    "GH_z": "humeral elevation",
    "GH_yy": "humeral axial rotation",
    "EL_x": "elbow flexion",
    "PS_y": "forearm pronation",
    "RC_x": "wrist flexion",
}
JOINTS = list(JOINT_MEANINGS)     # the order of human.q_H


def joint_label(name: str) -> str:
    """``GH_z`` -> ``GH_z (humeral elevation)``; a name the table does not know stays as it is."""
    meaning = JOINT_MEANINGS.get(name)
    return f"{name} ({meaning})" if meaning else name
