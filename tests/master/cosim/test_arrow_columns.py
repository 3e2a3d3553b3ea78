"""master.cosim.arrow_columns: number columns between numpy and Arrow, bit for bit."""

import sys

import numpy as np
import pyarrow as pa
import pyarrow.csv

from master.cosim import arrow_columns


def test_numbers_go_through_a_csv_file_and_back_to_the_bit(tmp_path):
    rng = np.random.default_rng(3)
    rows = np.column_stack([rng.normal(size=500) * 10.0 ** rng.integers(-300, 300, 500),
                            rng.normal(size=500)])
    rows[7, 0], rows[9, 1] = np.inf, -0.0
    table = pa.Table.from_arrays([arrow_columns.to_arrow(rows[:, i]) for i in range(2)],
                                 names=["a", "b"])   # each column a strided view of rows
    pyarrow.csv.write_csv(table, tmp_path / "t.csv")
    back = pyarrow.csv.read_csv(tmp_path / "t.csv")
    for i, name in enumerate(["a", "b"]):
        column = arrow_columns.to_numpy(back.column(name))
        assert column.tobytes() == rows[:, i].tobytes()


def test_empty_cells_offsets_and_chunks_are_kept_in_place():
    floats = pa.chunked_array([pa.array([1.0, None, 3.0, 4.0]).slice(1), pa.array([None, 6.0]),
                               pa.array([], pa.float64())])
    np.testing.assert_array_equal(arrow_columns.to_numpy(floats), [np.nan, 3.0, 4.0, np.nan, 6.0])
    integers = pa.chunked_array([pa.array([None, 6, 7], pa.int64()).slice(1)])
    np.testing.assert_array_equal(arrow_columns.to_numpy(integers), [6.0, 7.0])
    empty = pa.chunked_array([pa.array([None, None], pa.null())])
    assert np.isnan(arrow_columns.to_numpy(empty)).all() and len(arrow_columns.to_numpy(empty)) == 2
    assert arrow_columns.to_numpy(pa.chunked_array([], pa.float64())).size == 0


def test_the_conversions_do_not_load_pandas():
    # Arrow's own conversions do; a run must not pay for loading pandas.
    import subprocess

    code = ("import sys, numpy as np, pyarrow as pa; from master.cosim import arrow_columns as c;"
            "c.to_numpy(pa.chunked_array([c.to_arrow(np.arange(3.0))])); print('pandas' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
