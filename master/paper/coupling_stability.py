"""Stability of the coupling spring under a co-simulation exchange: two masses joined by k, d.

One axis of the coupling (eq. 13-14) between the hand (mass m1) and the handle (mass m2), each side
integrating the spring implicitly against its partner as the side FMUs do
(``fmu_sources/shared/mujoco_model.c``): within a communication step H side i takes n_i
semi-implicit Euler steps, the force at the end of each, and sees the partner as

- ``anchor``: the spring anchored at the partner's pose of the communication point, moved on at the
  partner's twist of that point when the side predicts (the exoskeleton, ``v_Hc``), the damper
  against the partner's twist of that point (the FMUs' default);
- ``partner_mass``: a free mass m_partner started at the partner's pose and twist of the
  communication point, kept unaccelerated there by its other forces, and moved by the change of the
  spring force within the step; the side integrates it with itself, implicitly.

``step_map`` returns the linear map of the state (x1, v1, x2, v2) over one communication step under
a Jacobi (both sides step on the states of the step's start) or Gauss-Seidel (the hand first, the
handle then on the hand's new state, as the paper's topology orders them) exchange; its spectral
radius on the difference mode (the rigid-body pair of eigenvalues at 1 left out) tells whether the
exchange is stable. docs/coupling_and_process.md gives the numbers for the paper's system.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SCHEMES = ("anchor", "partner_mass")


@dataclass(frozen=True)
class Side:
    """One side of the coupling along one axis.

    | name | meaning |
    |---|---|
    | mass | effective mass [kg] or inertia [kg m^2] at the port along the axis |
    | steps | internal steps per communication step |
    | predicts | with ``anchor``: moves the spring's anchor on at the partner's twist |
    | partner_mass | with ``partner_mass``: the partner's effective mass the side assumes |
    """

    mass: float
    steps: int
    predicts: bool = False
    partner_mass: float = 0.0


def side_step(side: Side, scheme: str, k: float, d: float, H: float, own: np.ndarray,
              partner: np.ndarray, force: float) -> np.ndarray:
    """The side's (x, v) after one communication step H.

    | name | meaning |
    |---|---|
    | own, partner | (x, v) of the side and of its partner as the side received them |
    | force | the coupling force on the side at the communication point (its input) |
    """
    h = H / side.steps
    x, v = own
    xp, vp = partner
    for step in range(side.steps):
        tau = (step + 1) * h
        if scheme == "anchor":
            anchor = xp + (vp * tau if side.predicts else 0.0)
            v = (side.mass * v + h * (-k * (x - anchor) + d * vp)) / (side.mass + h * (h * k + d))
        elif scheme == "partner_mass":
            # m (v' - v) = h f', mp (vp' - vp) = h (force - f'), f' = -k (x + h v' - xp - h vp')
            # - d (v' - vp'): two linear equations in v', vp'.
            c = h * k + d
            m, mp = side.mass, side.partner_mass
            A = np.array([[m + h * c, -h * c], [-h * c, mp + h * c]])
            spring = -k * (x - xp)
            b = np.array([m * v + h * spring, mp * vp + h * (force - spring)])
            v, vp = np.linalg.solve(A, b)
            xp = xp + h * vp
        else:
            raise ValueError(f"scheme must be one of {SCHEMES}, not {scheme!r}")
        x = x + h * v
    return np.array([x, v])


def step_map(hand: Side, handle: Side, k: float, d: float, H: float, scheme: str,
             exchange: str = "jacobi") -> np.ndarray:
    """The 4x4 map of (x1, v1, x2, v2) over one communication step.

    | name | meaning |
    |---|---|
    | hand, handle | the two sides (1: hand, 2: handle) |
    | k, d | the coupling's stiffness and damping along the axis |
    | H | communication step [s] |
    | scheme | how each side sees its partner within the step (``SCHEMES``) |
    | exchange | ``jacobi`` or ``gauss_seidel`` (the hand steps first) |
    """
    def one(state: np.ndarray) -> np.ndarray:
        s1, s2 = state[:2], state[2:]
        def force_on_hand(a, b):
            return -k * (a[0] - b[0]) - d * (a[1] - b[1])
        new1 = side_step(hand, scheme, k, d, H, s1, s2, force_on_hand(s1, s2))
        seen1 = new1 if exchange == "gauss_seidel" else s1
        new2 = side_step(handle, scheme, k, d, H, s2, seen1, -force_on_hand(seen1, s2))
        return np.concatenate([new1, new2])
    return np.column_stack([one(e) for e in np.eye(4)])


def difference_radius(step: np.ndarray) -> float:
    """Spectral radius of a step map without the rigid-body pair (common position and velocity)."""
    eig = np.linalg.eigvals(step)
    rest = sorted(eig, key=lambda e: abs(e - 1.0))[2:]
    return float(max(abs(e) for e in rest))


def critical_stiffness(hand: Side, handle: Side, d: float, H: float, scheme: str,
                       exchange: str = "jacobi", k_max: float = 1e9) -> float:
    """The smallest stiffness at which the difference mode grows (inf if none up to ``k_max``).

    Scans k logarithmically (40 points per decade from 1) and bisects the first crossing.
    """
    def radius(k):
        return difference_radius(step_map(hand, handle, k, d, H, scheme, exchange))
    grid = np.logspace(0, np.log10(k_max), int(40 * np.log10(k_max)) + 1)
    below = grid[0]
    if radius(below) > 1:
        return float(below)
    for k in grid[1:]:
        if radius(k) > 1:
            lo, hi = below, k
            for _ in range(50):
                mid = np.sqrt(lo * hi)
                lo, hi = (lo, mid) if radius(mid) > 1 else (mid, hi)
            return float(hi)
        below = k
    return float("inf")
