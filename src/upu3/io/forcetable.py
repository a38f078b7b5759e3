"""Reading tables of actuator forces (CSV, streamed), as ``upu3 solve`` writes them."""

from __future__ import annotations

import contextlib
import io
import os
import sys
from typing import IO, TYPE_CHECKING

import numpy as np

from ..errors import MotionError, show
from ..simulation.forces import ForceTable
from ..userfiles import (
    csv_records,
    missing_hint,
    numeric_rows,
    open_text,
    sort_columns,
    warn_ignored_columns,
)

if TYPE_CHECKING:  # forward imports this module
    pass


FORCE_COLUMNS = ("t", "f_A", "f_B", "f_C")


STATE_COLUMNS = ("x", "y", "z", "vx", "vy", "vz")


def parse_force_table(text: str, source: str = "forces") -> ForceTable:
    """Parse CSV text with a header holding at least ``t,f_A,f_B,f_C`` (other columns are
    ignored, with one :class:`~upu3.errors.IgnoredColumnsWarning` naming them; a column
    that looks like a misspelt known one is refused, with the suggestion;
    ``x,y,z,vx,vy,vz``, when all present, are kept as the state); every value
    finite, at least two rows, times strictly increasing. Cells may be quoted (CSV).

    Raises :class:`~upu3.errors.MotionError` naming the line, the column and the value.
    """
    return _parse_rows(io.StringIO(text, newline=""), source)


def _parse_rows(stream: IO[str], source: str) -> ForceTable:
    """Read a force table from a text stream row by row, keeping only the needed columns."""
    rows = csv_records(stream, source, MotionError)
    header_line, header = next(rows, (0, None))
    if header is None:
        raise MotionError(f"{source}: empty, expected a header {','.join(FORCE_COLUMNS)}")
    header = [name.strip() for name in header]
    if header and header[0][:1] in ("{", "["):
        raise MotionError(
            f"{source}: line {header_line}: looks like JSON ({show(header[0], 20)}); expected "
            f"CSV with a header {','.join(FORCE_COLUMNS)} (as upu3 solve writes by default)"
        )
    # As every table reader: the known columns are used, others ignored with a warning.
    known = FORCE_COLUMNS + STATE_COLUMNS
    ignored = sort_columns(header, known, source, header_line, MotionError, "a force table")
    missing = [name for name in FORCE_COLUMNS if name not in header]
    if missing:
        raise MotionError(
            f"{source}: line {header_line}: missing column(s) {', '.join(missing)} "
            f"(header {show(','.join(header))})" + missing_hint(missing, ignored)
        )
    names = list(FORCE_COLUMNS)
    uses = f"a force table uses {','.join(FORCE_COLUMNS)} and optionally {','.join(STATE_COLUMNS)}"
    if all(name in header for name in STATE_COLUMNS):
        names += STATE_COLUMNS
    else:  # a part of the state is no state: named with the others, never silently dropped
        partial = [name for name in header if name in STATE_COLUMNS]
        ignored = [name for name in header if name in ignored or name in partial]
        if partial:
            uses += " (the state needs all six)"
    data, lines = numeric_rows(rows, header, names, source, MotionError)
    warn_ignored_columns(source, ignored, uses)
    if len(data) < 2:
        raise MotionError(f"{source}: {len(data)} data row(s), expected at least 2")
    table = np.array(data)
    steps = np.diff(table[:, 0])
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0])
        raise MotionError(
            f"{source}: line {lines[k + 1]}, column t: {show(table[k + 1, 0])} s does not "
            f"increase on {show(table[k, 0])} s"
        )
    state = table.shape[1] > len(FORCE_COLUMNS)
    return ForceTable(
        time=table[:, 0],
        force=table[:, 1:4],
        position=table[:, 4:7] if state else None,
        velocity=table[:, 7:10] if state else None,
        source=source,
        lines=tuple(lines),
        state_columns=tuple(name for name in STATE_COLUMNS if name in header),
    )


def read_force_table(path: str | os.PathLike[str]) -> ForceTable:
    """Read a CSV file of actuator forces (see :func:`parse_force_table`); ``"-"`` reads
    standard input. The file is streamed: only the needed columns are kept, so a
    table of any length ``upu3 solve`` writes is accepted.

    Standard input that is closed, or a terminal (a table is piped or redirected in;
    nobody types one), is refused with one line rather than read or waited on.
    """
    if str(path) == "-":
        if sys.stdin is None or sys.stdin.closed:
            raise MotionError("--forces -: standard input is closed")
        terminal = False
        with contextlib.suppress(ValueError, OSError):
            terminal = sys.stdin.isatty()
        if terminal:
            raise MotionError(
                "--forces -: standard input is a terminal; pipe or redirect a force "
                "table in (upu3 solve ... | upu3 simulate --forces -)"
            )
        binary = getattr(sys.stdin, "buffer", None)
        stream = (
            io.TextIOWrapper(binary, encoding="utf-8-sig", newline="")
            if binary is not None
            else sys.stdin
        )
        try:
            return _parse_rows(stream, "stdin")
        finally:
            if binary is not None:
                stream.detach()  # leave sys.stdin usable
    with open_text(path, "--forces", "CSV", MotionError) as stream:
        return _parse_rows(stream, str(path))
