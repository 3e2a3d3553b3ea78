"""Table inputs: the value of a sampled signal at any time, as every part of the project reads it.

Between rows a table is interpolated linearly, or held at the earlier row (``hold``); outside its
time span the first or last row holds. A run's table inputs are applied by native.c's
``native_apply_table`` in both executors (:mod:`master.kernels`); :func:`interpolate` computes
the same numbers with the same arithmetic, for many times at once (the report, the table FMU).
"""

from __future__ import annotations

import functools
from pathlib import Path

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
        return interpolate(times, values, np.array([float(t)]), hold)[0]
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


class TableFile:
    """A table file's columns by name: a number column as floats (an empty cell NaN), any other
    column as its cells' text (an empty cell None), each in the file's row order."""

    def __init__(self, columns: dict[str, np.ndarray]):
        self._columns = columns

    @property
    def names(self) -> list[str]:
        """The column names, in the file's order."""
        return list(self._columns)

    def __getitem__(self, name: str) -> np.ndarray:
        return self._columns[name]

    def __len__(self) -> int:
        return len(next(iter(self._columns.values()), ()))

    def is_numeric(self, name: str) -> bool:
        """Whether every cell of the column is a number or empty."""
        return self._columns[name].dtype.kind == "f"


def read(path: Path) -> TableFile:
    """A table file (CSV or Parquet), read once while the file stays as it is (a sweep binds the
    same tables for every sample). The table is shared: do not change its columns."""
    path = Path(path).resolve()
    stat = path.stat()
    return _read(path, stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=16)
def _read(path: Path, mtime_ns: int, size: int) -> TableFile:
    # Arrow, not pandas: it parses each number to the nearest double (the bits the result writer's
    # shortest text stands for), and a run need not load pandas.
    import pyarrow as pa

    from master.cosim import arrow_columns

    if path.suffix == ".parquet":
        import pyarrow.parquet as pq
        table = pq.read_table(path)
    else:
        import pyarrow.csv
        table = pyarrow.csv.read_csv(   # in this thread: a table is small, and a fork keeps no threads
            path, read_options=pyarrow.csv.ReadOptions(use_threads=False),
            convert_options=pyarrow.csv.ConvertOptions(strings_can_be_null=True))
    columns = {}
    for name, column in zip(table.column_names, table.columns):
        kind = column.type
        if pa.types.is_integer(kind) or pa.types.is_floating(kind) or pa.types.is_boolean(kind) \
                or pa.types.is_null(kind):
            columns[name] = arrow_columns.to_numpy(column)
        else:   # text: binding says which cell is not a number
            columns[name] = np.array(column.cast(pa.string()).to_pylist(), dtype=object)
    return TableFile(columns)
