"""The compiled path's errors and warnings, worded from the kernel's status report
(:mod:`upu3.dynamics.kernel.checks`) with the reference's own message functions
(:func:`~upu3.kinematics.inverse.gimbal_message`,
:func:`~upu3.kinematics.inverse.slider_message`,
:func:`~upu3.kinematics.inverse.actuation_message`,
:func:`~upu3.kinematics.inverse.constraint_message`,
:func:`~upu3.kinematics.virtual.virtual_message`,
:func:`~upu3.kinematics.limits.settle_limits`; a non-finite input in the words of
:func:`~upu3.arrays.as_samples`).

The report holds, for each refused pose, what its message names (the sample, the leg,
the condition number or the slider position), so a refused pose is raised here, with the
reference's exception class and words, without running the reference. The reference is
run only to compute, never to word: on the whole batch when the kernel leaves a pose to
it (``R_FALLBACK``: constraint couples of rank < 2 with the reactions asked, or an
invertible but ill-conditioned matrix of eq. (8)).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..arrays import as_samples
from ..conditioning import WarningTally, checks_ran, warn_near_singular
from ..errors import (
    NearSingularWarning,
    SingularPoseError,
    UnreachablePoseError,
    Upu3Error,
    at_sample,
)
from ..kinematics.inverse import (
    actuation_message,
    constraint_message,
    gimbal_message,
    slider_data,
    slider_message,
)
from ..kinematics.limits import settle_limits
from ..kinematics.virtual import virtual_message
from . import kernel
from .reference import lagrange_reference, recursive_reference

REFERENCES = {"recursive": recursive_reference, "lagrange": lagrange_reference}


def _reference(model, method, limits, position, velocity, acceleration, time, reactions):
    """The reference on the whole batch (a pose the kernel leaves to it), its warnings
    silenced (the kernel's were issued): given to a tally of their own, never emitted."""
    with warnings.catch_warnings(), WarningTally().collecting():
        warnings.simplefilter("ignore", NearSingularWarning)
        with np.errstate(over="ignore", invalid="ignore"):
            return REFERENCES[method](
                model,
                as_samples(position, "position"),
                as_samples(velocity, "velocity"),
                as_samples(acceleration, "acceleration"),
                time,
                reactions,
                limits,
            )


def settle_report(report, model, method, limits, position, velocity, acceleration, time, reactions,
            stacklevel, allow_limits=False):  # fmt: skip
    """Raise the reference's error, or warn, in its words, for what the kernel reported;
    then the joint limits (:func:`~upu3.kinematics.limits.settle_limits`, in the words of
    the NumPy check).

    Returns None when the kernel's results stand (after any warnings), else the
    reference's result for the whole batch (a pose the kernel leaves to the reference:
    ``R_FALLBACK``, computing, not wording).
    """
    fallback = _settle_checks(
        report, model, method, limits, position, velocity, acceleration, time, reactions,
        stacklevel + 1,
    )  # fmt: skip
    if report[kernel.R_LIMIT] >= 0.0:
        settle_limits(
            model.joint_limits,
            int(report[kernel.R_LIMIT]),
            int(report[kernel.R_LIMIT_LEG]),
            int(report[kernel.R_LIMIT_JOINT]),
            float(report[kernel.R_LIMIT_VALUE]),
            int(report[kernel.R_LIMIT_COUNT]),
            time,
            allow_limits,
            stacklevel + 1,
        )
    return fallback


def pose_errors(report, model, method: str, limits, position, time) -> dict[str, Upu3Error]:
    """The errors of the refused poses in a kernel's ``report``, built from it alone.

    Parameters
    ----------
    report : ndarray, shape (REPORT_SIZE,)
        The kernel's report of ``position`` (:mod:`upu3.dynamics.kernel.checks`).
    model : Model
        The mechanism the kernel computed.
    method : str
        ``"recursive"`` or ``"lagrange"`` (eq. (8) is the recursive method's).
    limits : ConditionLimits
        The limits the kernel checked against.
    position : ndarray, shape (N, 3)
        The samples of G the report is of, m (named in the messages).
    time : ndarray, shape (N,), optional
        Their times, s (named in the messages).

    Returns
    -------
    dict
        By check (``"gimbal"``, ``"below"``, ``"above"``, ``"actuation"``,
        ``"constraint"``, ``"virtual"``, in the order the reference checks them, so the
        first is the one it raises), the exception the reference raises for that check:
        its class and words (:func:`~upu3.kinematics.inverse.gimbal_message`, ...).
    """
    errors: dict[str, Upu3Error] = {}

    if report[kernel.R_GIMBAL] >= 0.0:
        i, leg = int(report[kernel.R_GIMBAL]), int(report[kernel.R_GIMBAL_ERROR_LEG])
        value = float(report[kernel.R_GIMBAL_ERROR_VALUE])
        text = gimbal_message(position, i, leg, value, time)
        errors["gimbal"] = SingularPoseError(
            f"{text}, limit {limits.error:.3g})", parameter="position", value=value,
            limit=float(limits.error), **at_sample(i, time, leg),
        )  # fmt: skip
    for check, first, leg, value in (
        ("below", kernel.R_BELOW, kernel.R_BELOW_LEG, kernel.R_BELOW_VALUE),
        ("above", kernel.R_ABOVE, kernel.R_ABOVE_LEG, kernel.R_ABOVE_VALUE),
    ):
        if report[first] >= 0.0:
            i, leg, value = int(report[first]), int(report[leg]), float(report[value])
            errors[check] = UnreachablePoseError(
                slider_message(model, position, i, leg, value, time),
                **slider_data(model, i, leg, value, time),
            )
    for check, first, value, message in (
        ("actuation", kernel.R_ACTUATION, kernel.R_ACTUATION_ERROR_VALUE, actuation_message),
        ("constraint", kernel.R_CONSTRAINT, kernel.R_CONSTRAINT_ERROR_VALUE, constraint_message),
    ):
        if report[first] >= 0.0:
            i, number = int(report[first]), float(report[value])
            errors[check] = SingularPoseError(
                f"{message(position, i, number, time)}, limit {limits.error:.3g})",
                parameter="position", value=number, limit=float(limits.error),
                **at_sample(i, time),
            )  # fmt: skip
    if method == "recursive" and report[kernel.R_VIRTUAL] >= 0.0:
        i = int(report[kernel.R_VIRTUAL])
        errors["virtual"] = SingularPoseError(
            virtual_message(i, time), parameter="position", **at_sample(i, time)
        )
    return errors


def _settle_checks(report, model, method, limits, position, velocity, acceleration, time,
                   reactions, stacklevel):  # fmt: skip
    """:func:`settle_report` of every check but the joint limits."""
    args = (model, method, limits, position, velocity, acceleration, time, reactions)
    checks_ran("gimbal", "actuation", "constraint")  # the order the kernel checks in

    def warn(check: str, text: str, count: float) -> None:
        warn_near_singular(check, text, limits.warning, int(count), stacklevel + 1)

    if report[kernel.R_NONFINITE] >= 0.0:
        for name, array in (
            ("position", position),
            ("velocity", velocity),
            ("acceleration", acceleration),
        ):
            as_samples(array, name)  # raises
        return _reference(*args)  # (never reached: as_samples refuses what the kernel flags)
    errors = pose_errors(report, model, method, limits, position, time)

    def refuse(*checks: str) -> None:
        for check in checks:
            if check in errors:
                raise errors[check]

    # In the order of inverse_kinematics: gimbal, sliders, actuation, constraint; each
    # warning after the errors of its own check and before the later checks' errors.
    refuse("gimbal")
    if report[kernel.R_GIMBAL_WARNING] >= 0.0:
        i, leg = int(report[kernel.R_GIMBAL_WARNING]), int(report[kernel.R_GIMBAL_LEG])
        text = gimbal_message(position, i, leg, float(report[kernel.R_GIMBAL_VALUE]), time)
        warn("gimbal", text, report[kernel.R_GIMBAL_COUNT])
    refuse("below", "above", "actuation")
    if report[kernel.R_ACTUATION_WARNING] >= 0.0:
        i = int(report[kernel.R_ACTUATION_WARNING])
        text = actuation_message(position, i, float(report[kernel.R_ACTUATION_VALUE]), time)
        warn("actuation", text, report[kernel.R_ACTUATION_COUNT])
    refuse("constraint")
    if report[kernel.R_CONSTRAINT_WARNING] >= 0.0:
        i = int(report[kernel.R_CONSTRAINT_WARNING])
        text = constraint_message(position, i, float(report[kernel.R_CONSTRAINT_VALUE]), time)
        warn("constraint", text, report[kernel.R_CONSTRAINT_COUNT])
    refuse("virtual")
    if report[kernel.R_FALLBACK] >= 0.0:
        return _reference(*args)
    return None
