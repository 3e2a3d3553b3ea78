"""The scapulohumeral rhythm of de Groot & Brand (2001), for the demonstration's inverse kinematics.

de Groot, J. H. & Brand, R. (2001), "A three-dimensional regression model of the shoulder rhythm",
Clinical Biomechanics 16(9), 735-743, regress the clavicle's and the scapula's orientation in the
thorax on the humerus's, all as DAS3 Euler angles in the DAS thorax frame (x lateral, y up,
z posterior): the clavicle and the scapula y-z-x (protraction, elevation / lateral rotation,
axial rotation / tilt), the humerus y-z-y (plane of elevation H_y, elevation H_z). The regression
DAS3 uses for its postures, in degrees per degree of humeral angle,

    C_y = -4.983 + 0.120 H_y - 0.242 H_z + 0.851 C0_y
    C_z =  3.917 - 0.046 H_y + 0.123 H_z + 0.493 C0_z
    S_y = -1.203 + 0.140 H_y - 0.049 H_z + 0.901 S0_y
    S_z =  3.095 - 0.079 H_y + 0.396 H_z + 0.414 S0_z      (S_z: the scapula's upward rotation)
    S_x =  0.659 - 0.028 H_y + 0.184 H_z + 0.886 S0_x

has a subject's rest posture C0, S0 (arm hanging) in its constant terms. The model's home posture is
DAS's default fitted onto the thorax (docs/human_model.md), not that rest posture, so the rhythm is
applied as the regression's slopes from home: G(q) - G(home) = S (H(q) - H(home)), G the five
girdle angles, H = (H_y, H_z). The clavicle's axial rotation C_x is not regressed; the thorax
contact and the conoid ligament determine it (as DAS3 derives it from the scapula).

The MuJoCo world is the DAS thorax frame turned by C: (x, y, z) -> (-z, -x, y) (docs/human_model.md),
and every body frame is parallel to the world at zero joint angles, so a body's rotation in the DAS
frame is C^T R C with R its MuJoCo orientation.
"""

from __future__ import annotations

import mujoco
import numpy as np

# Rows C_y, C_z, S_y, S_z, S_x; columns H_y, H_z (de Groot & Brand 2001, as DAS3 uses them).
SLOPES = np.array([[0.120, -0.242],
                   [-0.046, 0.123],
                   [0.140, -0.049],
                   [-0.079, 0.396],
                   [-0.028, 0.184]])
GIRDLE_ANGLES = ("clavicle protraction C_y", "clavicle elevation C_z", "scapula protraction S_y",
                 "scapula upward rotation S_z", "scapula tilt S_x")
TO_DAS = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # C: DAS -> MuJoCo
BODIES = ("clavicle", "scapula", "humerus")


def yzx_angles(R: np.ndarray) -> np.ndarray:
    """Euler angles (y, z, x) of R = R_y R_z R_x, z in [-90, 90] deg."""
    return np.array([np.arctan2(-R[2, 0], R[0, 0]), np.arcsin(np.clip(R[1, 0], -1.0, 1.0)),
                     np.arctan2(-R[1, 2], R[1, 1])])


def yzy_angles(R: np.ndarray) -> np.ndarray:
    """Euler angles (y, z, y') of R = R_y R_z R_y', z in [0, 180] deg."""
    return np.array([np.arctan2(R[2, 1], -R[0, 1]), np.arccos(np.clip(R[1, 1], -1.0, 1.0)),
                     np.arctan2(R[1, 2], R[1, 0])])


class ShoulderRhythm:
    """Thorax-frame angles of the clavicle, scapula and humerus of a MuJoCo model of DAS's shoulder,
    and the deviation of a posture from the rhythm."""

    def __init__(self, model: mujoco.MjModel, q_home: np.ndarray):
        """``model`` with bodies clavicle, scapula and humerus; ``q_home`` the posture the rhythm
        starts from [rad]."""
        self.model = model
        self.data = mujoco.MjData(model)
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in BODIES]
        missing = [b for b, i in zip(BODIES, ids) if i < 0]
        if missing:
            raise ValueError(f"the model has no body {', '.join(missing)} (the shoulder rhythm's)")
        self.bodies = ids
        self.home_girdle, self.home_humerus = self.angles(q_home)

    def angles_of(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """(G, H) of the posture whose kinematics ``data`` holds: the girdle angles C_y, C_z, S_y,
        S_z, S_x and the humerus's H_y, H_z in the thorax [rad]."""
        clavicle, scapula, humerus = (TO_DAS.T @ data.xmat[b].reshape(3, 3) @ TO_DAS
                                      for b in self.bodies)
        c, s, h = yzx_angles(clavicle), yzx_angles(scapula), yzy_angles(humerus)
        return np.array([c[0], c[1], s[0], s[1], s[2]]), h[:2]

    def angles(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(G, H) at the joint angles q."""
        self.data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self.data)
        return self.angles_of(self.data)

    def angles_along(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(G, H) of each posture of q (N x nq): girdle angles N x 5, humerus angles N x 2."""
        pairs = [self.angles(row) for row in np.atleast_2d(q)]
        return np.array([g for g, _ in pairs]), np.array([h for _, h in pairs])

    def deviation(self, q: np.ndarray) -> np.ndarray:
        """G(q) - G(home) - S (H(q) - H(home)) [rad]: how far the girdle is from the rhythm."""
        girdle, humerus = self.angles(q)
        return girdle - self.home_girdle - SLOPES @ (humerus - self.home_humerus)

    def deviation_jacobian(self, q: np.ndarray, step: float = 1e-7) -> tuple[np.ndarray, np.ndarray]:
        """The deviation at q and its derivative (5 x nq) by forward differences."""
        r = self.deviation(q)
        jacobian = np.empty((r.size, q.size))
        for j in range(q.size):
            shifted = q.copy()
            shifted[j] += step
            jacobian[:, j] = (self.deviation(shifted) - r) / step
        return r, jacobian


def upward_rotation(model: mujoco.MjModel, q: np.ndarray, q_home: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Thoracohumeral elevation H_z and the scapula's upward rotation S_z [rad] of each posture of
    q (N, nq), for reporting the rhythm a motion follows."""
    girdle, humerus = ShoulderRhythm(model, q_home).angles_along(q)
    return humerus[:, 1], girdle[:, 3]
