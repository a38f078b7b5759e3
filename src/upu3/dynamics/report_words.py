"""The compiled path's errors and warnings, worded from the kernel's status report
(:mod:`upu3.dynamics.kernel.checks`) with the reference's own message functions
(:func:`~upu3.kinematics.inverse.gimbal_message`,
:func:`~upu3.kinematics.inverse.actuation_message`,
:func:`~upu3.kinematics.inverse.constraint_message`,
:func:`~upu3.kinematics.limits.settle_limits`).

A refused pose is still worded by the NumPy reference run on the samples up to it (the
report holds the failing sample, not the numbers its message names).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..arrays import as_samples
from ..conditioning import WarningTally, checks_ran, warn_near_singular
from ..errors import NearSingularWarning
from ..kinematics.inverse import actuation_message, constraint_message, gimbal_message
from ..kinematics.limits import settle_limits
from . import kernel
from .reference import lagrange_reference, recursive_reference

REFERENCES = {"recursive": recursive_reference, "lagrange": lagrange_reference}


def _reference(model, method, limits, position, velocity, acceleration, time, reactions, stop):
    """The reference on samples ``0..stop`` (all when None), its warnings silenced (the
    kernel's were issued): given to a tally of their own, never emitted."""
    sub = slice(None) if stop is None else slice(0, stop + 1)
    with warnings.catch_warnings(), WarningTally().collecting():
        warnings.simplefilter("ignore", NearSingularWarning)
        with np.errstate(over="ignore", invalid="ignore"):
            return REFERENCES[method](
                model,
                as_samples(position[sub], "position"),
                as_samples(velocity[sub], "velocity"),
                as_samples(acceleration[sub], "acceleration"),
                None if time is None else time[sub],
                reactions,
                limits,
            )


def settle_report(report, model, method, limits, position, velocity, acceleration, time, reactions,
            stacklevel, allow_limits=False):  # fmt: skip
    """Raise the reference's error, or warn, for what the kernel reported; then the joint
    limits (:func:`~upu3.kinematics.limits.settle_limits`, in the words of the NumPy check).

    Returns None when the kernel's results stand (after any warnings), else the
    reference's result for the whole batch (a pose the kernel leaves to the reference,
    or a rounding disagreement about a pose at a limit: the reference holds).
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


def _settle_checks(report, model, method, limits, position, velocity, acceleration, time,
                   reactions, stacklevel):  # fmt: skip
    """:func:`settle_report` of every check but the joint limits."""
    args = (model, method, limits, position, velocity, acceleration, time, reactions)

    def fail(index: float):
        _reference(*args, int(index))  # raises the reference's error for that sample
        return _reference(*args, None)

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
        return _reference(*args, None)
    # In the order of inverse_kinematics: gimbal, sliders, actuation, constraint.
    if report[kernel.R_GIMBAL] >= 0.0:
        return fail(report[kernel.R_GIMBAL])
    if report[kernel.R_GIMBAL_WARNING] >= 0.0:
        i, leg = int(report[kernel.R_GIMBAL_WARNING]), int(report[kernel.R_GIMBAL_LEG])
        text = gimbal_message(position, i, leg, float(report[kernel.R_GIMBAL_VALUE]), time)
        warn("gimbal", text, report[kernel.R_GIMBAL_COUNT])
    for code in (kernel.R_BELOW, kernel.R_ABOVE, kernel.R_ACTUATION):
        if report[code] >= 0.0:
            return fail(report[code])
    if report[kernel.R_ACTUATION_WARNING] >= 0.0:
        i = int(report[kernel.R_ACTUATION_WARNING])
        text = actuation_message(position, i, float(report[kernel.R_ACTUATION_VALUE]), time)
        warn("actuation", text, report[kernel.R_ACTUATION_COUNT])
    if report[kernel.R_CONSTRAINT] >= 0.0:
        return fail(report[kernel.R_CONSTRAINT])
    if report[kernel.R_CONSTRAINT_WARNING] >= 0.0:
        i = int(report[kernel.R_CONSTRAINT_WARNING])
        text = constraint_message(position, i, float(report[kernel.R_CONSTRAINT_VALUE]), time)
        warn("constraint", text, report[kernel.R_CONSTRAINT_COUNT])
    if method == "recursive" and report[kernel.R_VIRTUAL] >= 0.0:
        return fail(report[kernel.R_VIRTUAL])
    if report[kernel.R_FALLBACK] >= 0.0:
        return _reference(*args, None)
    return None
