"""master.cosim.tables: one interpolation for a time and for many, and table files read once."""

import os

import numpy as np
import pytest

import master.kernels as kernels
from master.cosim import tables


@pytest.mark.parametrize("hold", [False, True])
def test_many_times_give_what_each_time_gives_to_the_bit(hold):
    rng = np.random.default_rng(1)
    times = np.cumsum(rng.uniform(0.1, 1.0, 50))
    values = rng.normal(size=(50, 3))
    asked = np.concatenate([[times[0] - 1, times[0], times[-1], times[-1] + 1],
                            rng.uniform(times[0] - 2, times[-1] + 2, 500)])
    each = np.array([tables.interpolate(times, values, float(t), hold) for t in asked])
    np.testing.assert_array_equal(tables.interpolate(times, values, asked, hold), each)
    # between two rows, linear: the midpoint is the mean of its neighbours
    mid = 0.5 * (times[3] + times[4])
    expected = values[3] if hold else 0.5 * (values[3] + values[4])
    np.testing.assert_allclose(tables.interpolate(times, values, mid, hold), expected, rtol=1e-12)


def test_a_table_file_is_read_again_once_it_changed(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("time,x\n0,1\n1,2\n")
    first = tables.read(path)
    assert tables.read(path) is first
    path.write_text("time,x\n0,5\n1,6\n2,7\n")
    os.utime(path, ns=(1, 1))  # a new modification time, whatever the clock's resolution
    assert list(tables.read(path)["x"]) == [5, 6, 7]


def test_a_table_file_reads_numbers_empty_cells_and_text(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("time,x,y,label,none\n0,1,,a,\n1,2.5,3,,\n2,0.1,-inf,b,\n")
    table = tables.read(path)
    assert table.names == ["time", "x", "y", "label", "none"] and len(table) == 3
    assert [table.is_numeric(n) for n in table.names] == [True, True, True, False, True]
    np.testing.assert_array_equal(table["x"], [1.0, 2.5, 0.1])
    np.testing.assert_array_equal(table["y"], [np.nan, 3.0, -np.inf])
    assert list(table["label"]) == ["a", None, "b"]
    assert np.isnan(table["none"]).all()


def test_a_parquet_table_reads_as_its_csv(tmp_path):
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    pq.write_table(pa.table({"time": [0.0, 1.0], "x": pa.array([3, None], pa.int64())}),
                   tmp_path / "t.parquet")
    (tmp_path / "t.csv").write_text("time,x\n0,3\n1,\n")
    parquet, csv = tables.read(tmp_path / "t.parquet"), tables.read(tmp_path / "t.csv")
    assert parquet.names == csv.names
    for name in csv.names:
        np.testing.assert_array_equal(parquet[name], csv[name])


@pytest.mark.parametrize("hold", [False, True])
def test_the_c_kernel_gives_interpolates_bits(hold):
    """Both executors apply a run's tables through native.c (kernels.TableKernel); the report and
    the table FMU use tables.interpolate: the same numbers, to the bit."""
    rng = np.random.default_rng(3)
    times = np.cumsum(rng.uniform(0.01, 0.3, 40))
    values = rng.normal(size=(40, 5))
    target = np.zeros(5)
    kernel = kernels.TableKernel(kernels.library(), times, values, hold, target)
    asked = np.concatenate([rng.uniform(times[0] - 1, times[-1] + 1, 500), times])
    for t in asked:
        kernel.apply(float(t))
        np.testing.assert_array_equal(target, tables.interpolate(times, values, float(t), hold))
