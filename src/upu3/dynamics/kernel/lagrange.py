"""The compiled kernel of Lagrange's equations with multipliers, eqs. (18)-(23), with the
joint reactions and the holding moment.

The reference is :mod:`upu3.dynamics.lagrange`; this module solves the same 12
equations (19) sample by sample from the SymPy expressions of
:mod:`upu3.dynamics._lagrange_generated`, compiled as they are (copies bound here by
:func:`upu3.dynamics.kernel.compiled`; the generated module itself stays NumPy), and
computes the reactions as :func:`upu3.dynamics.lagrange._reactions` does: from the
multipliers and the generated momentum rates of each body.
"""

from __future__ import annotations

from numpy import cos, sin  # noqa: F401  (the generated expressions, rebound here)

from .. import _lagrange_generated as generated
from .algebra import (
    C_CYLINDER_COM,
    C_CYLINDER_INERTIA,
    C_CYLINDER_MASS,
    C_GRAVITY,
    C_PISTON_COM,
    C_PISTON_INERTIA,
    C_PISTON_LENGTH,
    C_PISTON_MASS,
    C_PLATFORM_MASS,
    L_BASE_FRAME,
    L_BETA,
    L_CYLINDER_FRAME,
    L_LAGRANGE,
    L_PLATFORM_OFFSET,
    LEG_STRIDE,
    _actuation_condition,
    _add,
    _constraint_condition,
    _couple,
    _cross,
    _dot,
    _inverse,
    _joint_angles,
    _least_norm_couples,
    _leg_pose,
    _mat,
    _mm,
    _mtv,
    _mv,
    _rot_z_times,
    _scale,
    _sub,
    _vec,
)

# The generated functions, bound here (numba compiles copies of them in this namespace).
leg_end_jacobian = generated.leg_end_jacobian
leg_end_quadratic = generated.leg_end_quadratic
leg_equations = generated.leg_equations
leg_momentum_rates = generated.leg_momentum_rates
platform_equations = generated.platform_equations
GENERATED = (
    "leg_end_jacobian", "leg_end_quadratic", "leg_equations", "leg_momentum_rates",
    "platform_equations",
)  # fmt: skip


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
        _sub(_add(position, _vec(model, k + L_PLATFORM_OFFSET)), _vec(model, k)),  # A1A4
    )


def lagrange_sample(model, px, py, pz, vx, vy, vz, ax, ay, az):
    """One sample of Lagrange's equations (19): joints, forces, multipliers and checks.

    The 12 equations are solved by eliminating each leg's three multipliers
    (its 3x3 block), which leaves three equations for the forces from the
    platform's rows: ``sum_i f_i block_i^-T u3 = platform lhs + sum_i
    block_i^-T lhs_i``. Returns ``(joints, forces, multipliers, checks, statics)``:
    ``joints`` per leg ``(q, qdot, qddot)``, the checks as :func:`recursive_sample`
    (the last entry is 0: Lagrange's method has no eq. (8)), ``statics`` what
    :func:`lagrange_reactions` needs.
    """
    position, velocity, acceleration = (px, py, pz), (vx, vy, vz), (ax, ay, az)
    ja, ga, ea, ua, na, ca, va = _lagrange_leg(model, 0, position, velocity, acceleration)
    jb, gb, eb, ub, nb, cb, vb = _lagrange_leg(model, 1, position, velocity, acceleration)
    jc, gc, ec, uc, nc, cc, vc = _lagrange_leg(model, 2, position, velocity, acceleration)
    actuation = _actuation_condition(ea, eb, ec)
    constraint, free, axis = _constraint_condition(ca, cb, cc)
    platform = platform_equations(ax, ay, az, model[C_PLATFORM_MASS], model[C_GRAVITY])
    rhs = _add(_add(platform, ua), _add(ub, uc))
    # Columns of the force matrix: block_i^-T u3.
    force_matrix = (na[0], nb[0], nc[0], na[1], nb[1], nc[1], na[2], nb[2], nc[2])
    force_inverse, _, _ = _inverse(force_matrix)
    fa, fb, fc = _mv(force_inverse, rhs)
    la, lb, lc = _sub(ua, _scale(fa, na)), _sub(ub, _scale(fb, nb)), _sub(uc, _scale(fc, nc))
    multipliers = (la[0], la[1], la[2], lb[0], lb[1], lb[2], lc[0], lc[1], lc[2])
    checks = (ga, gb, gc, ja[2], jb[2], jc[2], actuation, constraint, 0.0)
    statics = ((ea, eb, ec), (va, vb, vc), (ca, cb, cc), free, axis)
    return (ja, jb, jc), (fa, fb, fc), multipliers, checks, statics


def _lagrange_leg_reactions(model, leg, joints, unit, leg_vector, platform_force, moment):
    """Base and slider reactions of one leg, frame 0, from its bodies' momentum rates and
    the platform's force and moment on it (the balances of
    :func:`upu3.dynamics.lagrange._reactions`)."""
    k = leg * LEG_STRIDE
    q0, q1, q2, dq0, dq1, dq2, ddq0, ddq1, ddq2 = joints
    j2x, j2y, j2z = _vec(model, C_CYLINDER_INERTIA)
    j3x, j3y, j3z = _vec(model, C_PISTON_INERTIA)
    m2, m3, g = model[C_CYLINDER_MASS], model[C_PISTON_MASS], model[C_GRAVITY]
    c2, c3 = model[C_CYLINDER_COM], model[C_PISTON_COM]
    # Rates of momentum and of angular momentum about A1 (eq. 22's bodies), base-joint
    # frame B: cylinder p2, H2, piston p3, H3; B^T takes them to frame 0.
    r = leg_momentum_rates(
        q0, q1, q2, dq0, dq1, dq2, ddq0, ddq1, ddq2, model[k + L_BETA],
        m2, m3, c2, c3, j2x, j2y, j2z, j3x, j3y, j3z,
    )  # fmt: skip
    b = _mat(model, k + L_BASE_FRAME)
    momentum2, angular2 = _mtv(b, (r[0], r[1], r[2])), _mtv(b, (r[3], r[4], r[5]))
    momentum3, angular3 = _mtv(b, (r[6], r[7], r[8])), _mtv(b, (r[9], r[10], r[11]))
    weight2, weight3 = (0.0, 0.0, m2 * g), (0.0, 0.0, m3 * g)  # g (0, 0, 1): z0 down
    # Piston: F32 + F4 + W3 = dp3/dt; about A1: M32 + A1A3 x F32 + M4 + A1A4 x F4 + M_W3
    # = dH3/dt.
    slider_force = _sub(_sub(momentum3, weight3), platform_force)
    slider_arm = _scale(q2, unit)  # A1A3
    slider_moment = _sub(
        _sub(
            _sub(_sub(angular3, _cross(_scale(q2 + c3, unit), weight3)), moment),
            _cross(leg_vector, platform_force),
        ),
        _cross(slider_arm, slider_force),
    )
    # Cylinder: F1 - F32 + W2 = dp2/dt; about A1: M1 - M32 - A1A3 x F32 + M_W2 = dH2/dt.
    base_force = _add(_sub(momentum2, weight2), slider_force)
    base_moment = _add(
        _add(_sub(angular2, _cross(_scale(c2, unit), weight2)), slider_moment),
        _cross(slider_arm, slider_force),
    )
    return base_force, base_moment, slider_force, slider_moment


def lagrange_reactions(model, joints, multipliers, statics):
    """The joint reactions and the holding moment of one sample, frame 0, as
    :func:`upu3.dynamics.lagrange._reactions`: the multipliers are the platform's forces
    on the legs at A4; the holding moment is the lever moment of those forces about the
    free rotation (if any); the couples carry the rest (least-norm split).

    Returns what :func:`upu3.dynamics.kernel.recursive.recursive_reactions` returns.
    """
    units, leg_vectors, couples, free, axis = statics
    lam = multipliers
    fa, fb, fc = (lam[0], lam[1], lam[2]), (lam[3], lam[4], lam[5]), (lam[6], lam[7], lam[8])
    # Platform about G: -sum(M4 + rho x F4) + M_hold = 0. The couples carry what lies in
    # their span; the rest, about the free rotation axis, must come from outside.
    lever_moment = _add(
        _add(
            _cross(_vec(model, L_PLATFORM_OFFSET), fa),
            _cross(_vec(model, LEG_STRIDE + L_PLATFORM_OFFSET), fb),
        ),
        _cross(_vec(model, 2 * LEG_STRIDE + L_PLATFORM_OFFSET), fc),
    )
    holding = (0.0, 0.0, 0.0)
    if free:
        holding = _scale(_dot(axis, lever_moment), axis)
    magnitude = _least_norm_couples(couples, free, axis, _sub(holding, lever_moment))
    ma, mb, mc = (
        _scale(magnitude[0], couples[0]),
        _scale(magnitude[1], couples[1]),
        _scale(magnitude[2], couples[2]),
    )
    ra = _lagrange_leg_reactions(model, 0, joints[0], units[0], leg_vectors[0], fa, ma)
    rb = _lagrange_leg_reactions(model, 1, joints[1], units[1], leg_vectors[1], fb, mb)
    rc = _lagrange_leg_reactions(model, 2, joints[2], units[2], leg_vectors[2], fc, mc)
    legs = (
        (ra[0], ra[1], ra[2], ra[3], fa, ma),
        (rb[0], rb[1], rb[2], rb[3], fb, mb),
        (rc[0], rc[1], rc[2], rc[3], fc, mc),
    )
    return legs, magnitude, holding
