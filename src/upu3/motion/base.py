"""What a motion of the platform centre G provides, and the times it is sampled at.

A motion is anything with a ``duration`` (s) and a method
``evaluate(times) -> MotionSamples``; :class:`~upu3.motion.cosine.CosineMotion` is the
paper's eq. (4). Arrays are batch first: N times, N samples of shape (3,).
"""

from __future__ import annotations

import fractions
import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from ..arrays import as_times
from ..errors import MotionError, show, show_time
from ..views import View, Viewed, number, span


@dataclass(frozen=True, repr=False)
class MotionSamples(Viewed):
    """The motion of G sampled at N times.

    Attributes
    ----------
    time : ndarray, shape (N,)
        Times, s.
    position : ndarray, shape (N, 3)
        ``(x0G, y0G, z0G)``, m, frame 0 (z0 down).
    velocity : ndarray, shape (N, 3)
        m/s.
    acceleration : ndarray, shape (N, 3)
        m/s^2.
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    def view(self) -> View:
        """N, time span, the box of positions, peak speed and acceleration of G."""
        times = np.atleast_1d(self.time)
        position = np.reshape(self.position, (-1, 3))
        facts = [("time", span(times))]
        if position.shape[0]:
            low, high = position.min(axis=0), position.max(axis=0)
            facts.append(
                ("position", ", ".join(f"{a} {number(lo)} .. {number(hi)}" for a, lo, hi
                                       in zip("xyz", low, high, strict=True)) + " m")
            )  # fmt: skip
            speed = np.linalg.norm(np.reshape(self.velocity, (-1, 3)), axis=1)
            acceleration = np.linalg.norm(np.reshape(self.acceleration, (-1, 3)), axis=1)
            facts.append(("peak |v|", f"{number(speed.max())} m/s"))
            facts.append(("peak |a|", f"{number(acceleration.max())} m/s^2"))
        return View(f"MotionSamples: {times.shape[0]} samples", facts)


@runtime_checkable
class Motion(Protocol):
    """What a motion of the platform provides."""

    @property
    def duration(self) -> float:  # pragma: no cover - protocol
        """Length of the motion, s."""
        ...

    def evaluate(self, times: np.ndarray) -> MotionSamples:  # pragma: no cover - protocol
        """Position, velocity and acceleration of G at ``times`` (shape (N,), s)."""
        ...


# A time this close to the motion's start or end (s; relative to the duration for a
# motion shorter than 1 s) is that end: 2.2 is the end of durations 0.7 + 0.6 + 0.9.
END_TOLERANCE = 1e-9


def times_within(times: ArrayLike, duration: float, name: str = "times") -> np.ndarray:
    """Validate times (see :func:`as_times`) that must lie in the motion, ``0 <= t <= duration``;
    a time outside by at most :data:`END_TOLERANCE` is that end (the array returned holds
    the end itself).

    Raises :class:`~upu3.errors.MotionError` naming the first time outside and the span.
    """
    array = as_times(times, name)
    tolerance = END_TOLERANCE * min(1.0, duration)
    late = (array > duration) & (array - duration < tolerance)
    early = (array < 0.0) & (array > -tolerance)
    if np.any(late) or np.any(early):
        array = np.where(late, duration, np.where(early, 0.0, array))
    outside = np.flatnonzero((array < 0.0) | (array > duration))
    if outside.size:
        raise MotionError(
            f"{name}: t = {show_time(array[outside[0]])} s is outside the motion, 0 <= t <= "
            f"duration = {show(duration)} s"
        )
    return array


def sample_times(
    duration: float,
    times: np.ndarray | list[float] | None = None,
    samples: int | None = None,
    default_samples: int = 31,
    name: str = "times",
) -> np.ndarray:
    """The times a motion of ``duration`` (s) is sampled at: ``times`` when given (strictly
    increasing, inside ``0 <= t <= duration``), else ``samples`` (default
    ``default_samples``) uniform times, both ends included; shape (N,), s.

    Raises :class:`~upu3.errors.MotionError` naming ``name`` and the first time at fault.
    """
    if times is None:
        return uniform_times(duration, default_samples if samples is None else samples)
    array = times_within(times, duration, name)
    steps = np.diff(array)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0])
        raise MotionError(
            f"{name}: times must increase, but {show_time(array[k])} is followed by "
            f"{show_time(array[k + 1])}"
        )
    return array


def uniform_times(duration: float, samples: int) -> np.ndarray:
    """``samples`` uniform times over ``[0, duration]``, both ends included; shape (samples,)."""
    if isinstance(samples, bool) or int(samples) != samples or samples < 2:
        raise MotionError(
            f"samples = {show(samples)}: must be an integer >= 2 (both ends included)"
        )
    if not (math.isfinite(duration) and duration > 0.0):
        raise MotionError(f"duration = {show(duration)}: must be a finite number > 0 s")
    return _decimal_times(duration, int(samples))


def _decimal_times(duration: float, samples: int) -> np.ndarray:
    """``samples`` uniform times over ``[0, duration]`` (linspace), each that is a
    terminating decimal, ``k * duration / (samples - 1)`` with the duration as written
    (``repr``), the double of that decimal: 0.3, not the 0.30000000000000004 of
    ``3 * 0.1``; 1.65 of 2.2 in 4 steps."""
    times = np.linspace(0.0, duration, samples)
    step = fractions.Fraction(repr(float(duration))) / (samples - 1)  # an exact rational
    other = step.denominator  # its factors other than 2 and 5: k * step terminates
    for factor in (2, 5):  # only for k a multiple of them
        while other % factor == 0:
            other //= factor
    twos_fives = step.denominator // other
    decimals = next(q for q in range(64) if 10**q % twos_fives == 0)
    digits = step * other * 10**decimals  # an integer: step * other = digits / 10**decimals
    count = (samples - 1) // other
    if decimals > 22 or digits.numerator * count >= 2**53:  # no exact double arithmetic
        return times
    # An integer below 2**53 (exact as a double) over a power of ten up to 1e22 (exact):
    # one correct rounding.
    exact = np.arange(0, count + 1, dtype=np.float64) * float(digits)
    times[: count * other + 1 : other] = exact / 10.0**decimals
    return times


def real_number(name: str, value: object) -> float:
    """``value`` as a float when it is a real, finite number (not a bool, not text);
    else :class:`~upu3.errors.MotionError` naming ``name`` and the value."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise MotionError(f"{name} = {show(value)}: expected a number")
    try:
        number = float(value)
    except OverflowError:  # an integer beyond any float
        number = math.inf
    if not math.isfinite(number):
        raise MotionError(f"{name} = {show(value)}: must be finite")
    return number


def point(name: str, value: object, unit: str = "m") -> tuple[float, float, float]:
    """``value`` as three finite numbers ``[x, y, z]``; else a :class:`MotionError`
    naming ``name``."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise MotionError(f"{name} = {show(value)}: expected 3 numbers [x, y, z] ({unit})")
    x, y, z = (real_number(f"{name}[{k}]", v) for k, v in enumerate(value))
    return x, y, z


def positive_duration(name: str, value: object) -> float:
    """``value`` as a finite duration > 0 s; else a :class:`MotionError` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise MotionError(f"{name} = {show(value)}: expected a duration in s")
    try:
        number = float(value)
    except OverflowError:  # an integer beyond any float
        number = math.inf
    if not (math.isfinite(number) and number > 0.0):
        raise MotionError(f"{name} = {show(value)}: must be a finite number > 0 s")
    return number
