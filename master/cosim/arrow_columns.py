"""Number columns between numpy and Arrow, the format the result files are written and the table files
read in, by their memory rather than Arrow's own numpy conversions: those load pandas, which a run
otherwise does not need (and whose loading would make up a large share of a short run's time).
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa


def to_arrow(values: np.ndarray) -> pa.Array:
    """A float64 Arrow array of a 1-D array of numbers (copied where it is not contiguous)."""
    data = np.ascontiguousarray(values, dtype=np.float64)
    return pa.Array.from_buffers(pa.float64(), len(data), [None, pa.py_buffer(data)])


def to_numpy(column: pa.ChunkedArray) -> np.ndarray:
    """An Arrow column of numbers (integers, floats, booleans or empty cells) as float64, an empty
    cell NaN."""
    parts = [_chunk(chunk) for chunk in column.cast(pa.float64()).chunks]
    return np.concatenate(parts) if parts else np.zeros(0)


def _chunk(chunk: pa.Array) -> np.ndarray:
    validity, data = chunk.buffers()
    start, count = chunk.offset, len(chunk)
    if data is None:   # no values at all (every cell empty)
        return np.full(count, np.nan)
    values = np.frombuffer(data, dtype=np.float64, count=start + count)[start:].copy()
    if chunk.null_count:
        bits = np.unpackbits(np.frombuffer(validity, dtype=np.uint8), bitorder="little")
        values[~bits[start:start + count].astype(bool)] = np.nan
    return values
