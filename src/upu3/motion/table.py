"""A motion given as a table of samples (CSV ``t,x,y,z``, optionally ``vx,vy,vz,ax,ay,az``).

:class:`TableMotion` meets the contract of :class:`~upu3.motion.base.Motion`. With the
derivatives given, they are used as they are (docs/theory.md, "Other trajectories"): between
rows G follows the quintic Hermite interpolant of position, velocity and acceleration. With
positions only, the derivatives are those of the interpolating quintic spline through the
rows (``scipy.interpolate.make_interp_spline``, ``k = 5``, not-a-knot ends).

Measured on the paper's combined motion sampled at 301 rows (0.01 s apart;
docs/how-to/trajectories.md; ``tests/test_trajectories.py``): with positions written at full
precision the errors are 2.1e-12 m/s in velocity, 9.9e-10 m/s^2 in acceleration and
6.8e-9 N in the actuator forces (1.6e-10 of the largest force). The rows must carry
the digits: written with 10 significant digits the force error is 9.0e-5 N, with 6
digits 0.56 N. A smoothing spline (``make_smoothing_spline``) is no better here: it is
natural, forcing a zero acceleration at both ends where eq. (4) starts with its largest,
and misses the forces by 1.1 N.
"""

from __future__ import annotations

import os
from typing import IO, Any

import numpy as np
from numpy.typing import ArrayLike

from ..arrays import as_times
from ..errors import MotionError, show, show_time
from ..userfiles import (
    csv_records,
    missing_hint,
    numeric_rows,
    open_text,
    sort_columns,
    warn_ignored_columns,
)
from .base import MotionSamples

POSITION_COLUMNS = ("t", "x", "y", "z")
DERIVATIVE_COLUMNS = ("vx", "vy", "vz", "ax", "ay", "az")
SPLINE_ROWS = 6  # a quintic spline through the rows needs at least k + 1 = 6 of them


class TableMotion:
    """G given at N rows: times, positions and, optionally, velocities and accelerations.

    Parameters
    ----------
    time : array_like, shape (N,)
        s, starting at 0, strictly increasing.
    position : array_like, shape (N, 3)
        G in frame 0 (z0 down), m.
    velocity, acceleration : array_like, shape (N, 3), optional
        m/s and m/s^2, both or neither. Without them they come from the interpolating
        quintic spline through the positions (at least 6 rows); its error is measured in
        the module's docstring.
    source : str, optional
        The file the table was read from, for messages and :meth:`to_dict`.
    lines : sequence of N ints, optional
        The file's line of each row, for messages.

    Raises
    ------
    MotionError
        Naming the row: ``trajectory table row 7 (line 8): t = 0.06 s after 0.07 s: times
        must increase``.
    """

    def __init__(
        self,
        time: Any,
        position: Any,
        velocity: Any = None,
        acceleration: Any = None,
        source: str | None = None,
        lines: Any = None,
    ) -> None:
        self.source = source
        self.lines = None if lines is None else tuple(int(n) for n in lines)
        self.time = as_times(time, self._where("t"))
        n = self.time.size
        self.position = self._samples("position", position, n)
        if (velocity is None) != (acceleration is None):
            raise MotionError(
                f"{self._prefix()}trajectory table: give both velocity and acceleration "
                f"({','.join(DERIVATIVE_COLUMNS)}) or neither"
            )
        self.velocity = None if velocity is None else self._samples("velocity", velocity, n)
        self.acceleration = (
            None if acceleration is None else self._samples("acceleration", acceleration, n)
        )
        exact = self.velocity is not None
        if n < (2 if exact else SPLINE_ROWS):
            raise MotionError(
                f"{self._prefix()}trajectory table: {n} row(s), expected at least "
                + (
                    "2"
                    if exact
                    else f"{SPLINE_ROWS} to differentiate the positions (a quintic "
                    f"spline), or give {','.join(DERIVATIVE_COLUMNS)}"
                )
            )
        if self.time[0] != 0.0:
            raise MotionError(
                f"{self._prefix()}trajectory table {self._row(0)}: t = "
                f"{show_time(self.time[0])} s: the first row must be at t = 0 s (times count "
                "from the start of the motion)"
            )
        steps = np.diff(self.time)
        if np.any(steps <= 0.0):
            k = int(np.flatnonzero(steps <= 0.0)[0]) + 1
            raise MotionError(
                f"{self._prefix()}trajectory table {self._row(k)}: t = "
                f"{show_time(self.time[k])} s after {show_time(self.time[k - 1])} s: times "
                "must increase"
            )
        for array in (self.time, self.position, self.velocity, self.acceleration):
            if array is not None:
                array.flags.writeable = False
        self._interpolants: tuple[Any, Any, Any] | None = None

    def __repr__(self) -> str:
        given = "derivatives given" if self.derivatives_given else "positions only"
        where = f", source={self.source!r}" if self.source else ""
        return f"TableMotion({self.time.size} rows over {self.duration!r} s, {given}{where})"

    def _prefix(self) -> str:
        return f"{self.source}: " if self.source else ""

    def _row(self, k: int) -> str:
        line = f" (line {self.lines[k]})" if self.lines is not None else ""
        return f"row {k + 1}{line}"

    def _where(self, column: str) -> str:
        return f"{self._prefix()}trajectory table column {column}"

    def _samples(self, name: str, value: Any, n: int) -> np.ndarray:
        array = np.array(value, dtype=float)
        if array.shape != (n, 3):
            raise MotionError(
                f"{self._prefix()}trajectory table {name}: expected shape ({n}, 3), one row "
                f"per time, got {np.shape(value)}"
            )
        bad = np.argwhere(~np.isfinite(array))
        if bad.size:
            k, j = bad[0]
            raise MotionError(
                f"{self._prefix()}trajectory table {self._row(int(k))}: {name}[{j}] = "
                f"{show(array[k, j])}: must be finite"
            )
        return array

    @property
    def duration(self) -> float:
        """Time of the last row, s."""
        return float(self.time[-1])

    @property
    def derivatives_given(self) -> bool:
        """True when the table gives velocities and accelerations."""
        return self.velocity is not None

    def default_times(self) -> np.ndarray:
        """The times a table motion is sampled at by default: its own rows, s; (N,)."""
        return self.time

    def _curves(self) -> tuple[Any, Any, Any]:
        if self._interpolants is None:
            from scipy.interpolate import BPoly, make_interp_spline  # heavy: only when used

            # Writable copies: SciPy 1.10 cannot read the read-only arrays kept here.
            time = self.time.copy()
            if self.derivatives_given:
                curve = BPoly.from_derivatives(
                    time, np.stack([self.position, self.velocity, self.acceleration], 1)
                )
            else:
                curve = make_interp_spline(time, self.position.copy(), k=5, axis=0)
            self._interpolants = (curve, curve.derivative(1), curve.derivative(2))
        return self._interpolants

    def evaluate(self, times: ArrayLike) -> MotionSamples:
        """Position (m), velocity (m/s) and acceleration (m/s^2) of G at ``times`` (N,) s:
        the table's own values at its rows (the spline's derivatives when not given),
        interpolated between them, the end pieces' polynomials continued outside."""
        t = np.array(as_times(times))  # a writable copy (SciPy 1.10 reads no other)
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):  # checked below
            curve, rate, curvature = self._curves()
            position, velocity, acceleration = curve(t), rate(t), curvature(t)
        self._check_finite(t, position, velocity, acceleration)
        index = np.clip(np.searchsorted(self.time, t), 0, self.time.size - 1)
        row = self.time[index] == t  # at a row: its values, bit for bit
        position[row] = self.position[index[row]]
        if self.derivatives_given:
            velocity[row] = self.velocity[index[row]]
            acceleration[row] = self.acceleration[index[row]]
        return MotionSamples(
            time=t, position=position, velocity=velocity + 0.0, acceleration=acceleration + 0.0
        )

    def _check_finite(self, t: np.ndarray, *values: np.ndarray) -> None:
        """Refuse an interpolated position, velocity or acceleration (N, 3) that overflows:
        rows so close in time for their positions that the motion is too fast, naming the
        two rows between which G moves fastest."""
        bad = ~np.all(np.isfinite(np.concatenate(values, axis=1)), axis=1)
        if not np.any(bad):
            return
        first = float(t[np.flatnonzero(bad)[0]])
        steps = np.diff(self.time)
        with np.errstate(over="ignore"):
            speed = np.linalg.norm(np.diff(self.position, axis=0), axis=1) / steps
        k = int(np.argmax(speed))  # the fastest piece between two rows
        raise MotionError(
            f"{self._prefix()}trajectory table: the motion's velocity or acceleration at "
            f"t = {show_time(first)} s overflows: the rows are too close in time for their "
            f"positions (the motion is too fast: G moves fastest from {self._row(k)} to "
            f"{self._row(k + 1)}, {show_time(steps[k])} s apart)"
        )

    def pace_text(self, time: float) -> str:
        """What sets the speed at ``time`` (s), for a message on a motion too fast: the
        rows about it, too close in time for their positions."""
        k = int(np.clip(np.searchsorted(self.time, time, side="right") - 1, 0, self.time.size - 2))
        return (
            f"{self._prefix()}trajectory table {self._row(k)} and {self._row(k + 1)}, "
            f"{show_time(self.time[k + 1] - self.time[k])} s apart, are too close in time "
            "for their positions"
        )

    def to_dict(self) -> dict[str, Any]:
        """The ``[trajectory]`` table of this motion (JSON-able): the file it was read
        from, or else its columns."""
        if self.source is not None:
            return {"kind": "table", "file": self.source}
        table: dict[str, Any] = {"kind": "table", "t": self.time.tolist()}
        columns = [self.position] + (
            [self.velocity, self.acceleration] if self.velocity is not None else []
        )
        names = POSITION_COLUMNS[1:] + (DERIVATIVE_COLUMNS if self.velocity is not None else ())
        values = np.concatenate(columns, axis=1)
        for j, name in enumerate(names):
            table[name] = values[:, j].tolist()
        return table


def parse_table(text: str, source: str = "table") -> TableMotion:
    """A :class:`TableMotion` from CSV text (see :func:`read_table`)."""
    import io

    return _read_rows(io.StringIO(text, newline=""), source)


def read_table(path: str | os.PathLike[str], option: str = "--trajectory") -> TableMotion:
    """A :class:`TableMotion` from a CSV file with a header ``t,x,y,z`` and optionally
    ``vx,vy,vz,ax,ay,az`` (in any order; other columns, such as those of a ``upu3 solve``
    CSV, are ignored with one :class:`~upu3.errors.IgnoredColumnsWarning`, and one that
    looks like a misspelt known column is refused, with the suggestion), streamed row by
    row as :mod:`upu3.io.forcetable` reads force tables.

    Raises :class:`~upu3.errors.MotionError` naming the file, the line and the column.
    """
    with open_text(path, f"{option}", "CSV", MotionError) as stream:
        return _read_rows(stream, os.fspath(path))


def _read_rows(stream: IO[str], source: str) -> TableMotion:
    rows = csv_records(stream, source, MotionError)
    header_line, header = next(rows, (0, None))
    expected = ",".join(POSITION_COLUMNS)
    if header is None:
        raise MotionError(f"{source}: empty, expected a header {expected}")
    header = [name.strip() for name in header]
    known = POSITION_COLUMNS + DERIVATIVE_COLUMNS
    # Other columns (a comment, or every column of a `upu3 solve` CSV) are ignored.
    ignored = sort_columns(header, known, source, header_line, MotionError, "a trajectory table")
    missing = [name for name in POSITION_COLUMNS if name not in header]
    given = [name for name in DERIVATIVE_COLUMNS if name in header]
    if given and len(given) < len(DERIVATIVE_COLUMNS):
        missing += [name for name in DERIVATIVE_COLUMNS if name not in header]
    if missing:
        raise MotionError(
            f"{source}: line {header_line}: missing column(s) {', '.join(missing)} (header "
            f"{show(','.join(header), 40)}; derivatives are all six or none)"
            + missing_hint(missing, ignored)
        )
    names = list(POSITION_COLUMNS) + given
    data, lines = numeric_rows(rows, header, names, source, MotionError)
    warn_ignored_columns(
        source,
        ignored,
        f"a trajectory table uses {expected} and optionally {','.join(DERIVATIVE_COLUMNS)}",
    )
    if not data:
        raise MotionError(f"{source}: no data rows after the header {','.join(header)}")
    table = np.array(data, dtype=float)
    derivatives = table.shape[1] > 4
    return TableMotion(
        time=table[:, 0],
        position=table[:, 1:4],
        velocity=table[:, 4:7] if derivatives else None,
        acceleration=table[:, 7:10] if derivatives else None,
        source=source,
        lines=lines,
    )
