"""Exceptions raised by upu3 for bad input.

Every error names the parameter, the value it received and the rule it broke,
so that the command line can print it as one line.
"""

from __future__ import annotations

from collections.abc import Mapping
from contextvars import ContextVar
from typing import Any

import numpy as np


class Upu3Error(ValueError):
    """Base class of every user-facing error of upu3.

    Besides its one-line message, an error that concerns a value carries it, so that code
    need not parse the message (each None when it does not apply).

    Attributes
    ----------
    parameter : str or None
        The input at fault: ``"position"`` (a pose of G), ``"limits.stroke"``,
        ``"force"``, ...
    value : float or None
        The number that broke the rule: a slider position (m), a joint angle (rad), a
        condition number, a force (N).
    limit : float, (float, float) or None
        The limit it broke, in the unit of :attr:`value` (a range as ``(min, max)``).
    leg : str or None
        ``"A"``, ``"B"`` or ``"C"`` when one leg is at fault.
    sample : int or None
        The index of the sample at fault in the whole run.
    time : float or None
        That sample's time, s, when the samples have times.
    """

    parameter: str | None = None
    value: Any = None
    limit: Any = None
    leg: str | None = None
    sample: int | None = None
    time: float | None = None

    def __init__(self, *args: Any, **data: Any) -> None:
        super().__init__(*args)
        for name, value in data.items():
            if name not in _DATA:
                raise TypeError(f"{type(self).__name__}: unknown keyword {name!r}")
            setattr(self, name, value)


_DATA = ("parameter", "value", "limit", "leg", "sample", "time")


def at_sample(index: int, time: Any = None, leg: int | None = None) -> dict[str, Any]:
    """The keywords of an error about sample ``index`` of the arrays being computed (its
    number in the whole run, :func:`sample_number`), its time from ``time`` (N,) when
    given, and leg number ``leg`` as its name."""
    data: dict[str, Any] = {"sample": sample_number(index)}
    data["time"] = None if time is None else float(np.asarray(time)[index])
    if leg is not None:
        data["leg"] = "ABC"[int(leg)]
    return data


class ConfigError(Upu3Error):
    """A manipulator description (TOML file or constructor argument) is invalid."""


class MotionError(Upu3Error):
    """A motion, a time grid or an array of samples is invalid."""


class UnreachablePoseError(Upu3Error):
    """A platform pose cannot be reached by one of the legs."""


class SingularPoseError(Upu3Error):
    """A platform pose is at (or numerically at) a singular configuration."""


class LimitError(Upu3Error):
    """A pose breaks a joint limit of the manipulator (a slider's stroke, a universal
    joint's angle range): :attr:`upu3.Manipulator.limits`."""


class NearSingularWarning(UserWarning):
    """A pose is close to a singular configuration: results lose accuracy there.

    The message names the kind of singularity and the limit only, the same for every
    pose of one check, so that Python's default filter shows the warning once per call
    site (200 near-singular poses in a loop: one warning). The first sample beyond the
    limit is in the attributes (each None when it does not apply).

    Attributes
    ----------
    detail : str or None
        The full sentence: the pose, its time and sample, the condition number, the
        limit and how many samples of the call were beyond it (what ``upu3`` prints).
    position : ndarray, shape (3,), or None
        That pose of G in frame 0, m (None for forward kinematics, whose input is the
        sliders).
    sample : int or None
        Its index in the call's samples.
    time : float or None
        Its time, s, when the samples have times.
    condition : float or None
        Its condition number (dimensionless).
    limit : float or None
        The warning limit it exceeded (``ConditionLimits.warning``, dimensionless).
    leg : str or None
        ``"A"``, ``"B"`` or ``"C"`` when one leg is at fault (gimbal lock).
    count : int or None
        How many samples of the call were beyond the limit.
    """

    detail: str | None = None
    position: Any = None
    sample: int | None = None
    time: float | None = None
    condition: float | None = None
    limit: float | None = None
    leg: str | None = None
    count: int | None = None

    def __init__(self, *args: Any, **data: Any) -> None:
        super().__init__(*args)
        for name, value in data.items():
            if name not in _WARNING_DATA:
                raise TypeError(f"{type(self).__name__}: unknown keyword {name!r}")
            setattr(self, name, value)


_WARNING_DATA = ("detail", "position", "sample", "time", "condition", "limit", "leg", "count")


class LimitWarning(UserWarning):
    """A pose breaks a joint limit, and the caller allowed it (``allow_limits=True``)."""


class IgnoredColumnsWarning(UserWarning):
    """A table read (trajectory, forces) has columns its reader does not use: ignored."""


def plain(value: Any) -> Any:
    """``value`` with NumPy scalars and arrays turned into Python numbers and lists (and
    upu3's derived defaults into plain floats and tuples), for messages and documents."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, float):
        return float(value)
    # map(), not comprehensions: one frame a level of nesting (a comprehension is a
    # second one before Python 3.12).
    if isinstance(value, list | tuple):
        items = list(map(plain, value))
        return items if isinstance(value, list) else tuple(items)
    if isinstance(value, Mapping):
        return dict(zip(value.keys(), map(plain, value.values()), strict=True))
    return value


def show(value: Any, width: int = 60) -> str:
    """``repr(value)`` of plain numbers (5.0, never np.float64(5.0)), shortened to
    ``width`` characters for one-line messages."""
    text = repr(plain(value))
    return text if len(text) <= width else text[: width - 3] + "..."


def show_time(t: float) -> str:
    """A time (s) for a message: twelve significant digits, written as Python writes that
    number (``2.4``, never ``2.4000000000000004``; ``1e+300``), the unit left to the caller.

    Every message that prints a time uses it, so the same instant reads the same everywhere.
    """
    value = float(t)
    if not np.isfinite(value):
        return repr(value)
    return repr(float(f"{value:.12g}"))


# The number of the first sample of the arrays being computed: nonzero while a chunk of a
# longer run is (upu3.dynamics.api.solve_motion_chunks), so that a message names the
# sample's index in the whole run, as a call on every sample at once would.
_FIRST_SAMPLE: ContextVar[int] = ContextVar("upu3_first_sample", default=0)


def sample_number(index: int) -> int:
    """The index, in the whole run, of sample ``index`` of the arrays being computed."""
    return int(index) + _FIRST_SAMPLE.get()


class _NumberedFrom:
    """The context of :func:`samples_numbered_from` (a class: entered on every call of
    inverse dynamics, where a generator-based context costs more than the kernel)."""

    __slots__ = ("first", "token")

    def __init__(self, first: int) -> None:
        self.first = int(first)

    def __enter__(self) -> None:
        self.token = _FIRST_SAMPLE.set(self.first)

    def __exit__(self, *exception: object) -> None:
        _FIRST_SAMPLE.reset(self.token)


def samples_numbered_from(first: int) -> _NumberedFrom:
    """Inside, messages number the samples from ``first`` (:func:`sample_number`)."""
    return _NumberedFrom(first)
