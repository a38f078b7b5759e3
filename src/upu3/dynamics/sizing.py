"""Actuator sizing: what each actuator must deliver along a run.

Per actuator A, B, C: peak |force|, RMS force, peak |power|, positive and negative work,
peak slider speed and acceleration, the stroke used and, given the manipulator, its
margin to the stroke limits of ``[limits]``. This is the one sizing
computation: :meth:`InverseDynamicsResult.summary` returns it, ``upu3 size`` prints it
and ``upu3 reproduce`` prints and writes its peaks and net work.

How the integrals over time are taken
-------------------------------------
The RMS force and the work are integrals over the samples' times. Each is the exact
integral of the *piecewise-quadratic interpolant* of the samples, the parabola through
three consecutive samples that Simpson's rule integrates: panels ``(t0, t1, t2)``,
``(t2, t3, t4)``, ...; with an even number of samples, the last interval is the last
parabola's (Cartwright's end correction, as ``scipy.integrate.simpson`` does since
SciPy 1.11); two samples give the straight line (the trapezoid). Why this rule:

- the motions are smooth, and a smooth signal is integrated with an error of order
  ``h^4`` (Simpson's) rather than the trapezoid's ``h^2``; on a uniform grid the RMS of a
  known signal matches its continuous RMS to that order (tests/test_sizing.py);
- the positive and the negative work are the integrals of the positive and negative
  parts of the *same* interpolant, split at its exact zeros within each panel: they
  add up to the net work (the interpolant's integral, Simpson's rule), the positive
  work can never come out negative, and a sign change between samples costs no
  accuracy beyond the interpolant's own. (Simpson's weights applied to the clipped
  samples would lose both: a clipped signal has kinks, and on a grid whose step more
  than doubles the weights turn negative.)
- the mean square is the integral of the interpolant's square (a quartic, integrated
  exactly by three-point Gauss-Legendre quadrature on each panel), so it is never
  negative either.

The peaks and the stroke are those of the samples themselves; the margins are the
stroke's distance from the limits (negative beyond them, as ``--allow-limits`` lets a
solve go).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import MotionError, show
from ..model.constants import Model
from ..model.manipulator import Manipulator
from ..model.paper import LEG_NAMES
from ..views import View, Viewed, data_frame, number
from .integrals import interpolant_integrals

if TYPE_CHECKING:  # result.py imports this module where summary() is called
    from .result import InverseDynamicsResult

# The keys of ActuatorSizing.to_dict(), in order, each in SI units.
SIZING_KEYS = (
    "peak_force",
    "rms_force",
    "peak_power",
    "positive_work",
    "negative_work",
    "net_work",
    "peak_speed",
    "peak_acceleration",
    "stroke_min",
    "stroke_max",
)

# The keys added after SIZING_KEYS when the manipulator's stroke limits are known (m).
MARGIN_KEYS = ("stroke_margin_low", "stroke_margin_high")

# Units of SIZING_KEYS and MARGIN_KEYS (for tables and their headers).
SIZING_UNITS = {
    "peak_force": "N",
    "rms_force": "N",
    "peak_power": "W",
    "positive_work": "J",
    "negative_work": "J",
    "net_work": "J",
    "peak_speed": "m/s",
    "peak_acceleration": "m/s^2",
    "stroke_min": "m",
    "stroke_max": "m",
    "stroke_margin_low": "m",
    "stroke_margin_high": "m",
}


# Short titles of SIZING_KEYS, for tables (`upu3 size`, the report; units apart).
SIZING_TITLES = {
    "peak_force": "peak |f|",
    "rms_force": "RMS f",
    "peak_power": "peak |P|",
    "positive_work": "work > 0",
    "negative_work": "work < 0",
    "net_work": "net work",
    "peak_speed": "peak |v32|",
    "peak_acceleration": "peak |a32|",
    "stroke_min": "stroke min",
    "stroke_max": "stroke max",
    "stroke_margin_low": "margin to min",
    "stroke_margin_high": "margin to max",
}


@dataclass(frozen=True, repr=False)
class ActuatorSizing(Viewed):
    """What one actuator must deliver along a run.

    Attributes
    ----------
    name : str
        ``"A"``, ``"B"`` or ``"C"``.
    peak_force : float
        Largest ``|f|`` over the samples, N.
    rms_force : float
        ``sqrt(1/T int f^2 dt)`` over the run's span ``T``, N.
    peak_power : float
        Largest ``|P|``, ``P = f v32``, over the samples, W.
    positive_work, negative_work : float
        ``int max(P, 0) dt`` (>= 0: the actuator delivers it) and ``int min(P, 0) dt``
        (<= 0: the actuator absorbs it), J. Their sum is the net work.
    peak_speed : float
        Largest slider speed ``|v32|``, m/s.
    peak_acceleration : float
        Largest slider acceleration ``|gamma32|``, m/s^2.
    stroke_min, stroke_max : float
        Smallest and largest slider position ``lambda32`` reached, m.
    net_work : float
        ``int P dt`` by ``scipy.integrate.simpson`` (the number ``upu3 reproduce`` has
        always printed), J; equal to ``positive_work + negative_work`` to round-off
        (SciPy before 1.11 averages two rules when the samples are even in number,
        which differs from the end correction by the order of the rule's error).
    stroke_margin_low, stroke_margin_high : float or None
        ``stroke_min - limits.stroke[0]`` and ``limits.stroke[1] - stroke_max``: how far
        the stroke used stays from the manipulator's stroke limits, m (negative: beyond
        them). None when the sizing was computed without the manipulator.
    """

    name: str
    peak_force: float
    rms_force: float
    peak_power: float
    positive_work: float
    negative_work: float
    peak_speed: float
    peak_acceleration: float
    stroke_min: float
    stroke_max: float
    net_work: float
    stroke_margin_low: float | None = None
    stroke_margin_high: float | None = None

    @property
    def keys(self) -> tuple[str, ...]:
        """:data:`SIZING_KEYS`, then :data:`MARGIN_KEYS` when the margins are known."""
        return SIZING_KEYS + (MARGIN_KEYS if self.stroke_margin_low is not None else ())

    def to_dict(self) -> dict[str, float]:
        """The JSON object of this actuator: the keys of :data:`SIZING_KEYS` and, when the
        manipulator's limits were given, :data:`MARGIN_KEYS`; SI units."""
        return {key: getattr(self, key) for key in self.keys}

    def view(self) -> View:
        """Each number with its unit."""
        facts = [(key, f"{number(getattr(self, key))} {SIZING_UNITS[key]}") for key in self.keys]
        return View(f"ActuatorSizing {self.name}", facts)


@dataclass(frozen=True, repr=False)
class Sizing(Viewed):
    """The sizing of the three actuators along one run.

    Attributes
    ----------
    A, B, C : ActuatorSizing
        One per actuator; also ``sizing["A"]``.
    duration : float
        Span of the samples' times, s.
    samples : int
        Number of samples.
    peak_yaw_moment : float or None
        Largest ``|M_yaw|`` an outside agent must apply to keep the platform from
        turning, N m (None for a result computed without reactions).
    stroke_limit : (float, float) or None
        The manipulator's ``limits.stroke`` the margins are measured to, m; None when the
        sizing was computed without the manipulator.

    Notes
    -----
    Iterating gives ``A``, ``B``, ``C``; :meth:`to_frame` has one row per actuator.
    """

    A: ActuatorSizing
    B: ActuatorSizing
    C: ActuatorSizing
    duration: float
    samples: int
    peak_yaw_moment: float | None
    stroke_limit: tuple[float, float] | None = None

    @property
    def keys(self) -> tuple[str, ...]:
        """The keys of each actuator's :meth:`~ActuatorSizing.to_dict`, in order."""
        return self.A.keys

    @property
    def actuators(self) -> tuple[ActuatorSizing, ActuatorSizing, ActuatorSizing]:
        """``(A, B, C)``."""
        return (self.A, self.B, self.C)

    def __getitem__(self, name: str) -> ActuatorSizing:
        if name not in LEG_NAMES:
            raise KeyError(f"no actuator {name!r}: the actuators are {', '.join(LEG_NAMES)}")
        return getattr(self, name)

    def __iter__(self) -> Iterator[ActuatorSizing]:
        return iter(self.actuators)

    def __len__(self) -> int:
        return len(LEG_NAMES)

    def to_dict(self) -> dict[str, dict[str, float]]:
        """``{"A": {...}, "B": {...}, "C": {...}}``, each as :meth:`ActuatorSizing.to_dict`
        (every number, ``net_work`` included)."""
        return {item.name: item.to_dict() for item in self.actuators}

    def units(self) -> dict[str, str]:
        """The unit of each key of an actuator's :meth:`~ActuatorSizing.to_dict`."""
        return {key: SIZING_UNITS[key] for key in self.keys}

    def to_frame(self) -> Any:
        """A pandas DataFrame: one row per actuator (index ``A``, ``B``, ``C``), the keys
        of :meth:`to_dict` as columns, their units in ``frame.attrs["units"]``. Needs
        pandas (imported here only)."""
        columns = {key: np.array([getattr(item, key) for item in self]) for key in self.keys}
        frame = data_frame(columns, self.units(), "Sizing")
        frame.index = list(LEG_NAMES)
        frame.index.name = "actuator"
        return frame

    def view(self) -> View:
        """Samples, duration, the peak yaw moment and a table of every key per actuator."""
        facts = [
            ("samples", number(self.samples)),
            ("duration", f"{number(self.duration)} s"),
            ("peak |M_yaw|", f"{number(self.peak_yaw_moment)} N m"),
        ]
        if self.stroke_limit is not None:
            facts.append(("stroke limit", f"{number(self.stroke_limit[0])} .. "
                          f"{number(self.stroke_limit[1])} m"))  # fmt: skip
        rows = [
            (f"{key} {SIZING_UNITS[key]}", *(number(getattr(a, key)) for a in self))
            for key in self.keys
        ]
        return View("Sizing of actuators A, B, C", facts, ("", *LEG_NAMES), rows)


def size_actuators(
    result: InverseDynamicsResult, manipulator: Manipulator | Model | None = None
) -> Sizing:
    """The sizing of the three actuators along ``result`` (see the module's notes on the
    integrals).

    Parameters
    ----------
    result : InverseDynamicsResult
        With its samples' times (a result of ``solve_motion``, or of ``inverse_dynamics``
        given ``times``), two or more, increasing.
    manipulator : Manipulator or Model, optional
        The manipulator the result was solved on: its stroke limits (``[limits] stroke``,
        by default ``[0, l2]``) give each actuator's ``stroke_margin_low`` and
        ``stroke_margin_high``, m. Without it the margins are None.

    Raises
    ------
    MotionError
        The result has no times, fewer than two samples, or times that do not increase;
        ``manipulator`` is neither a Manipulator nor a Model.
    """
    stroke_limit = _stroke_limit(manipulator)
    time = result.time
    if time is None:
        raise MotionError(
            "summary: the result has no times (the work and RMS force are integrals over "
            "time: solve a motion, or give inverse_dynamics times=...)"
        )
    if len(result) < 2:
        raise MotionError(
            f"summary: the result has {len(result)} sample; the work and RMS force need at least 2"
        )
    steps = np.diff(time)
    if not np.all(steps > 0):
        bad = int(np.flatnonzero(~(steps > 0))[0]) + 1
        raise MotionError(
            f"summary: time[{bad}] = {show(time[bad])} s does not come after "
            f"time[{bad - 1}] = {show(time[bad - 1])} s: times must increase"
        )
    from scipy.integrate import simpson  # SciPy's integrators only when sizing

    force, power = result.force, result.power
    duration = float(time[-1] - time[0])
    positive, negative, square = interpolant_integrals(time, power, force)
    net = simpson(power, x=time, axis=0)
    columns = {
        "peak_force": np.max(np.abs(force), axis=0),
        "rms_force": np.sqrt(square / duration),
        "peak_power": np.max(np.abs(power), axis=0),
        "positive_work": positive,
        "negative_work": negative,
        "peak_speed": np.max(np.abs(result.slider_velocity), axis=0),
        "peak_acceleration": np.max(np.abs(result.slider_acceleration), axis=0),
        "stroke_min": np.min(result.slider_position, axis=0),
        "stroke_max": np.max(result.slider_position, axis=0),
        "net_work": net,
    }
    if stroke_limit is not None:
        low, high = stroke_limit
        columns["stroke_margin_low"] = columns["stroke_min"] - low
        columns["stroke_margin_high"] = high - columns["stroke_max"]
    actuators = [
        ActuatorSizing(name, **{key: float(values[leg]) for key, values in columns.items()})
        for leg, name in enumerate(LEG_NAMES)
    ]
    yaw = None if result.reactions is None else float(np.max(np.abs(result.yaw_moment)))
    return Sizing(
        *actuators,
        duration=duration,
        samples=len(result),
        peak_yaw_moment=yaw,
        stroke_limit=stroke_limit,
    )


def _stroke_limit(manipulator: Manipulator | Model | None) -> tuple[float, float] | None:
    """The manipulator's ``limits.stroke`` as two floats, m (None without a manipulator)."""
    if manipulator is None:
        return None
    if isinstance(manipulator, Manipulator):
        manipulator = manipulator.model
    if not isinstance(manipulator, Model):
        raise MotionError(
            f"summary: manipulator = {show(manipulator)}: expected a upu3.Manipulator or a "
            "Model (whose [limits] stroke the margins are measured to)"
        )
    low, high = manipulator.joint_limits.stroke
    return float(low), float(high)
