"""Bounded linear least squares, min |A x - b|^2 subject to 0 <= x <= 1, by a primal active set
warm-started from a guess (the previous sample's solution in a static optimization), where a motion's
samples differ little and most bounds stay as they were.

For A of full column rank the problem is strictly convex and its solution unique: the same one
scipy's BVLS finds (tests/master/paper/test_box_least_squares.py compares them), in one or two
linear solves per sample instead of many.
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
    H, g = A.T @ A, A.T @ b
    n = H.shape[0]
    x = np.zeros(n) if guess is None else np.clip(np.asarray(guess, dtype=float), 0.0, 1.0)
    # Variables strictly inside the box are free; those on a bound stay there until released.
    free = (x > 0.0) & (x < 1.0)
    for _ in range(MAX_PASSES):
        target = _free_optimum(H, g, x, free)
        step = target - x
        blocked = free & (((step < 0) & (target < 0)) | ((step > 0) & (target > 1)))
        if blocked.any():
            # Move towards the free optimum until the first free variable reaches a bound.
            room = np.where(step[blocked] < 0, x[blocked] / -step[blocked],
                            (1.0 - x[blocked]) / step[blocked])
            first = np.flatnonzero(blocked)[np.argmin(room)]
            x = np.clip(x + room.min() * step, 0.0, 1.0)
            x[first] = 0.0 if step[first] < 0 else 1.0
            free[first] = False
            continue
        x = target
        # KKT: a variable on a bound stays there only if the gradient pushes it outwards.
        gradient = H @ x - g
        wants_in = ~free & (((x <= 0.0) & (gradient < 0)) | ((x >= 1.0) & (gradient > 0)))
        if not wants_in.any():
            return x
        free[np.flatnonzero(wants_in)[np.argmax(np.abs(gradient[wants_in]))]] = True
    from scipy.optimize import lsq_linear  # a slow import, for a case that should not happen

    return np.clip(lsq_linear(A, b, bounds=(0.0, 1.0), method="bvls").x, 0.0, 1.0)


def _free_optimum(H: np.ndarray, g: np.ndarray, x: np.ndarray, free: np.ndarray) -> np.ndarray:
    """x with its free variables at the unconstrained optimum, the others kept."""
    target = x.copy()
    if free.any():
        fixed = ~free
        rhs = g[free] - H[np.ix_(free, fixed)] @ x[fixed]
        target[free] = np.linalg.solve(H[np.ix_(free, free)], rhs)
    return target
