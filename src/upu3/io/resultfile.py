"""A result written as it is computed: CSV rows chunk by chunk, JSON, NumPy ``.npz``.

:func:`write_result` takes the pieces of a run (``solve_motion_chunks``) and writes the
chosen columns (:func:`~upu3.io.tables.result_columns`) of each piece as soon as it
comes: CSV rows are formatted and written piece by piece, so that memory stays bounded
for any number of samples; JSON and ``.npz`` hold the chosen columns (8 bytes a value)
until the last piece and are written then.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from typing import IO, Any

import numpy as np

from ..dynamics.result import InverseDynamicsResult
from .tables import ResultColumn, Table, csv_blocks, csv_writer

FORMATS = ("csv", "json", "npz")
BINARY_FORMATS = frozenset({"npz"})

_PIECE = 1 << 20  # characters per write: a closing pipe then fails at the next one
# Samples a piece when CSV rows are streamed (``upu3 solve``): its results (a few hundred
# bytes a sample without the joint reactions, about 2 kB with them) and its text are the
# memory a run takes, whatever its length; long enough that a piece's fixed costs do not
# show (benchmarks/bench_solve_stream.py --chunks).
STREAM_CHUNK = 1 << 16


def write_result(
    pieces: Iterable[InverseDynamicsResult],
    columns: Sequence[ResultColumn],
    form: str,
    stream: IO[Any],
    meta: dict[str, Any] | None = None,
) -> int:
    """Write ``columns`` of every piece of a run to ``stream``; returns the rows written.

    Parameters
    ----------
    pieces : iterable of InverseDynamicsResult
        Consecutive pieces of one run (e.g. :func:`~upu3.dynamics.api.solve_motion_chunks`).
    columns : sequence of ResultColumn
        The columns, in order (:func:`~upu3.io.tables.result_columns`).
    form : {"csv", "json", "npz"}
        ``"csv"``: a header line and one line per sample, floats at full precision
        (``repr``), the bytes of :meth:`Table.to_csv`, written piece by piece.
        ``"json"``: :meth:`Table.to_json` with ``meta``. ``"npz"``: :func:`numpy.savez`
        with one float64 array per column, named as the column, and ``units`` (column
        to unit) and ``meta`` as JSON text in 0-d string arrays.
    stream : file object
        Text for CSV and JSON, bytes for npz (``open_output(..., "wb")``).
    meta : dict, optional
        What the run was (version, method, motion, manipulator) for JSON and npz.

    Nothing is written before the first piece is computed: a run refused at its first
    piece leaves the stream empty.
    """
    writer = ResultWriter(columns, form, stream, meta)
    for piece in pieces:
        writer.write(piece)
    return writer.close()


class ResultWriter:
    """:func:`write_result` one piece at a time, for a caller that pulls the pieces of a
    run itself: :meth:`write` each piece as it comes, then :meth:`close`.

    CSV rows are written at each piece (the header with the first); JSON and npz keep
    the chosen columns (a copy: the piece may go) and are written at :meth:`close`.
    """

    def __init__(
        self,
        columns: Sequence[ResultColumn],
        form: str,
        stream: IO[Any],
        meta: dict[str, Any] | None = None,
    ) -> None:
        if form not in FORMATS:
            raise ValueError(f"form {form!r}: expected one of {', '.join(FORMATS)}")
        self.columns, self.form, self.stream, self.meta = list(columns), form, stream, meta
        self.rows = 0
        self._parts: list[list[np.ndarray]] = [[] for _ in self.columns]

    def write(self, piece: InverseDynamicsResult) -> None:
        """One piece of the run: its CSV rows now, or its columns kept for :meth:`close`."""
        if self.form == "csv":
            if self.rows == 0:
                csv_writer(self.stream).writerow([column.name for column in self.columns])
            for text in csv_blocks([column.values(piece) for column in self.columns]):
                _write_text(self.stream, text)
        else:
            for part, column in zip(self._parts, self.columns, strict=True):
                part.append(np.array(column.values(piece), dtype=float))
        self.rows += len(piece)

    def close(self) -> int:
        """The JSON or npz document of every piece written (nothing more for CSV); returns
        the rows written."""
        if self.form == "csv":
            return self.rows
        table = Table(
            {
                column.name: np.concatenate(part)
                for column, part in zip(self.columns, self._parts, strict=True)
            },
            {column.name: column.unit for column in self.columns},
        )
        if self.form == "json":
            _write_text(self.stream, table.to_json(self.meta))
        else:
            units = json.dumps(table.units)
            document = json.dumps(self.meta or {}, allow_nan=False)
            np.savez(self.stream, **table.columns, units=np.array(units), meta=np.array(document))
            self.stream.flush()
        return len(table)


def _write_text(stream: IO[str], text: str) -> None:
    for start in range(0, len(text), _PIECE):
        stream.write(text[start : start + _PIECE])
        stream.flush()
