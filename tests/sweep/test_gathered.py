"""The client keeps a sweep's rows as the chunks' arrays and joins them in design order:
the same table as from lists, in a quarter of the memory."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pyarrow")

from upu3.analysis.sweep import parse_sweep_spec  # noqa: E402
from upu3.analysis.sweep_designs import design_values  # noqa: E402
from upu3.analysis.sweep_store import (  # noqa: E402
    Gathered,
    arrow_table,
    compact_rows,
    with_values,
)

SPEC = {
    "sweep": {
        "trajectory": "combined",
        "grid": {"geometry.base_radius": [0.5, 0.6]},
        "random": {"count": 15, "seed": 2, "geometry.height": [0.6, 1.0]},
    }
}


def _rows(spec, ids):
    """Made-up rows of designs ``ids`` as evaluate_designs gives them (lists)."""
    rows = {"design": list(ids), "reachable": [d % 3 != 0 for d in ids]}
    rows["error"] = ["" if d % 3 else f"design {d}: refused" for d in ids]
    for k, name in enumerate(name for name in spec.metrics if name not in rows):
        rows[name] = [math.nan if d % 3 == 0 else d + k / 7 for d in ids]
    return rows


def _same(table, expected) -> bool:
    """Equal schemas (with the metadata) and columns, NaN equal to NaN."""
    return table.schema.equals(expected.schema, check_metadata=True) and table.to_pandas(
    ).equals(expected.to_pandas())  # fmt: skip


def test_chunks_out_of_order_give_the_table_of_the_lists():
    spec = parse_sweep_spec(SPEC, "spec.toml")
    chunks = [range(20, 30), range(0, 10), range(10, 20)]  # as two workers return them
    gathered = Gathered({"design": []} | {name: [] for name in spec.metrics})
    for ids in chunks:
        part = compact_rows(_rows(spec, ids))
        assert part["design"].dtype == np.int64 and part["peak_force"].dtype == np.float64
        assert part["reachable"].dtype == np.bool_ and isinstance(part["error"], list)
        gathered.add(part)
    assert gathered.count == 30
    joined = gathered.rows()
    assert joined["design"].tolist() == list(range(30))  # in design order, no sort needed
    lists = _rows(spec, [d for ids in chunks for d in ids])  # the old way: lists, unsorted
    expected = arrow_table(spec, with_values(lists, spec), True)
    assert _same(arrow_table(spec, with_values(joined, spec), True), expected)
    # A resumed run: the reused rows (lists, any order) then new chunks.
    resumed = Gathered(_rows(spec, [29, 3, 17]))
    resumed.add(compact_rows(_rows(spec, [d for d in range(30) if d not in (29, 3, 17)])))
    table = arrow_table(spec, with_values(resumed.rows(), spec), True)
    assert _same(table, expected)
    assert table.column("design").to_pylist() == list(range(30))
    assert (
        design_values(spec, [4])["geometry.height"]
        == table.column("geometry.height")[4:5].to_pylist()
    )
