"""Bounded linear least squares, min |A x - b|^2 subject to 0 <= x <= 1, by a primal active set
warm-started from a guess (the previous sample's solution in a static optimization), where a motion's
samples differ little and most bounds stay as they were.

For A of full column rank the problem is strictly convex and its solution unique: the same one
scipy's BVLS finds (tests/master/paper/test_box_least_squares.py compares them), in one or two
linear solves per sample instead of many. The solver works on the normal equations H = A^T A,
g = A^T b; a caller whose A is tall and structured (the static optimization's torque rows over an
identity) forms them itself with :func:`solve_normal`.
"""

from __future__ import annotations

import numpy as np

MAX_PASSES = 200


def solve(A: np.ndarray, b: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
    """The x in [0, 1]^n that minimises |A x - b|^2.

    ======  ================================================================================
    A       m x n, of full column rank
    b       m
    guess   a starting point (clipped into the box); default: all at 0
    ======  ================================================================================
    """
    return solve_normal(A.T @ A, A.T @ b, guess)


def solve_normal(H: np.ndarray, g: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
    """The x in [0, 1]^n that minimises x^T H x - 2 g^T x: the same problem as :func:`solve`'s with
    H = A^T A and g = A^T b, given by its normal equations (cheaper to form where A is tall).

    ======  ================================================================================
    H       n x n, symmetric positive definite
    g       n
    guess   a starting point (clipped into the box); default: all at 0
    ======  ================================================================================
    """
    n = H.shape[0]
    x = np.zeros(n) if guess is None else np.clip(np.asarray(guess, dtype=float), 0.0, 1.0)
    # Variables strictly inside the box are free; those on a bound stay there until released.
    free = (x > 0.0) & (x < 1.0)
    for _ in range(MAX_PASSES):
        target = _free_optimum(H, g, x, free)
        # x lies in the box, so a free target outside it is a step towards the bound it crosses
        blocked = free & ((target < 0) | (target > 1))
        if blocked.any():
            x, first = _move_to_first_bound(x, target, blocked)
            free[first] = False
            continue
        x = target
        # KKT: a variable on a bound stays there only if the gradient pushes it outwards.
        gradient = H @ x - g
        wants_in = ~free & (((x <= 0.0) & (gradient < 0)) | ((x >= 1.0) & (gradient > 0)))
        if not wants_in.any():
            return x
        free[np.flatnonzero(wants_in)[np.argmax(np.abs(gradient[wants_in]))]] = True
    return _bvls(H, g)


def _move_to_first_bound(x: np.ndarray, target: np.ndarray, blocked: np.ndarray) -> tuple[np.ndarray, int]:
    """x moved towards target until the first blocked variable reaches its bound (put exactly on it),
    and that variable's index."""
    step = target - x
    room = np.where(step[blocked] < 0, x[blocked] / -step[blocked], (1.0 - x[blocked]) / step[blocked])
    first = np.flatnonzero(blocked)[np.argmin(room)]
    moved = np.clip(x + room.min() * step, 0.0, 1.0)
    moved[first] = 0.0 if step[first] < 0 else 1.0
    return moved, first


def _free_optimum(H: np.ndarray, g: np.ndarray, x: np.ndarray, free: np.ndarray) -> np.ndarray:
    """x with its free variables at the unconstrained optimum, the others kept."""
    target = x.copy()
    if free.any():
        rows = H[free]
        # the fixed variables' pull on the free ones: their columns of H times their (bound) values
        rhs = g[free] - rows @ np.where(free, 0.0, x)
        target[free] = np.linalg.solve(rows[:, free], rhs)
    return target


def _bvls(H: np.ndarray, g: np.ndarray) -> np.ndarray:
    """scipy's BVLS on the least-squares form |R x - R^-T g|^2 of the problem (H = R^T R)."""
    from scipy.optimize import lsq_linear  # a slow import, for a case that should not happen

    L = np.linalg.cholesky(H)
    return np.clip(lsq_linear(L.T, np.linalg.solve(L, g), bounds=(0.0, 1.0), method="bvls").x, 0.0, 1.0)
