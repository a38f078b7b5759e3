"""The compiled kernel of the recursive matrix method, eqs. (12)-(17), with the joint
reactions and the holding moment.

The reference is :mod:`upu3.dynamics.recursive` (with :mod:`upu3.kinematics` and
:func:`upu3.dynamics.holding.platform_couples`); this module computes the same numbers
sample by sample, its vector algebra written out with the zeros of ``u1, u3, r32 =
lambda32 u1, r43 = l3 u3`` and of the centres of mass on the leg axis taken out.
"""

from __future__ import annotations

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
    L_CYLINDER_FRAME,
    L_PLATFORM_OFFSET,
    LEG_STRIDE,
    _actuation_condition,
    _add,
    _condition,
    _constraint_condition,
    _couple,
    _cross,
    _dot,
    _inverse,
    _least_norm_couples,
    _leg_pose,
    _mat,
    _mm,
    _mtv,
    _mv,
    _p32t,
    _rot_z_times,
    _scale,
    _sub,
    _vec,
)


def _mtv_xy(m, a, b):
    """``m^T (a, b, 0)``, m row-major."""
    return (m[0] * a + m[3] * b, m[1] * a + m[4] * b, m[2] * a + m[5] * b)


def _recursive_leg(model, leg, position, velocity, acceleration):
    """Joints, connectivity and the projected wrench of one leg (eqs. 1-16).

    The vector algebra of :mod:`upu3.kinematics` and :mod:`upu3.recursive` is
    written out with the zeros of ``u1, u3, r32 = lambda32 u1, r43 = l3 u3`` and
    of the centres of mass on the leg axis taken out.
    """
    k = leg * LEG_STRIDE
    unit, gimbal, slider, c10, s10, c21, s21, angles = _leg_pose(model, leg, position)
    p10 = _rot_z_times(c10, s10, _mat(model, k + L_BASE_FRAME))  # eq. (2)
    p21 = _rot_z_times(c21, s21, _mat(model, k + L_CYLINDER_FRAME))
    p20 = _mm(p21, p10)
    reach = slider + model[C_PISTON_LENGTH]  # r32 + p32^T r43 = reach u1 (frame 2)
    # [Q_i] of eq. (6), columns: p10^T u3~ p21^T (reach u1), p20^T u3~ (reach u1) = reach y2,
    # p20^T u1 = x2 (rows of p20).
    column1 = _mtv_xy(p10, -reach * p21[1], reach * p21[0])
    q_matrix = (
        column1[0], reach * p20[3], p20[0],
        column1[1], reach * p20[4], p20[1],
        column1[2], reach * p20[5], p20[2],
    )  # fmt: skip
    q_inverse, _, _ = _inverse(q_matrix)
    omega10, omega21, v32 = _mv(q_inverse, velocity)  # eq. (7)
    # [dQ_i/dt] V_i of eq. (11) (u3 u3^T read as u3~ u3~): the terms in omega10 are
    # p10^T u3~ of something in frame 1, the others rows of p20.
    a1 = -omega10 * (omega10 * reach * p21[0] + 2.0 * (omega21 * reach * p21[4] + v32 * p21[1]))
    b1 = omega10 * (2.0 * (omega21 * reach * p21[3] + v32 * p21[0]) - omega10 * reach * p21[1])
    in1 = _mtv_xy(p10, a1, b1)
    x_rate, y_rate = -omega21 * omega21 * reach, 2.0 * omega21 * v32
    quadratic = (
        in1[0] + x_rate * p20[0] + y_rate * p20[3],
        in1[1] + x_rate * p20[1] + y_rate * p20[4],
        in1[2] + x_rate * p20[2] + y_rate * p20[5],
    )
    eps10, eps21, gamma32 = _mv(q_inverse, _sub(acceleration, quadratic))  # eqs. (9)-(11)

    # Bodies' motion (eq. 23), the cylinder in frame 2: w20 = p21 w10 + omega21 u3 and
    # e20 = p21 e10 + eps21 u3 + omega21 w20~ u3.
    wx = omega10 * p21[2]
    wy = omega10 * p21[5]
    wz = omega10 * p21[8] + omega21
    ex = eps10 * p21[2] + omega21 * wy
    ey = eps10 * p21[5] - omega21 * wx
    ez = eps10 * p21[8] + eps21
    # Acceleration of A3, frame 3: p32 (w20~ w20~ r32 + e20~ r32) + 2 v32 w30~ u3 + gamma32 u3.
    g30x = slider * (ey - wx * wz) + 2.0 * v32 * wy
    g30y = slider * (wx * wy + ez) + 2.0 * v32 * wz
    g30z = gamma32 - slider * (wy * wy + wz * wz)
    # The piston in frame 3: w30 = p32 w20, e30 = p32 e20.
    w3x, w3y, w3z = -wz, wy, wx
    e3x, e3y, e3z = -ez, ey, ex

    m2, m3, g = model[C_CYLINDER_MASS], model[C_PISTON_MASS], model[C_GRAVITY]
    j2x, j2y, j2z = _vec(model, C_CYLINDER_INERTIA)
    j3x, j3y, j3z = _vec(model, C_PISTON_INERTIA)
    c2, c3 = model[C_CYLINDER_COM], model[C_PISTON_COM]
    # Eqs. (12), (13), (15): the wrench of inertia and weight, with the opposite sign,
    # F_k0 = m_k (gamma_Ck - g a_k0 u3), M_k0 = J_k e_k0 + w_k0~ J_k w_k0 + m_k r_Ck~ (...),
    # about A_k in frame k; the cross is massless. p20 u3 is the column z of p20.
    m2gc2 = m2 * g * c2
    moment20x = j2x * ex + (j2z - j2y) * wy * wz
    moment20y = j2y * ey + (j2x - j2z) * wz * wx + m2gc2 * p20[8]
    moment20z = j2z * ez + (j2y - j2x) * wx * wy - m2gc2 * p20[5]
    down3x, down3y, down3z = -p20[8], p20[5], p20[2]  # p30 u3 = p32 p20 u3
    force3x = m3 * (g30x + c3 * (w3x * w3z + e3y) - g * down3x)
    force3y = m3 * (g30y + c3 * (w3y * w3z - e3x) - g * down3y)
    force3z = m3 * (g30z - c3 * (w3x * w3x + w3y * w3y) - g * down3z)
    m3c3 = m3 * c3
    moment3x = j3x * e3x + (j3z - j3y) * w3y * w3z + m3c3 * (g * down3y - g30y)
    moment3y = j3y * e3y + (j3x - j3z) * w3z * w3x + m3c3 * (g30x - g * down3x)
    moment3z = j3z * e3z + (j3y - j3x) * w3x * w3y
    # Eq. (16), r21 = 0: M2 = M20 + p32^T M3 + r32~ p32^T F3 (F2 enters only the reactions).
    moment2x = moment20x + moment3z
    moment2y = moment20y + moment3y + slider * force3x
    moment2z = moment20z - moment3x + slider * force3y
    moment1z = p21[2] * moment2x + p21[5] * moment2y + p21[8] * moment2z  # u3^T p21^T M2
    projection = (moment1z, moment2z, force3z)
    # F2 = F20 + p32^T F3 (eq. 16), for the reactions: F20 = m2 (w20~ w20~ + e20~) r_C2
    # - m2 g p20 u3 with r_C2 = c2 u1.
    m2c2 = m2 * c2
    force2 = (
        -m2c2 * (wy * wy + wz * wz) - m2 * g * p20[2] + force3z,
        m2c2 * (wx * wy + ez) - m2 * g * p20[5] + force3y,
        m2c2 * (wx * wz - ey) - m2 * g * p20[8] - force3x,
    )
    chain = (
        p10, p20, q_inverse, projection, force2, (moment2x, moment2y, moment2z),
        (force3x, force3y, force3z), (moment3x, moment3y, moment3z), reach,
    )  # fmt: skip
    return (
        (slider, omega10, omega21, v32, eps10, eps21, gamma32),
        angles,
        gimbal,
        unit,
        (q_inverse[6], q_inverse[7], q_inverse[8]),  # row of J: slider rate per velocity of G
        _mtv(q_inverse, projection),  # [Q_i]^-T (u3^T M1, u3^T M2, u3^T F3)
        chain,
    )


def recursive_sample(model, px, py, pz, vx, vy, vz, ax, ay, az):
    """One sample of the recursive method: per-leg joints, checks and the forces (eq. 17).

    Returns ``(joints, angles, forces, checks)``: ``joints`` holds per leg
    ``(lambda32, omega10, omega21, v32, eps10, eps21, gamma32)``, ``angles`` per leg
    the arguments of :func:`_joint_angles`, ``forces`` the three actuator forces,
    ``checks`` the three gimbal conditions, the three slider positions, the
    actuation and constraint conditions and the condition of eq. (8), ``statics``
    what :func:`recursive_reactions` needs.
    """
    position, velocity, acceleration = (px, py, pz), (vx, vy, vz), (ax, ay, az)
    ja, ta, ga, ea, ra, wa, ca = _recursive_leg(model, 0, position, velocity, acceleration)
    jb, tb, gb, eb, rb, wb, cb = _recursive_leg(model, 1, position, velocity, acceleration)
    jc, tc, gc, ec, rc, wc, cc = _recursive_leg(model, 2, position, velocity, acceleration)
    actuation = _actuation_condition(ea, eb, ec)
    couples = (_couple(ca[0], ca[1]), _couple(cb[0], cb[1]), _couple(cc[0], cc[1]))
    constraint, free, axis = _constraint_condition(couples[0], couples[1], couples[2])
    # Eq. (17): f = J^-T (mp (gamma_G - g) + sum_i [Q_i]^-T projection_i): the virtual
    # velocities of eq. (8) are the columns of J^-1 and [Q_i]^-1 J^-1.
    virtual, j_inverse = _condition((ra[0], ra[1], ra[2], rb[0], rb[1], rb[2], rc[0], rc[1], rc[2]))
    mp = model[C_PLATFORM_MASS]
    platform_wrench = (mp * ax, mp * ay, mp * (az - model[C_GRAVITY]))  # mp (gamma_G - g)
    wrench = _add(_add(platform_wrench, wa), _add(wb, wc))
    forces = _mtv(j_inverse, wrench)
    checks = (ga, gb, gc, ja[0], jb[0], jc[0], actuation, constraint, virtual)
    statics = (
        (ca, cb, cc), (ea, eb, ec), (ra, rb, rc), couples, j_inverse, platform_wrench, free, axis
    )  # fmt: skip
    return (ja, jb, jc), (ta, tb, tc), forces, checks, statics


def _platform_force(chain, force):
    """Force of the platform on the leg at A4: the leg's joint equations ``u3^T M1,
    u3^T M2, u3^T F3 = f32 on the slider + Q^T F4`` solved, ``Q^-T (projection - f u3)``."""
    q_inverse, projection = chain[2], chain[3]
    return _mtv(q_inverse, (projection[0], projection[1], projection[2] - force))


def _turn_work(model, leg, chain, row, axis, platform_velocity):
    """Virtual work of leg ``leg``'s bodies when G moves at ``platform_velocity`` and the
    platform turns at unit rate about ``axis``."""
    turn = _cross(axis, _vec(model, leg * LEG_STRIDE + L_PLATFORM_OFFSET))
    rates = _mv(chain[2], _add(platform_velocity, turn))
    return _dot(rates, chain[3])


def _slide(model, leg, row, axis):
    """``e_i . (axis x rho_i)``: slider rate of leg ``leg`` under the unit turn alone."""
    return _dot(row, _cross(axis, _vec(model, leg * LEG_STRIDE + L_PLATFORM_OFFSET)))


def _lever(model, leg, platform_force):
    return _cross(_vec(model, leg * LEG_STRIDE + L_PLATFORM_OFFSET), platform_force)


def _leg_reactions(model, chain, unit, platform_force, magnitude, couple):
    """Base and slider reactions of one leg from its chain's balance (eq. 16), frame 0."""
    _, p20, _, _, force2, moment2, force3, moment3, reach = chain
    platform_moment = _scale(magnitude, couple)
    # Cylinder + piston about A1; piston about A3. p30^T = p20^T p32^T.
    base_force = _sub(_mtv(p20, force2), platform_force)
    base_moment = _sub(
        _sub(_mtv(p20, moment2), platform_moment), _cross(_scale(reach, unit), platform_force)
    )
    slider_force = _sub(_mtv(p20, _p32t(force3)), platform_force)
    slider_moment = _sub(
        _sub(_mtv(p20, _p32t(moment3)), platform_moment),
        _cross(_scale(model[C_PISTON_LENGTH], unit), platform_force),
    )
    return base_force, base_moment, slider_force, slider_moment, platform_moment


def recursive_reactions(model, forces, statics):
    """The joint reactions and the holding moment of one sample, frame 0.

    As :func:`upu3.dynamics.recursive._reactions`: the force of the platform on each
    leg at A4 from the leg's joint equations, the holding moment by virtual work about
    the free rotation (if any, :func:`upu3.dynamics.recursive._holding_moment`), the
    least-norm split of the platform's moment among the couples, and the base and
    slider reactions from each chain's balance (eq. 16).

    Returns per leg ``(base_force, base_moment, slider_force, slider_moment,
    platform_force, platform_moment)`` (a 3-tuple of such), the couples' magnitudes
    (3-tuple) and the holding moment (3-vector).
    """
    chains, units, rows, couples, j_inverse, platform_wrench, free, axis = statics
    fa = _platform_force(chains[0], forces[0])
    fb = _platform_force(chains[1], forces[1])
    fc = _platform_force(chains[2], forces[2])
    lever_moment = _add(_add(_lever(model, 0, fa), _lever(model, 1, fb)), _lever(model, 2, fc))
    holding = (0.0, 0.0, 0.0)
    if free:
        # Turn the platform at unit rate about the free axis with every slider still:
        # e_i . (v_G + axis x rho_i) = 0 (eq. 5, third rows), then virtual work as eq. (17).
        slides = (
            _slide(model, 0, rows[0], axis),
            _slide(model, 1, rows[1], axis),
            _slide(model, 2, rows[2], axis),
        )
        platform_velocity = _scale(-1.0, _mv(j_inverse, slides))
        moment = (
            _turn_work(model, 0, chains[0], rows[0], axis, platform_velocity)
            + _turn_work(model, 1, chains[1], rows[1], axis, platform_velocity)
            + _turn_work(model, 2, chains[2], rows[2], axis, platform_velocity)
            + _dot(platform_velocity, platform_wrench)
        )
        holding = _scale(moment, axis)
    # Platform about G: -sum(M4 + rho x F4) + M_hold = 0; the couples carry the rest.
    magnitude = _least_norm_couples(couples, free, axis, _sub(holding, lever_moment))
    ra = _leg_reactions(model, chains[0], units[0], fa, magnitude[0], couples[0])
    rb = _leg_reactions(model, chains[1], units[1], fb, magnitude[1], couples[1])
    rc = _leg_reactions(model, chains[2], units[2], fc, magnitude[2], couples[2])
    legs = (
        (ra[0], ra[1], ra[2], ra[3], fa, ra[4]),
        (rb[0], rb[1], rb[2], rb[3], fb, rb[4]),
        (rc[0], rc[1], rc[2], rc[3], fc, rc[4]),
    )
    return legs, magnitude, holding
