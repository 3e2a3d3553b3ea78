"""Table inputs: the value of a sampled signal at any time, as every part of the project reads it.

Between rows a table is interpolated linearly, or held at the earlier row (``hold``); outside its
time span the first or last row holds. The C executor (native.c, ``apply_table``) computes the same
numbers with the same arithmetic.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pandas as pd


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
    t = np.asarray(t, dtype=float)
    i = np.searchsorted(times, t, side="right")
    before, after = np.clip(i - 1, 0, len(times) - 1), np.clip(i, 0, len(times) - 1)
    rows = values[before].astype(float)
    between = (i > 0) & (i < len(times))
    if not hold and between.any():
        b, a = before[between], after[between]
        w = (t[between] - times[b]) / (times[a] - times[b])
        rows[between] = values[b] + w.reshape(-1, *[1] * (values.ndim - 1)) * (values[a] - values[b])
    rows[i == 0] = values[0]
    return rows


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


def read(path: Path) -> pd.DataFrame:
    """A table file (CSV or Parquet) as a frame, read once while the file stays as it is (a sweep
    binds the same tables for every sample). The frame is shared: do not change it."""
    path = Path(path).resolve()
    stat = path.stat()
    return _read(path, stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=16)
def _read(path: Path, mtime_ns: int, size: int) -> pd.DataFrame:
    return pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
