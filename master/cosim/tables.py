"""Table inputs: the value of a sampled signal at any time, as every part of the project reads it.

Between rows a table is interpolated linearly, or held at the earlier row (``hold``); outside its
time span the first or last row holds. The C executor (native.c, ``apply_table``) computes the same
numbers with the same arithmetic.
"""

from __future__ import annotations

import numpy as np


def interpolate(times: np.ndarray, values: np.ndarray, t: float | np.ndarray,
                hold: bool = False) -> np.ndarray:
    """A table's value at ``t`` (a time, or an array of times).

    ======  =====================================================================================
    times   the table's times, strictly increasing (n)
    values  its values, one row per time (n x width)
    t       the time(s) asked for [s]
    hold    hold the earlier row between rows instead of interpolating linearly
    ======  =====================================================================================

    Returns one row (width) for a scalar ``t``, or one row per time asked for.
    """
    if np.ndim(t) == 0:
        return _at(times, values, float(t), hold)
    return np.array([_at(times, values, float(x), hold) for x in np.asarray(t)]).reshape(
        len(t), *values.shape[1:])


def _at(times: np.ndarray, values: np.ndarray, t: float, hold: bool) -> np.ndarray:
    i = int(np.searchsorted(times, t, side="right"))
    if i == 0:
        return values[0]
    if i == len(times):
        return values[-1]
    if hold:
        return values[i - 1]
    w = (t - times[i - 1]) / (times[i] - times[i - 1])
    return values[i - 1] + w * (values[i] - values[i - 1])
