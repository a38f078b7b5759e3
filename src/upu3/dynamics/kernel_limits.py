"""The compiled kernel's check of the joint limits (``Model.joint_limits``, packed at
:data:`.kernel_algebra.C_JOINT_LIMITS`): per sample, as
:func:`upu3.kinematics.limits.first_violation` finds them over a batch.

The report entries ``R_LIMIT`` to ``R_LIMIT_COUNT`` are laid out in :mod:`.kernel_report`;
:func:`upu3.dynamics.solver.settle_report` words them
(:func:`upu3.kinematics.limits.settle_limits`).
"""

from __future__ import annotations

from .kernel_algebra import C_ANGLES_LIMITED, C_JOINT_LIMITS, _joint_angles
from .kernel_report import R_LIMIT, R_LIMIT_COUNT, R_LIMIT_JOINT, R_LIMIT_LEG, R_LIMIT_VALUE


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
