"""The file of a design sweep: its rows as an Arrow table (units, specification and
completeness in the metadata), ``DIR/designs.parquet`` written complete or not at all,
read back to resume a run, and the rows as a pandas DataFrame.

pyarrow and pandas (the ``upu3[sweep]`` extra) are imported on first use, by
:func:`upu3.analysis.sweep_run.run_sweep` only.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._version import __version__
from ..errors import Upu3Error
from ..io.output import open_output
from .sweep import SweepSpec
from .sweep_designs import design_values

if TYPE_CHECKING:
    import pandas
    import pyarrow

FILE = "designs.parquet"


def _text(value: Any) -> Any:
    """A swept value for its column: numbers as they are, anything else as JSON text."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    return value if isinstance(value, str) else json.dumps(value)


def fingerprint(spec: SweepSpec, allow_limits: bool) -> str:
    """What decides the rows: the specification's fingerprint, and ``allow_limits``
    (which turns designs beyond their joint limits from errors into rows)."""
    if not allow_limits:
        return spec.fingerprint()  # as before the option: such files resume
    return json.dumps({"spec": json.loads(spec.fingerprint()), "allow_limits": True})


def arrow_table(
    spec: SweepSpec, rows: dict[str, list], complete: bool, allow_limits: bool = False
) -> pyarrow.Table:
    """The rows (``design``, the swept keys, the metrics) as an Arrow table, sorted by
    design, with the units and the specification in its metadata."""
    import pyarrow as pa

    designs = np.asarray(rows["design"], dtype=np.int64)
    in_order = bool(np.all(designs[1:] > designs[:-1]))  # as gathered: no copy to sort
    order = slice(None) if in_order else np.argsort(designs, kind="stable")
    positions = range(len(designs)) if in_order else order.tolist()

    def sorted_list(values: Sequence[Any]) -> list:
        return [values[k] for k in positions]

    def sorted_numbers(name: str, kind: Any) -> np.ndarray:
        return np.asarray(rows[name], dtype=kind)[order]

    arrays = {"design": pa.array(sorted_numbers("design", np.int64), pa.int64())}
    for key in spec.keys:
        given = rows[key]
        if all(isinstance(v, float) for v in given):  # numbers: an array, not a list
            arrays[key] = pa.array(np.asarray(given, dtype=np.float64)[order], pa.float64())
            continue
        values = [_text(v) for v in sorted_list(given)]
        kind = pa.float64() if all(isinstance(v, float) for v in values) else pa.string()
        arrays[key] = pa.array(values, kind)
    arrays["reachable"] = pa.array(sorted_numbers("reachable", np.bool_), pa.bool_())
    arrays["error"] = pa.array(sorted_list(rows["error"]), pa.string())
    for name in spec.metrics:
        if name == "limit_samples":  # a count: an integer, null where the design failed
            counts = sorted_numbers(name, np.float64)
            missing = np.isnan(counts)
            whole = np.where(missing, 0.0, counts).astype(np.int64)
            arrays[name] = pa.array(whole, pa.int64(), mask=missing)
        elif name not in arrays:
            arrays[name] = pa.array(sorted_numbers(name, np.float64), pa.float64())
    units = {"design": ""} | {key: _unit(key) for key in spec.keys} | spec.metrics
    metadata = {
        "upu3.version": __version__,
        "upu3.units": json.dumps(units),
        "upu3.spec": fingerprint(spec, allow_limits),
        "upu3.allow_limits": "true" if allow_limits else "false",
        "upu3.designs": str(spec.size),
        "upu3.complete": "true" if complete else "false",
    }
    table = pa.table(arrays)
    return table.replace_schema_metadata(metadata | _pandas_metadata(table.schema))


def _pandas_metadata(schema: pyarrow.Schema) -> dict[bytes, bytes]:
    """The schema's pandas metadata, saying that ``limit_samples`` is pandas' nullable
    ``Int64`` (else ``pandas.read_parquet`` makes an int64 column with nulls float64)."""
    import pyarrow as pa

    empty = schema.empty_table().to_pandas()
    empty["limit_samples"] = empty["limit_samples"].astype("Int64")
    return {
        b"pandas": pa.Table.from_pandas(empty, schema, preserve_index=False).schema.metadata[
            b"pandas"
        ]
    }


def _unit(key: str) -> str:
    from ..model.declaration import SECTIONS

    section, name = key.split(".")
    kind = SECTIONS[section][name].kind
    return {
        "length": "m",
        "com": "m",
        "mass": "kg",
        "angle": "deg",
        "gravity": "m/s^2",
        "inertia": "kg m^2",
    }.get(kind, "")


def write_table(table: pyarrow.Table, out: Path) -> None:
    """``out/designs.parquet``, complete or not at all (:func:`~upu3.io.output.open_output`);
    ``out`` is made on the first write, so that a run that fails before leaves nothing."""
    import pyarrow.parquet as pq

    try:
        out.mkdir(exist_ok=True)
    except OSError as error:
        raise Upu3Error(f"--out {str(out)!r}: cannot make the folder ({error.strerror})") from None
    with open_output(out / FILE, "wb", option="--out") as stream:
        pq.write_table(table, stream)


def reused_rows(spec: SweepSpec, path: Path, allow_limits: bool) -> dict[str, list]:
    """The rows of an earlier run of ``spec`` in ``path``, by column; refuses a file of
    another specification."""
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except (OSError, ValueError) as error:  # pyarrow's errors derive from these
        raise Upu3Error(f"--resume: {str(path)!r}: cannot read it ({error})") from None
    metadata = table.schema.metadata or {}
    if metadata.get(b"upu3.spec", b"").decode() != fingerprint(spec, allow_limits):
        other = fingerprint(spec, not allow_limits)
        if metadata.get(b"upu3.spec", b"").decode() == other:
            was = "with" if not allow_limits else "without"
            raise Upu3Error(
                f"--resume: {str(path)!r} was computed {was} --allow-limits; give the same "
                "option, another --out, or --overwrite to start again"
            )
        raise Upu3Error(
            f"--resume: {str(path)!r} holds the designs of another sweep specification; "
            "give another --out, or --overwrite to start again"
        )
    rows = table.to_pydict()
    if "limit_samples" not in rows:  # a file of before the column: no design beyond limits
        rows["limit_samples"] = [0.0 if ok else math.nan for ok in rows["reachable"]]
    for key in spec.keys:  # the values as the workers take them, from the specification
        rows.pop(key, None)
    return rows


def described_run(path: Path) -> str:
    """``"designs.parquet, a complete run of 54000 designs"`` (what its metadata says)."""
    import pyarrow.parquet as pq

    try:
        metadata = pq.read_schema(path).metadata or {}
    except (OSError, ValueError):  # not a table upu3 can read: named alone
        return FILE
    done = pq.read_metadata(path).num_rows
    if metadata.get(b"upu3.complete") == b"true":
        return f"{FILE}, a complete run of {done} designs"
    total = metadata.get(b"upu3.designs", b"?").decode()
    return f"{FILE}, a run of {done} of {total} designs"


def data_frame(whole: pyarrow.Table, seconds: dict[str, float]) -> pandas.DataFrame:
    """The table as a DataFrame, its units in ``attrs["units"]`` and the seconds the
    workers spent on this run's chunks in ``attrs["seconds"]``."""
    frame = whole.to_pandas(split_blocks=True)  # a block a column: no copy to join them
    frame.attrs["units"] = json.loads(whole.schema.metadata[b"upu3.units"])
    frame.attrs["seconds"] = seconds
    return frame


def compact_rows(rows: dict[str, list]) -> dict[str, Any]:
    """The rows of a chunk with their numbers as arrays (``design`` int64, ``reachable``
    bool, the metrics float64; the error messages stay a list): 8 bytes a number to send
    and to keep, not a Python float's 32."""
    kinds = {"design": np.int64, "reachable": np.bool_, "error": None}
    return {
        name: values if kinds.get(name, np.float64) is None
        else np.asarray(values, dtype=kinds.get(name, np.float64))
        for name, values in rows.items()
    }  # fmt: skip


class Gathered:
    """The rows of a run as they come, chunk by chunk (each column a list of parts),
    joined on demand: the client keeps each chunk's arrays, not a Python object a value."""

    def __init__(self, rows: dict[str, list]) -> None:
        self.parts = {name: [compact_rows({name: values})[name]] for name, values in rows.items()}
        self.count = len(rows["design"])

    def add(self, part: dict[str, Any]) -> None:
        for name, values in part.items():
            self.parts[name].append(values)
        self.count += len(part["design"])

    def rows(self) -> dict[str, Any]:
        """Every row so far, column by column (arrays; the errors a list)."""
        # The chunks by their first design: a run's rows then come out in order (chunks
        # are ranges of designs), and the table needs no sorted copy.
        first = [part[0] if len(part) else -1 for part in self.parts["design"]]
        ranks = sorted(range(len(first)), key=first.__getitem__)
        joined = {}
        for name, unordered in self.parts.items():
            parts = [unordered[k] for k in ranks]
            if name == "error":
                joined[name] = [text for part in parts for text in part]
            else:
                joined[name] = np.concatenate(parts)
            self.parts[name] = [joined[name]]
        return joined


def with_values(rows: dict[str, list], spec: SweepSpec) -> dict:
    """The rows with each design's swept values (from the specification alone)."""
    full = {name: values for name, values in rows.items() if name not in spec.keys}
    return full | design_values(spec, rows["design"])
