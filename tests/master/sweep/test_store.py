"""samples.parquet: rows written in parts, merged in order; a resume keeps only completed rows."""

from __future__ import annotations

import pyarrow.parquet as pq
import pytest

from master.sweep import store
from master.sweep.spec import SweepError


def rows(*statuses: str) -> list[dict]:
    return [{"sample": i, "repeat": 0, "k": float(i), "status": s, "message": "", "scenario_hash":
             f"h{i}", "worker": "w", "sample_time": 0.1, "peak": 1.0 + i, "xi": [0.1, 0.2]}
            for i, s in enumerate(statuses)]


def test_parts_merge_in_sample_order_and_resume_keeps_completed_rows(tmp_path):
    schema = store.schema({"k": "number"}, {"peak": 1, "xi": 2})
    table = store.Store(tmp_path, schema, flush_seconds=0.0)
    assert table.start(resume=False) == set()
    for row in reversed(rows("ok", "failed", "ok")):
        table.add(row)
    assert len(list((tmp_path / store.PARTS).glob("part-*"))) == 3  # each row on disk at once
    merged = pq.read_table(table.close()).to_pylist()
    assert [r["sample"] for r in merged] == [0, 1, 2] and merged[0]["xi"] == [0.1, 0.2]
    assert not (tmp_path / store.PARTS).exists()

    again = store.Store(tmp_path, schema)
    assert again.start(resume=True) == {("h0", 0), ("h2", 0)}  # the failed sample runs again
    assert [r["sample"] for r in pq.read_table(again.close()).to_pylist()] == [0, 2]


def test_resume_into_a_folder_of_another_sweep_is_a_usage_error(tmp_path):
    first = store.Store(tmp_path, store.schema({"k": "number"}, {"peak": 1, "xi": 2}))
    first.start(resume=False)
    first.add(rows("ok")[0])
    first.close()
    other = store.Store(tmp_path, store.schema({"d": "number"}, {"peak": 1}))
    with pytest.raises(SweepError, match="written by a different sweep"):
        other.start(resume=True)


def test_factor_kinds():
    assert store.factor_kind([1, 2.5]) == "number"
    assert store.factor_kind(["jacobi", "gauss_seidel"]) == "text"
    assert store.factor_kind([[1, 2], [3, 4]]) == store.factor_kind([True, False]) == "json"
    assert store.cell("json", [1, 2]) == "[1, 2]"
