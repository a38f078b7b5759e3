"""A recorded run read for identification: times, the motion and the measured forces.

A CSV with a header: ``t`` (s), the motion as the slider positions
``lambda32_A,lambda32_B,lambda32_C`` (m, what the encoders give) or the position of G
``x,y,z`` (m, with optionally all six of ``vx,vy,vz,ax,ay,az`` as ``upu3 solve`` writes
them), and the measured forces ``f_A,f_B,f_C`` (N). Other columns are ignored with one
warning; one that looks like a misspelt column the table lacks is refused.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from ..errors import MotionError, show
from ..userfiles import (
    csv_records,
    missing_hint,
    numeric_rows,
    open_text,
    sort_columns,
    warn_ignored_columns,
)

__all__ = ["FORCE_COLUMNS", "Measurements", "read_measurements"]

SLIDER_COLUMNS = ("lambda32_A", "lambda32_B", "lambda32_C")
POSITION_COLUMNS = ("x", "y", "z")
DERIVATIVE_COLUMNS = ("vx", "vy", "vz", "ax", "ay", "az")
FORCE_COLUMNS = ("f_A", "f_B", "f_C")
KNOWN = ("t", *SLIDER_COLUMNS, *POSITION_COLUMNS, *DERIVATIVE_COLUMNS, *FORCE_COLUMNS)


@dataclass(frozen=True)
class Measurements:
    """One recorded run: ``times`` (N,) s; ``forces`` (N, 3) N; the motion as
    ``sliders`` (N, 3) m, or ``positions`` (N, 3) m with ``velocities`` and
    ``accelerations`` when given (m/s, m/s^2); ``source`` the file."""

    times: np.ndarray
    forces: np.ndarray
    sliders: np.ndarray | None = None
    positions: np.ndarray | None = None
    velocities: np.ndarray | None = None
    accelerations: np.ndarray | None = None
    source: str = "measurements"

    @property
    def motion(self) -> dict[str, np.ndarray | None]:
        """The motion as the keywords of :func:`upu3.identify`."""
        if self.positions is not None:
            return {
                "positions": self.positions,
                "velocities": self.velocities,
                "accelerations": self.accelerations,
            }
        return {"sliders": self.sliders}


def read_measurements(path: str | os.PathLike[str], option: str = "--measurements") -> Measurements:
    """The :class:`Measurements` of a CSV file (see the module). With both G's position
    and its derivatives given they are used as they are; else the sliders, else the
    positions (to be filtered and differentiated).

    Raises :class:`~upu3.errors.MotionError` naming the file, the line and the column.
    """
    source = os.fspath(path)
    with open_text(path, option, "CSV", MotionError) as stream:
        rows = csv_records(stream, source, MotionError)
        header_line, header = next(rows, (0, None))
        if header is None:
            raise MotionError(f"{source}: empty, expected a header t,lambda32_A,...,f_C")
        header = [name.strip() for name in header]
        ignored = sort_columns(header, KNOWN, source, header_line, MotionError, "a recorded run")
        has = set(header)
        if has.issuperset(POSITION_COLUMNS + DERIVATIVE_COLUMNS):
            motion = POSITION_COLUMNS + DERIVATIVE_COLUMNS
        elif has.issuperset(SLIDER_COLUMNS):
            motion = SLIDER_COLUMNS
        elif has.issuperset(POSITION_COLUMNS):
            motion = POSITION_COLUMNS
        else:
            motion = SLIDER_COLUMNS
        needed = ("t", *motion, *FORCE_COLUMNS)
        missing = [name for name in needed if name not in has]
        if missing:
            raise MotionError(
                f"{source}: line {header_line}: missing column(s) {', '.join(missing)} "
                f"(header {show(','.join(header), 40)}; a recorded run has t, "
                f"{','.join(SLIDER_COLUMNS)} or x,y,z, and {','.join(FORCE_COLUMNS)})"
                + missing_hint(missing, ignored)
            )
        data, _ = numeric_rows(rows, header, list(needed), source, MotionError)
    unused = [name for name in header if name not in needed]
    warn_ignored_columns(source, unused, f"the run's motion is read from {','.join(motion)}")
    if not data:
        raise MotionError(f"{source}: no data rows after the header {','.join(header)}")
    table = np.array(data, dtype=float)
    times, values, forces = table[:, 0], table[:, 1:-3], table[:, -3:]
    if motion == SLIDER_COLUMNS:
        return Measurements(times, forces, sliders=values, source=source)
    if len(motion) == 3:
        return Measurements(times, forces, positions=values, source=source)
    return Measurements(
        times, forces, positions=values[:, :3], velocities=values[:, 3:6],
        accelerations=values[:, 6:9], source=source,
    )  # fmt: skip
