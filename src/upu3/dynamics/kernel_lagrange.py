"""The compiled kernel of Lagrange's equations with multipliers, eqs. (18)-(23).

The reference is :mod:`upu3.dynamics.lagrange`; this module solves the same 12
equations (19) sample by sample from the SymPy expressions of
:mod:`upu3.dynamics._lagrange_generated`, compiled as they are (copies bound here by
:func:`upu3.dynamics.kernel.compiled`; the generated module itself stays NumPy).
"""

from __future__ import annotations

from numpy import cos, sin  # noqa: F401  (the generated expressions, rebound here)

from . import _lagrange_generated as generated
from .kernel_algebra import (
    C_GRAVITY,
    C_PISTON_LENGTH,
    C_PLATFORM_MASS,
    L_BASE_FRAME,
    L_BETA,
    L_CYLINDER_FRAME,
    L_LAGRANGE,
    LEG_STRIDE,
    _actuation_condition,
    _add,
    _constraint_condition,
    _couple,
    _inverse,
    _joint_angles,
    _leg_pose,
    _mat,
    _mm,
    _mtv,
    _mv,
    _rot_z_times,
    _scale,
    _sub,
)

# The generated functions, bound here (numba compiles copies of them in this namespace).
leg_end_jacobian = generated.leg_end_jacobian
leg_end_quadratic = generated.leg_end_quadratic
leg_equations = generated.leg_equations
platform_equations = generated.platform_equations
GENERATED = ("leg_end_jacobian", "leg_end_quadratic", "leg_equations", "platform_equations")


def _lagrange_leg(model, leg, position, velocity, acceleration):
    """Joints and the multiplier system's blocks of one leg (eqs. 18-23)."""
    k = leg * LEG_STRIDE
    unit, gimbal, q2, c10, s10, c21, s21, angles = _leg_pose(model, leg, position)
    q0, q1 = _joint_angles(model, leg, angles)  # the generated expressions need them
    beta, l3 = model[k + L_BETA], model[C_PISTON_LENGTH]
    b = _mat(model, k + L_BASE_FRAME)
    # The rotation chain (eq. 2), for the constraint couple z1 x z2 only.
    p10 = _rot_z_times(c10, s10, b)
    couple = _couple(p10, _mm(_rot_z_times(c21, s21, _mat(model, k + L_CYLINDER_FRAME)), p10))
    jac = leg_end_jacobian(q0, q1, q2, beta, l3)
    # c_sk of the leg (eq. 21): B^T J, velocity of A4 in frame 0 per joint rate.
    block = _mm((b[0], b[3], b[6], b[1], b[4], b[7], b[2], b[5], b[8]), jac)
    block_inverse, _, _ = _inverse(block)
    dq0, dq1, dq2 = _mv(block_inverse, velocity)
    quadratic = _mtv(b, leg_end_quadratic(q0, q1, q2, dq0, dq1, dq2, beta, l3))
    ddq0, ddq1, ddq2 = _mv(block_inverse, _sub(acceleration, quadratic))
    c = k + L_LAGRANGE  # Model.lagrange_constants[leg], in the order of LEG_CONSTANTS
    lhs = leg_equations(
        q0, q1, q2, dq0, dq1, dq2, ddq0, ddq1, ddq2,
        model[c], model[c + 1], model[c + 2], model[c + 3], model[c + 4], model[c + 5],
        model[c + 6], model[c + 7], model[c + 8], model[c + 9], model[c + 10], model[c + 11],
        model[c + 12], model[c + 13], model[c + 14], model[c + 15],
    )  # fmt: skip
    # Leg rows of eq. (19): block^T lambda_leg + f_leg u3 = lhs, so
    # lambda_leg = block^-T lhs - f_leg block^-T u3.
    return (
        (q0, q1, q2, dq0, dq1, dq2, ddq0, ddq1, ddq2),
        gimbal,
        unit,
        _mtv(block_inverse, lhs),
        (block_inverse[6], block_inverse[7], block_inverse[8]),
        couple,
    )


def lagrange_sample(model, px, py, pz, vx, vy, vz, ax, ay, az):
    """One sample of Lagrange's equations (19): joints, forces, multipliers and checks.

    The 12 equations are solved by eliminating each leg's three multipliers
    (its 3x3 block), which leaves three equations for the forces from the
    platform's rows: ``sum_i f_i block_i^-T u3 = platform lhs + sum_i
    block_i^-T lhs_i``. Returns ``(joints, forces, multipliers, checks)``:
    ``joints`` per leg ``(q, qdot, qddot)``, the checks as :func:`recursive_sample`
    (the last entry is 0: Lagrange's method has no eq. (8)).
    """
    position, velocity, acceleration = (px, py, pz), (vx, vy, vz), (ax, ay, az)
    ja, ga, ea, ua, na, ca = _lagrange_leg(model, 0, position, velocity, acceleration)
    jb, gb, eb, ub, nb, cb = _lagrange_leg(model, 1, position, velocity, acceleration)
    jc, gc, ec, uc, nc, cc = _lagrange_leg(model, 2, position, velocity, acceleration)
    actuation = _actuation_condition(ea, eb, ec)
    constraint, _, _ = _constraint_condition(ca, cb, cc)
    platform = platform_equations(ax, ay, az, model[C_PLATFORM_MASS], model[C_GRAVITY])
    rhs = _add(_add(platform, ua), _add(ub, uc))
    # Columns of the force matrix: block_i^-T u3.
    force_matrix = (na[0], nb[0], nc[0], na[1], nb[1], nc[1], na[2], nb[2], nc[2])
    force_inverse, _, _ = _inverse(force_matrix)
    fa, fb, fc = _mv(force_inverse, rhs)
    la, lb, lc = _sub(ua, _scale(fa, na)), _sub(ub, _scale(fb, nb)), _sub(uc, _scale(fc, nc))
    multipliers = (la[0], la[1], la[2], lb[0], lb[1], lb[2], lc[0], lc[1], lc[2])
    checks = (ga, gb, gc, ja[2], jb[2], jc[2], actuation, constraint, 0.0)
    return (ja, jb, jc), (fa, fb, fc), multipliers, checks
