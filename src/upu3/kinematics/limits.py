"""The joint limits checked on the joints a solve computed: the first violation refused
(:class:`~upu3.errors.LimitError`) or, when the caller allows it, warned about
(:class:`~upu3.errors.LimitWarning`).

The limits are the manipulator's (:class:`~upu3.model.limits.Limits`, on
``Model.joint_limits``); the check is a vectorized comparison of ``joint_position``
(N, 3, 3) with their ranges. The compiled kernel makes the same comparison per sample
and words its report with :func:`limit_message`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..conditioning import NO_LIMITS, warn_near_singular
from ..errors import LimitError, LimitWarning, at_sample
from ..model.constants import Model, as_model
from ..model.limits import LIMIT_FIELDS, Limits
from ..model.paper import LEG_NAMES
from .inverse import inverse_kinematics, sample_text

if TYPE_CHECKING:
    from ..model.manipulator import Manipulator

# The check's key in a chunked run's warning tally (upu3.conditioning.WarningTally).
LIMIT_CHECK = "joint limits"


def _number(value: float) -> str:
    """A value for a message: twelve significant digits, as Python writes that number
    (the kernel's and the reference's joints agree to far more)."""
    return repr(float(f"{float(value):.12g}"))


def limit_message(
    limits: Limits, index: int, leg: int, joint: int, value: float, time: np.ndarray | None
) -> str:
    """``"leg B at t = 1.25 s (sample 125): slider position lambda32 = 1.02 m is beyond the
    stroke limit max = 1.0 m (limits.stroke = [0.0, 1.0])"``.

    Parameters
    ----------
    limits : Limits
        The manipulator's limits.
    index, leg, joint : int
        The sample (in the arrays computed), the leg (0, 1, 2 for A, B, C) and the joint
        (0 ``phi10``, 1 ``phi21``, 2 ``lambda32``).
    value : float
        The joint's value, rad or m.
    time : ndarray, shape (N,), optional
        The samples' times, s.
    """
    return f"leg {LEG_NAMES[leg]} at {sample_text(index, time)}: " + joint_limit_text(
        limits, joint, value
    )


def joint_limit_text(limits: Limits, joint: int, value: float) -> str:
    """``"slider position lambda32 = 1.02 m is beyond the stroke limit max = 1.0 m
    (limits.stroke = [0.0, 1.0])"``: joint ``joint`` (0 ``phi10``, 1 ``phi21``, 2
    ``lambda32``) at ``value`` (rad or m) against its range."""
    name, unit, what = LIMIT_FIELDS[joint]
    low, high = getattr(limits, name)
    shown = math.degrees(value) if unit == "deg" else value
    side, bound = ("min", low) if shown < low else ("max", high)
    kind = "stroke limit" if name == "stroke" else "limit"
    return (
        f"{what} = {_number(shown)} {unit} is beyond the {kind} {side} = {_number(bound)} "
        f"{unit} (limits.{name} = [{_number(low)}, {_number(high)}])"
    )


def limit_data(limits: Limits, joint: int, value: float) -> dict:
    """The data of a :class:`~upu3.errors.LimitError` for joint ``joint`` at ``value`` (rad
    or m): ``parameter`` ``"limits.stroke"``, ``"limits.phi10_deg"``...; ``value`` and
    ``limit`` (min, max) in the limit's unit (m, or degrees for the angles)."""
    name, unit, _ = LIMIT_FIELDS[joint]
    shown = math.degrees(value) if unit == "deg" else float(value)
    low, high = getattr(limits, name)
    return {"parameter": f"limits.{name}", "value": shown, "limit": (float(low), float(high))}


def limit_warning(text: str, limit: object, count: int) -> LimitWarning:
    """The warning for ``count`` samples beyond the limits; ``text`` names the first."""
    return LimitWarning(f"{text}; {count} sample(s) beyond the joint limits (allowed)")


def settle_limits(
    limits: Limits,
    index: int,
    leg: int,
    joint: int,
    value: float,
    count: int,
    time: np.ndarray | None,
    allow: bool,
    stacklevel: int,
) -> None:
    """Refuse the first violation (``LimitError``), or warn about it and the ``count``
    samples beyond the limits when ``allow`` (counted once over a chunked run)."""
    text = limit_message(limits, index, leg, joint, value, time)
    if not allow:
        raise LimitError(text, **limit_data(limits, joint, value), **at_sample(index, time, leg))
    warn_near_singular(LIMIT_CHECK, text, None, count, stacklevel + 1, limit_warning)


def within_limits(limits: Limits, joint_position: np.ndarray) -> np.ndarray:
    """Whether each sample's joints (N, 3, 3) all lie within ``limits``; (N,) bool."""
    ranges = limits.ranges()
    inside = (joint_position >= ranges[:, 0]) & (joint_position <= ranges[:, 1])
    return np.all(inside.reshape(inside.shape[0], 9), axis=1)


def first_violation(limits: Limits, joint_position: np.ndarray) -> tuple[int, int, int, int] | None:
    """``(sample, leg, joint, count)`` of the first sample beyond ``limits`` (its first leg
    A, B, C, and in that leg its first joint phi10, phi21, lambda32) and the number of
    samples beyond; None when every joint is within its range.

    ``joint_position`` has shape (N, 3, 3), ``[sample, leg, (phi10 rad, phi21 rad,
    lambda32 m)]``: a vectorized comparison with the ranges (the sliders alone when no
    angle is limited).
    """
    ranges = limits.ranges()
    if limits.angles_limited:
        beyond = (joint_position < ranges[:, 0]) | (joint_position > ranges[:, 1])
        beyond = beyond.reshape(beyond.shape[0], 9)  # [sample, 3 leg + joint]
        joints = 3
    else:  # the stroke alone: compare the sliders only
        sliders = joint_position[..., 2]
        beyond = (sliders < ranges[2, 0]) | (sliders > ranges[2, 1])  # [sample, leg]
        joints = 1
    bad = np.any(beyond, axis=1)
    if not np.any(bad):
        return None
    index = int(np.argmax(bad))
    leg, joint = divmod(int(np.argmax(beyond[index])), joints)
    return index, leg, joint if joints == 3 else 2, int(np.count_nonzero(bad))


def check_joint_limits(
    limits: Limits,
    joint_position: np.ndarray,
    time: np.ndarray | None = None,
    allow: bool = False,
    stacklevel: int = 2,
) -> None:
    """Check every sample's joints against ``limits``.

    Parameters
    ----------
    limits : Limits
        The manipulator's limits (``Model.joint_limits``).
    joint_position : ndarray, shape (N, 3, 3)
        ``[sample, leg, (phi10 rad, phi21 rad, lambda32 m)]``.
    time : ndarray, shape (N,), optional
        Times of the samples, s, for the message.
    allow : bool
        Warn (:class:`~upu3.errors.LimitWarning`) instead of raising.

    Raises
    ------
    LimitError
        At the first sample beyond a limit (:func:`first_violation`), naming leg, time,
        value and limit.
    """
    found = first_violation(limits, joint_position)
    if found is None:
        return
    index, leg, joint, count = found
    value = float(joint_position[index, leg, joint])
    settle_limits(limits, index, leg, joint, value, count, time, allow, stacklevel + 1)


def limit_violations(
    manipulator: Manipulator | Model, position: np.ndarray, time: np.ndarray | None = None
) -> tuple[int, str | None]:
    """The samples of ``position`` (N, 3), m, beyond the manipulator's joint limits: their
    number and the message naming the first (None when there is none), for reports
    (``upu3 check``); near-singular poses are not refused here.

    Raises
    ------
    UnreachablePoseError
        For a pose no leg can reach (:func:`~upu3.kinematics.inverse_kinematics`).
    """
    model = as_model(manipulator)
    configuration = inverse_kinematics(model, position, time, NO_LIMITS)
    found = first_violation(model.joint_limits, configuration.joint_position)
    if found is None:
        return 0, None
    index, leg, joint, count = found
    value = float(configuration.joint_position[index, leg, joint])
    return count, limit_message(model.joint_limits, index, leg, joint, value, time)
