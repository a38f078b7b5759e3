"""Every singularity test of the library, in one place.

Three dimensionless condition numbers decide how close a pose is to a singularity:
gimbal lock of a base universal joint, the actuation matrix (parallel singularity) and
the legs' constraint couples (constraint singularity). :class:`ConditionLimits` says
when to warn and when to refuse; :func:`check_condition` applies it. The same module
says which rotations the legs leave free (:func:`free_rotations`): the one definition
of "free" that the mobility report, both dynamics methods and forward dynamics use.
"""

from __future__ import annotations

import contextlib
import math
import warnings
from collections.abc import Iterator
from contextvars import ContextVar
from dataclasses import dataclass

import numpy as np

from .errors import MotionError, NearSingularWarning, SingularPoseError, show

# Joints closer than this (relative) to a singularity are refused.
SINGULAR_TOLERANCE = 1e-10


# A singular value of the unit constraint couples below this fraction of the largest is
# zero to round-off (the couples come out of rotation matrices to about 1e-16): the
# platform is free about that direction. Between this and 1 / ConditionLimits.error the
# pose is refused as a constraint singularity, so no result ever jumps from one to the other.
FREE_TOLERANCE = 1e-12


DEFAULT_WARNING = 1e3  # condition number: about three digits of the forces are lost


@dataclass(frozen=True)
class ConditionLimits:
    """How close to a singularity a pose may come.

    Three dimensionless condition numbers are watched at every sample, by
    :func:`inverse_kinematics` and so by every method: of each base universal
    joint, ``|A1A4| / (distance of A4 from the joint's first axis)`` (1 / sine
    of the angle between leg and axis; infinite in gimbal lock); of the
    actuation matrix whose rows are the legs' unit vectors (2-norm, see
    :func:`actuation_condition`; infinite at a parallel singularity); and of
    the legs' unit constraint couples (see :func:`constraint_condition`;
    infinite at a constraint singularity, where the legs can no longer hold
    the platform's orientation and the couples they need grow without bound).

    Attributes
    ----------
    warning : float
        Above this a :class:`~upu3.errors.NearSingularWarning` names the first
        sample, the joint and the condition number (default 1e3: about three
        digits of the forces are lost; lowered to ``error`` when only a smaller
        ``error`` is given).
    error : float
        Above this the pose is refused with
        :class:`~upu3.errors.SingularPoseError` (default 1e10).
    """

    warning: float | None = None
    error: float = 1.0 / SINGULAR_TOLERANCE

    def __post_init__(self) -> None:
        if self.warning is None:  # the default warning, never above the error limit
            error = self.error
            number = isinstance(error, int | float) and not isinstance(error, bool)
            default = DEFAULT_WARNING if not number else min(DEFAULT_WARNING, error)
            object.__setattr__(self, "warning", default)
        for name in ("warning", "error"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not (value >= 1.0):
                raise MotionError(f"condition limit {name} = {show(value)}: must be a number >= 1")
        if self.warning > self.error:
            raise MotionError(
                f"condition limit warning = {show(self.warning)}: must not exceed error = "
                f"{show(self.error)}"
            )


DEFAULT_LIMITS = ConditionLimits()


NO_LIMITS = ConditionLimits(warning=math.inf, error=math.inf)  # for reports on singular poses


def _couple_svd(couples: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    _, singular_values, vt = np.linalg.svd(couples)
    free = singular_values < FREE_TOLERANCE * singular_values[:, :1]
    return singular_values, vt, free


def free_rotations(couples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The platform's free rotations: unit axes normal to every constraint couple.

    The one definition of "free" of the library: the platform can turn about a
    direction when the couples' singular value along it is zero to round-off
    (below ``FREE_TOLERANCE`` times the largest). With all base axes parallel
    (vertical, as in the paper, or tilted together) every couple is normal to
    that common axis at every pose; elsewhere a free rotation appears only at
    an isolated constraint singularity.

    Parameters
    ----------
    couples : ndarray, shape (N, 3, 3)
        Unit couple direction of each leg (:func:`constraint_couples`).

    Returns
    -------
    directions : ndarray, shape (N, 3, 3)
        Right singular vectors of the couples, ``[sample, k, component]``, by
        decreasing singular value (the free ones last).
    free : ndarray of bool, shape (N, 3)
        Whether direction k is free.
    """
    _, directions, free = _couple_svd(couples)
    return directions, free


def constraint_condition(couples: np.ndarray) -> np.ndarray:
    """Condition number of the constraint couples, (N,): the largest singular value over the
    smallest one that is not free (:func:`free_rotations`).

    It bounds how much larger than the moment they resist the couples must be.
    For vertical base axes (one free rotation) it is that of the two horizontal
    couples, about 1; for base axes tilted by ``eps`` rad apart it is of order
    ``1 / eps``: a constraint singularity, infinite when the couples degenerate
    at a pose that is not free by construction.

    Parameters
    ----------
    couples : ndarray, shape (N, 3, 3)
        Unit couple direction of each leg.
    """
    singular_values, _, free = _couple_svd(couples)
    held = np.where(free, np.inf, singular_values).min(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        condition = singular_values[:, 0] / held
    return np.where(np.isfinite(condition), condition, np.inf)


def actuation_condition(leg_unit_vectors: np.ndarray) -> np.ndarray:
    """2-norm condition number of the actuation matrix, whose rows are the legs' unit
    vectors; shape (N,), infinite at a parallel singularity.

    The library's one test for parallel singularities: :func:`inverse_kinematics`
    checks it against the caller's :class:`ConditionLimits` for every method.

    Parameters
    ----------
    leg_unit_vectors : ndarray, shape (N, 3, 3)
        ``[sample, leg, component]``, frame 0.
    """
    singular_values = np.linalg.svd(leg_unit_vectors, compute_uv=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        condition = singular_values[:, 0] / singular_values[:, -1]
    return np.where(np.isfinite(condition), condition, np.inf)


class WarningTally:
    """The :class:`~upu3.errors.NearSingularWarning` of a run computed in chunks, one per
    check: the first sample's text and the count of samples beyond the limit, summed.

    Inside :meth:`collecting`, :func:`check_condition` counts here instead of warning;
    :meth:`emit` then warns once per check, as a call on every sample at once would.
    """

    def __init__(self) -> None:
        # check (the code of its message) -> [first text, limit, samples beyond]
        self._seen: dict[object, list] = {}
        self._order: dict[object, int] = {}  # every check met, in the order first met

    @contextlib.contextmanager
    def collecting(self) -> Iterator[None]:
        token = _TALLY.set(self)
        try:
            yield
        finally:
            _TALLY.reset(token)

    def met(self, check: object) -> None:
        """``check`` ran (warning or not): the warnings come in the order the checks run."""
        self._order.setdefault(check, len(self._order))

    def add(self, check: object, text: str, limit: float, count: int) -> None:
        if check in self._seen:
            self._seen[check][2] += count
        else:
            self._seen[check] = [text, limit, count]

    def emit(self) -> None:
        """Warn once per check that found samples beyond its limit, in the order the checks
        run (as one call on every sample warns), then forget them."""
        seen, self._seen = self._seen, {}
        for check in sorted(seen, key=lambda check: self._order.get(check, len(self._order))):
            text, limit, count = seen[check]
            warnings.warn(_near_singular(text, limit, count), stacklevel=3)


_TALLY: ContextVar[WarningTally | None] = ContextVar("upu3_warning_tally", default=None)


def _near_singular(text: str, limit: float, count: int) -> NearSingularWarning:
    return NearSingularWarning(f"{text} > {limit:.3g}; {count} sample(s) beyond the limit)")


def check_condition(condition: np.ndarray, limits: ConditionLimits, time, describe) -> None:
    """Raise beyond ``limits.error``, warn beyond ``limits.warning``; ``condition`` (N, k).

    ``describe(i, k, value)`` words the first sample beyond. Inside
    :meth:`WarningTally.collecting` the warning is counted there instead."""
    tally = _TALLY.get()
    check = getattr(describe, "__code__", describe)  # one check is one call site
    if tally is not None:
        tally.met(check)
    for limit, action in ((limits.error, "error"), (limits.warning, "warning")):
        beyond = ~(condition <= limit)  # nan counts as beyond
        if not np.any(beyond):
            continue
        i, leg = np.argwhere(beyond)[0]
        text = describe(int(i), int(leg), float(condition[i, leg]))
        if action == "error":
            raise SingularPoseError(f"{text}, limit {limit:.3g})")
        count = int(np.count_nonzero(np.any(beyond, axis=1)))
        if tally is not None:
            tally.add(check, text, limit, count)
        else:
            warnings.warn(_near_singular(text, limit, count), stacklevel=3)
        return
