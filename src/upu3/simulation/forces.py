"""The actuator forces a simulation is driven by: a table of forces against time, the
checks on forces a function returns, and the span and output times a table gives."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..arrays import as_times
from ..dynamics import FORCE_LIMIT
from ..errors import MotionError, Upu3Error, show, show_time
from ..model.paper import LEG_NAMES
from ..views import Viewed
from .result import SimulationResult  # at run time: typing.get_type_hints resolves it


class SimulationError(Upu3Error):
    """The simulated motion left the workspace or could not be integrated.

    Attributes
    ----------
    time : float or None
        The last time the integrator reached, s (the motion fails in the step
        after it); None when the simulation failed before integrating.
    reason : str
        What went wrong there, without the time (e.g. which leg's slider left
        its stroke).
    partial : SimulationResult or None
        The motion integrated up to :attr:`time`, at the output times up to it
        (None when there is none, e.g. a failure at the start).
    """

    def __init__(
        self,
        message: str,
        time: float | None = None,
        reason: str = "",
        partial: SimulationResult | None = None,
    ) -> None:
        super().__init__(message)
        self.time = time
        self.reason = reason or message
        self.partial = partial


@dataclass(frozen=True, repr=False)
class ForceTable(Viewed):
    """Actuator forces against time, as read by :func:`read_force_table`.

    Attributes
    ----------
    time : ndarray, shape (N,)
        Strictly increasing, s.
    force : ndarray, shape (N, 3)
        ``f_A, f_B, f_C``, N.
    position, velocity : ndarray, shape (N, 3), or None
        Position (m) and velocity (m/s) of G at each time, when the table carries
        them (columns ``x, y, z, vx, vy, vz``, as ``upu3 solve`` writes); else None.
    source : str or None
        Where the table was read from (a file name), for messages; None when built in code.
    lines : tuple of N ints, or None
        The line of the source each row was read from, for messages.
    state_columns : tuple of str
        Which of the state columns ``x, y, z, vx, vy, vz`` the source had (all six make
        :attr:`position` and :attr:`velocity`; fewer are not used).
    """

    time: np.ndarray
    force: np.ndarray
    position: np.ndarray | None = None
    velocity: np.ndarray | None = None
    source: str | None = None
    lines: tuple[int, ...] | None = None
    state_columns: tuple[str, ...] = ()

    def row_text(self, row: int) -> str:
        """Where row ``row`` (0-based) of the table is, for a message: ``forces.csv: line
        3`` when read from a file, else ``forces: row 2 (t = 0.5 s)``."""
        if self.source is not None and self.lines is not None:
            return f"{self.source}: line {self.lines[row]}"
        return f"forces: row {row + 1} (t = {show_time(self.time[row])} s)"

    @property
    def initial_state(self) -> dict[str, np.ndarray] | None:
        """``position`` and ``velocity`` of the first row (for
        :func:`~upu3.simulation.forward.simulate`), or None when the table has no state."""
        if self.position is None or self.velocity is None:
            return None
        return {"position": self.position[0], "velocity": self.velocity[0]}


class ForceInputError(MotionError):
    """The applied forces themselves are at fault: ``forces(t)`` of :func:`simulate`
    returned other than three finite numbers within the force limit. :attr:`time` is the
    ``t`` it was called at, :attr:`leg` and :attr:`value` the force at fault (N) when one,
    :attr:`limit` the force limit, :attr:`parameter` ``"forces"``."""


def _check_table_forces(table: ForceTable) -> None:
    """Refuse a table force beyond :data:`FORCE_LIMIT`, naming its line and column."""
    beyond = np.abs(table.force) > FORCE_LIMIT
    if np.any(beyond):
        row, leg = (int(v) for v in np.argwhere(beyond)[0])
        force = f"f_{LEG_NAMES[leg]}"
        raise SimulationError(
            f"{table.row_text(row)}, column {force}: the forces are too large: {force} = "
            f"{show(table.force[row, leg])} N at t = {show_time(table.time[row])} s is beyond "
            f"{FORCE_LIMIT:g} N, the force limit (no machine's)"
        )


def _checked_callable(forces: Callable[[float], ArrayLike]) -> Callable[[float], np.ndarray]:
    """``forces`` whose every result is checked: 3 finite numbers within :data:`FORCE_LIMIT`
    (:class:`~upu3.errors.MotionError` naming ``forces`` and the time otherwise)."""

    def force_of(t: float) -> np.ndarray:
        result = forces(t)
        where = f"forces(t) at t = {show_time(t)} s"
        try:
            applied = np.asarray(result, dtype=float)
        except (TypeError, ValueError):
            raise ForceInputError(
                f"{where} returned {show(result)}: expected 3 numbers f_A, f_B, f_C (N)",
                parameter="forces",
                time=float(t),
            ) from None
        if applied.shape != (3,):
            raise ForceInputError(
                f"{where} returned {show(result)} (shape {applied.shape}): expected 3 numbers "
                "f_A, f_B, f_C (N)",
                parameter="forces",
                time=float(t),
            )
        for leg, value in zip(LEG_NAMES, applied, strict=True):
            if not np.isfinite(value):
                raise ForceInputError(
                    f"{where} returned f_{leg} = {float(value)!r}: not finite",
                    parameter="forces",
                    time=float(t),
                    leg=leg,
                    value=float(value),
                )
            if abs(value) > FORCE_LIMIT:
                raise ForceInputError(
                    f"{where} returned f_{leg} = {float(value):g} N: beyond the force limit "
                    f"{FORCE_LIMIT:g} N",
                    parameter="forces",
                    time=float(t),
                    leg=leg,
                    value=float(value),
                    limit=FORCE_LIMIT,
                )
        return applied

    return force_of


def _initial_state_origin(forces: object, position: np.ndarray, velocity: np.ndarray) -> str:
    """How to name the initial state in a message: the force table's first row (file and
    line) when the state is that row's, else ``initial_state``."""
    if (
        isinstance(forces, ForceTable)
        and forces.position is not None
        and forces.velocity is not None
        and np.array_equal(forces.position[0], position)
        and np.array_equal(forces.velocity[0], velocity)
    ):
        return f"initial_state, the force table's first row ({forces.row_text(0)}, columns x,y,z)"
    return "initial_state"


def simulation_times(
    table: ForceTable,
    duration: float | None = None,
    times: np.ndarray | list[float] | None = None,
    samples: int | None = None,
) -> tuple[tuple[float, float], np.ndarray]:
    """The span and the output times of a simulation driven by a force ``table``.

    The span starts at the table's first time and lasts ``duration`` (s; default to the
    table's last time, which it must not pass). The output times are ``times`` (strictly
    increasing, inside the span), else ``samples`` uniform times, else the table's own
    times within the span (and its end).

    Raises :class:`~upu3.errors.MotionError` naming the option at fault.
    """
    start, end = float(table.time[0]), float(table.time[-1])
    if duration is not None:
        if start + duration > end * (1 + 1e-12) + 1e-12:
            raise MotionError(
                f"--duration {show(duration)}: the force table spans only {show(end - start)} "
                f"s ({show(start)} to {show(end)} s)"
            )
        end = start + duration
    if times is not None:
        output = as_times(times, "--times")
        if np.any(np.diff(output) <= 0) or output[0] < start or output[-1] > end:
            raise MotionError(
                f"--times: must increase within the simulated span [{show(start)}, {show(end)}] s"
            )
    elif samples is not None:
        output = np.linspace(start, end, samples)
    else:
        inside = table.time[table.time <= end]
        output = inside if inside[-1] == end else np.append(inside, end)
    return (start, end), output


if TYPE_CHECKING:
    pass


ForceInput = ForceTable | Callable[[float], ArrayLike]  # three forces, N, at time t (s)


def force_function(forces: ForceInput) -> tuple[Callable[[float], np.ndarray], tuple | None]:
    if isinstance(forces, ForceTable):
        from scipy.interpolate import CubicSpline  # SciPy only when simulating

        _check_table_forces(forces)
        with np.errstate(over="ignore", invalid="ignore"):
            try:
                spline = CubicSpline(forces.time, forces.force, axis=0)
            except ValueError:  # the spline's slopes overflow
                message = largest_force(forces, lambda t: np.zeros(3), 0.0)
                raise SimulationError(
                    f"forces: the cubic spline through the table overflows; {message}"
                ) from None
        return (lambda t: spline(t)), (float(forces.time[0]), float(forces.time[-1]))
    if callable(forces):
        return _checked_callable(forces), None
    raise MotionError(f"forces = {type(forces).__name__}: expected a ForceTable or a callable")


def largest_force(forces: ForceInput, force_of: Callable[[float], np.ndarray], t: float) -> str:
    """The largest applied force (in the table, or of the function at ``t``), for the
    message of an integration that broke down."""
    if isinstance(forces, ForceTable):
        row, leg = np.unravel_index(np.argmax(np.abs(forces.force)), forces.force.shape)
        value, when = forces.force[row, leg], forces.time[row]
    else:
        applied = np.asarray(force_of(t), dtype=float)
        leg = int(np.argmax(np.abs(applied)))
        value, when = applied[leg], t
    largest = f"f_{LEG_NAMES[leg]} = {show(value)} N at t = {show_time(when)} s"
    return f"check the forces' magnitudes (the largest, {largest})"
