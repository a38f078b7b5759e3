"""The compiled kernel's checks: its status report (what the checks of a batch found, in
:data:`REPORT_SIZE` numbers, the ``R_*`` indices) and the per-sample checks that fill it,
the joint limits (``Model.joint_limits``, packed at :data:`.algebra.C_JOINT_LIMITS`)
included, as :func:`upu3.kinematics.limits.first_violation` finds them over a batch.

For each check, the first sample that fails it (-1: none) with what the reference's
message names (the leg, the condition number or the slider position), and for each
condition number the first sample above the warning level, its value (and leg) and the
number of such samples; then the first sample whose force is not finite or beyond the
force limit (:data:`FORCE_LIMIT`). A batch cut in pieces (threads, chunks) has one report
per piece, merged in order (:func:`merge_reports`). :mod:`upu3.dynamics.report_words`
words the errors and warnings from the report alone, as the reference does. The checks
are plain Python on floats, compiled with the batch loops
(:func:`upu3.dynamics.kernel.compiled`).
"""

from __future__ import annotations

import math

import numpy as np

from ...conditioning import SINGULAR_TOLERANCE
from .algebra import (
    C_ANGLES_LIMITED,
    C_CYLINDER_LENGTH,
    C_ERROR_LIMIT,
    C_FORCE_LIMIT,
    C_JOINT_LIMITS,
    C_WARNING_LIMIT,
    _joint_angles,
)

R_NONFINITE = 0  # first sample with a non-finite position, velocity or acceleration
R_GIMBAL = 1  # first sample with a gimbal condition beyond the error limit
R_BELOW = 2  # first sample with a slider below 0
R_ABOVE = 3  # first sample with a slider above l2
R_ACTUATION = 4  # first sample with an actuation condition beyond the error limit
R_CONSTRAINT = 5  # first sample with a constraint condition beyond the error limit
R_VIRTUAL = 6  # recursive: first sample whose eq. (8) matrix J cannot be inverted
# First sample the kernel leaves to the reference: couples of rank < 2 (with reactions),
# or (recursive) J invertible but its condition beyond 1/SINGULAR_TOLERANCE.
R_FALLBACK = 7
R_GIMBAL_WARNING = 8  # first sample above the warning level ...
R_GIMBAL_LEG = 9  # ... its first leg beyond it,
R_GIMBAL_VALUE = 10  # ... the condition number there
R_GIMBAL_COUNT = 11  # samples above the warning level
R_ACTUATION_WARNING = 12
R_ACTUATION_VALUE = 13
R_ACTUATION_COUNT = 14
R_CONSTRAINT_WARNING = 15
R_CONSTRAINT_VALUE = 16
R_CONSTRAINT_COUNT = 17
R_ANY = 18  # 1 when any of the above found something, else 0
# First sample with a force not finite or beyond C_FORCE_LIMIT in magnitude: not in
# R_ANY (the prepared solver does not refuse such forces; inverse_dynamics does).
R_FORCE = 19
# The joint limits (checked below; worded by upu3.kinematics.limits).
R_LIMIT = 20  # first sample beyond a joint limit ...
R_LIMIT_LEG = 21  # ... its first leg beyond one,
R_LIMIT_JOINT = 22  # ... the joint there (0 phi10, 1 phi21, 2 lambda32),
R_LIMIT_VALUE = 23  # ... its value (rad or m)
R_LIMIT_COUNT = 24  # samples beyond a joint limit
# What the message of each refused pose names (read when its first sample is >= 0):
R_GIMBAL_ERROR_LEG = 25  # R_GIMBAL's first leg beyond the error limit,
R_GIMBAL_ERROR_VALUE = 26  # ... its gimbal condition number there
R_BELOW_LEG = 27  # R_BELOW's first leg below 0,
R_BELOW_VALUE = 28  # ... its slider position lambda32, m
R_ABOVE_LEG = 29  # R_ABOVE's first leg above l2,
R_ABOVE_VALUE = 30  # ... its slider position lambda32, m
R_ACTUATION_ERROR_VALUE = 31  # R_ACTUATION's condition number
R_CONSTRAINT_ERROR_VALUE = 32  # R_CONSTRAINT's condition number
REPORT_SIZE = 33
# Each first sample, and what its message names (merged with it: the first piece's).
FIRSTS = (
    (R_NONFINITE, ()),
    (R_GIMBAL, (R_GIMBAL_ERROR_LEG, R_GIMBAL_ERROR_VALUE)),
    (R_BELOW, (R_BELOW_LEG, R_BELOW_VALUE)),
    (R_ABOVE, (R_ABOVE_LEG, R_ABOVE_VALUE)),
    (R_ACTUATION, (R_ACTUATION_ERROR_VALUE,)),
    (R_CONSTRAINT, (R_CONSTRAINT_ERROR_VALUE,)),
    (R_VIRTUAL, ()),
    (R_FALLBACK, ()),
    (R_FORCE, ()),
)
FIRST_INDICES = tuple(first for first, _ in FIRSTS)
WARNINGS = (
    (R_GIMBAL_WARNING, (R_GIMBAL_LEG, R_GIMBAL_VALUE), R_GIMBAL_COUNT),
    (R_ACTUATION_WARNING, (R_ACTUATION_VALUE,), R_ACTUATION_COUNT),
    (R_CONSTRAINT_WARNING, (R_CONSTRAINT_VALUE,), R_CONSTRAINT_COUNT),
    (R_LIMIT, (R_LIMIT_LEG, R_LIMIT_JOINT, R_LIMIT_VALUE), R_LIMIT_COUNT),
)
COUNTS = (R_GIMBAL_COUNT, R_ACTUATION_COUNT, R_CONSTRAINT_COUNT, R_LIMIT_COUNT)


def _empty_report() -> np.ndarray:
    report = np.full(REPORT_SIZE, -1.0)
    report[list(COUNTS)] = 0.0
    report[R_ANY] = 0.0
    report.flags.writeable = False
    return report


_EMPTY_REPORT = _empty_report()


def new_report() -> np.ndarray:
    """A report with nothing found: indices -1, counts 0."""
    return _EMPTY_REPORT.copy()


def merge_reports(reports: list[np.ndarray]) -> np.ndarray:
    """One report for consecutive pieces of a batch (their reports in order): the report
    of one run over the whole batch."""
    merged = new_report()
    for report in reports:
        for first, rest in FIRSTS:
            if merged[first] < 0.0 and report[first] >= 0.0:
                merged[first] = report[first]
                for k in rest:
                    merged[k] = report[k]
        for first, rest, count in WARNINGS:
            if merged[first] < 0.0 and report[first] >= 0.0:
                merged[first] = report[first]
                for k in rest:
                    merged[k] = report[k]
            merged[count] += report[count]
        merged[R_ANY] = max(merged[R_ANY], report[R_ANY])
    return merged


# ---------------------------------------------------------------------------- per-sample checks
def _check_condition(report, n, value, error_code, error_value_code, warning_code, value_code,
                     count_code, model):  # fmt: skip
    error, warning = model[C_ERROR_LIMIT], model[C_WARNING_LIMIT]
    if not (value <= error):  # nan counts as beyond
        if report[error_code] < 0.0:
            report[error_code] = n
            report[error_value_code] = value
    elif not (value <= warning):
        if report[warning_code] < 0.0:
            report[warning_code] = n
            report[value_code] = value
        report[count_code] += 1.0


def _check(model, report, n, checks):
    """Record the checks of sample n in the report, as :func:`upu3.kinematics.inverse_kinematics`
    makes them (see the ``R_*`` indices)."""
    error, warning = model[C_ERROR_LIMIT], model[C_WARNING_LIMIT]
    warned = False
    for leg in range(3):
        value = checks[leg]
        if not (value <= error):  # nan counts as beyond
            if report[R_GIMBAL] < 0.0:
                report[R_GIMBAL] = n
                report[R_GIMBAL_ERROR_LEG] = leg
                report[R_GIMBAL_ERROR_VALUE] = value
        elif not (value <= warning) and not warned:
            warned = True
            if report[R_GIMBAL_WARNING] < 0.0:
                report[R_GIMBAL_WARNING] = n
                report[R_GIMBAL_LEG] = leg
                report[R_GIMBAL_VALUE] = value
    if warned:
        report[R_GIMBAL_COUNT] += 1.0
    for leg in range(3):
        slider = checks[3 + leg]
        if slider < 0.0 and report[R_BELOW] < 0.0:
            report[R_BELOW] = n
            report[R_BELOW_LEG] = leg
            report[R_BELOW_VALUE] = slider
        if slider > model[C_CYLINDER_LENGTH] and report[R_ABOVE] < 0.0:
            report[R_ABOVE] = n
            report[R_ABOVE_LEG] = leg
            report[R_ABOVE_VALUE] = slider
    _check_condition(
        report, n, checks[6], R_ACTUATION, R_ACTUATION_ERROR_VALUE, R_ACTUATION_WARNING,
        R_ACTUATION_VALUE, R_ACTUATION_COUNT, model,
    )  # fmt: skip
    _check_condition(
        report, n, checks[7], R_CONSTRAINT, R_CONSTRAINT_ERROR_VALUE, R_CONSTRAINT_WARNING,
        R_CONSTRAINT_VALUE, R_CONSTRAINT_COUNT, model,
    )  # fmt: skip
    virtual = checks[8]  # recursive: condition of eq. (8)'s matrix J (0 for Lagrange)
    if not (virtual * SINGULAR_TOLERANCE < 1.0):
        if not (virtual < math.inf):  # J cannot be inverted: the reference refuses the pose
            if report[R_VIRTUAL] < 0.0:
                report[R_VIRTUAL] = n
        elif report[R_FALLBACK] < 0.0:  # invertible, ill-conditioned: the reference computes
            report[R_FALLBACK] = n


def _check_force(model, report, n, f):
    """Record sample n in ``R_FORCE`` when one of its forces ``f`` is not finite or beyond
    the force limit in magnitude (the test of :func:`upu3.inverse_dynamics`)."""
    limit = model[C_FORCE_LIMIT]
    if not (abs(f[0]) <= limit and abs(f[1]) <= limit and abs(f[2]) <= limit):
        if report[R_FORCE] < 0.0:
            report[R_FORCE] = n


def _reset(report):
    for k in range(REPORT_SIZE):
        report[k] = -1.0
    report[R_GIMBAL_COUNT] = 0.0
    report[R_ACTUATION_COUNT] = 0.0
    report[R_CONSTRAINT_COUNT] = 0.0
    report[R_LIMIT_COUNT] = 0.0
    report[R_ANY] = 0.0


def _finish(report):
    found = (
        report[R_GIMBAL_COUNT] > 0.0
        or report[R_ACTUATION_COUNT] > 0.0
        or report[R_CONSTRAINT_COUNT] > 0.0
        or report[R_LIMIT_COUNT] > 0.0
    )
    for k in range(R_FALLBACK + 1):
        found = found or report[k] >= 0.0
    report[R_ANY] = 1.0 if found else 0.0


def _finite(x):
    return x - x == 0.0  # false for nan and +-inf


def _flag_nonfinite(report, n, px, py, pz, vx, vy, vz, ax, ay, az):
    if not (
        _finite(px) and _finite(py) and _finite(pz) and _finite(vx) and _finite(vy)
        and _finite(vz) and _finite(ax) and _finite(ay) and _finite(az)
    ):  # fmt: skip
        if report[R_NONFINITE] < 0.0:
            report[R_NONFINITE] = n


# ---------------------------------------------------------------------------- joint limits


def _check_limits(model, report, n, phi10, phi21, sliders):
    """Record sample n's joints beyond the joint limits (``phi10, phi21, sliders``: one
    value per leg), as :func:`upu3.kinematics.limits.check_joint_limits` finds them: the
    first leg, and in it the first joint, beyond its range."""
    found = False
    for leg in range(3):
        for joint in range(3):
            value = phi10[leg] if joint == 0 else (phi21[leg] if joint == 1 else sliders[leg])
            k = C_JOINT_LIMITS + 2 * joint
            if (value < model[k] or value > model[k + 1]) and not found:
                found = True
                if report[R_LIMIT] < 0.0:
                    report[R_LIMIT] = n
                    report[R_LIMIT_LEG] = leg
                    report[R_LIMIT_JOINT] = joint
                    report[R_LIMIT_VALUE] = value
    if found:
        report[R_LIMIT_COUNT] += 1.0


def _recursive_limits(model, report, n, angles, checks):
    """:func:`_check_limits` of the recursive method's sample n: the angles computed only
    when a range limits them."""
    sliders = (checks[3], checks[4], checks[5])
    if model[C_ANGLES_LIMITED] > 0.0:
        a = _joint_angles(model, 0, angles[0])
        b = _joint_angles(model, 1, angles[1])
        c = _joint_angles(model, 2, angles[2])
        _check_limits(model, report, n, (a[0], b[0], c[0]), (a[1], b[1], c[1]), sliders)
    else:
        _check_limits(model, report, n, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), sliders)


def _lagrange_limits(model, report, n, legs):
    """:func:`_check_limits` of Lagrange's sample n (``legs``: its joint coordinates)."""
    _check_limits(
        model, report, n, (legs[0][0], legs[1][0], legs[2][0]),
        (legs[0][1], legs[1][1], legs[2][1]), (legs[0][2], legs[1][2], legs[2][2]),
    )  # fmt: skip
