"""The compiled kernel's model and geometry: a :class:`PackedModel` of flat numbers and the
per-sample arithmetic both methods share (3-vectors, 3x3 matrices, one leg's inverse
kinematics, the condition numbers of :mod:`upu3.conditioning`).

3-vectors are 3-tuples, 3x3 matrices row-major 9-tuples; the functions are plain Python
on floats, compiled by numba (:func:`upu3.dynamics.kernel.compiled`) or run on counting
numbers (``tools/kernel_count.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import atan2, sqrt

import numpy as np

from ...conditioning import DEFAULT_LIMITS, FREE_TOLERANCE, SINGULAR_TOLERANCE, ConditionLimits
from ...model.checks import LIMITS
from ...model.constants import LegConstants, Model, as_model
from .. import _lagrange_generated as generated

# An actuator force beyond the weight of LIMITS["mass"] (1e9 kg, far beyond the 1e5 kg of
# UNIT_LIMITS a manipulator's mass may be) in the strongest gravity the inputs allow is
# no machine's: inverse_dynamics refuses it (the kernel flags it, checks.R_FORCE).
FORCE_LIMIT = LIMITS["mass"] * LIMITS["gravity"]  # N

# ---------------------------------------------------------------------------- packed model
# Layout of PackedModel.array: LEG_STRIDE numbers per leg, then the constants.
L_BASE_JOINT = 0  # A1, frame 0 (3)
L_PLATFORM_OFFSET = 3  # A4 - G, frame 0 (3)
L_BASE_FRAME = 6  # base_joint_frames[i], row-major (9)
L_CYLINDER_FRAME = 15  # cylinder_frame_offsets[i], row-major (9)
L_BETA = 24  # cylinder_offsets[i], rad
L_COS_BETA = 25
L_SIN_BETA = 26
L_LAGRANGE = 27  # Model.lagrange_constants[i], in the order of LEG_CONSTANTS (16)
LEG_STRIDE = L_LAGRANGE + len(LegConstants._fields)
C_PISTON_LENGTH = 3 * LEG_STRIDE  # l3
C_CYLINDER_LENGTH = C_PISTON_LENGTH + 1  # l2
C_CYLINDER_MASS = C_PISTON_LENGTH + 2
C_PISTON_MASS = C_PISTON_LENGTH + 3
C_PLATFORM_MASS = C_PISTON_LENGTH + 4
C_CYLINDER_COM = C_PISTON_LENGTH + 5
C_PISTON_COM = C_PISTON_LENGTH + 6
C_CYLINDER_INERTIA = C_PISTON_LENGTH + 7  # (3), about A2, frame 2
C_PISTON_INERTIA = C_PISTON_LENGTH + 10  # (3), about A3, frame 3
C_GRAVITY = C_PISTON_LENGTH + 13
# The condition limits, last: the three condition numbers share them.
C_ERROR_LIMIT = C_PISTON_LENGTH + 14
C_WARNING_LIMIT = C_PISTON_LENGTH + 15
C_VIRTUAL_LIMIT = C_PISTON_LENGTH + 16  # eq. (8): virtual velocities refused beyond this
# The joint limits (Model.joint_limits.ranges()): min, max of phi10 (rad), phi21 (rad),
# lambda32 (m); +-inf where absent. Then 1.0 when an angle range is given, else 0.0.
C_JOINT_LIMITS = C_PISTON_LENGTH + 17  # (6)
C_ANGLES_LIMITED = C_PISTON_LENGTH + 23
C_FORCE_LIMIT = C_PISTON_LENGTH + 24  # FORCE_LIMIT, N
# The actuators' friction (upu3.dynamics.friction): 1.0 when any is not zero, else 0.0;
# then viscous (N s/m) and Coulomb (N) of legs A, B, C (PackedModel.pack_friction).
C_FRICTION = C_PISTON_LENGTH + 25
C_VISCOUS = C_PISTON_LENGTH + 26  # (3)
C_COULOMB = C_PISTON_LENGTH + 29  # (3)
PACKED_SIZE = C_PISTON_LENGTH + 32


@dataclass(frozen=True, eq=False)
class PackedModel:
    """The constant :class:`~upu3.model.constants.Model` (with its joint limits) and the
    condition limits, as flat float64 numbers (what the compiled kernel reads).

    Attributes
    ----------
    model : Model
        The model packed.
    limits : ConditionLimits
        The condition limits packed with it.
    array : ndarray, shape (PACKED_SIZE,)
        Read-only; ``LEG_STRIDE`` numbers per leg at the ``L_*`` offsets (A1, ``A4 -
        G``, the constant frames of eq. (2), ``beta_i`` and its cosine and sine, the
        named ``lagrange_constants``), then the ``C_*`` constants.
    """

    model: Model
    limits: ConditionLimits
    array: np.ndarray

    @classmethod
    def from_model(cls, model: Model, limits: ConditionLimits = DEFAULT_LIMITS) -> PackedModel:
        """Pack ``model`` (a :class:`~upu3.model.manipulator.Manipulator` gives its
        ``model``) and ``limits``."""
        model = as_model(model)
        # The generated Lagrange functions take the leg constants in this order.
        assert tuple(generated.LEG_CONSTANTS) == LegConstants._fields
        array = np.empty(PACKED_SIZE)
        legs = array[: 3 * LEG_STRIDE].reshape(3, LEG_STRIDE)
        legs[:, L_BASE_JOINT : L_BASE_JOINT + 3] = model.base_joints
        legs[:, L_PLATFORM_OFFSET : L_PLATFORM_OFFSET + 3] = model.platform_joint_offsets
        legs[:, L_BASE_FRAME : L_BASE_FRAME + 9] = model.base_joint_frames.reshape(3, 9)
        legs[:, L_CYLINDER_FRAME : L_CYLINDER_FRAME + 9] = model.cylinder_frame_offsets.reshape(
            3, 9
        )
        legs[:, L_BETA] = model.cylinder_offsets
        legs[:, L_COS_BETA] = np.cos(model.cylinder_offsets)
        legs[:, L_SIN_BETA] = np.sin(model.cylinder_offsets)
        legs[:, L_LAGRANGE:] = np.array(model.lagrange_constants, dtype=float)
        array[C_PISTON_LENGTH] = model.piston_length
        array[C_CYLINDER_LENGTH] = model.cylinder_length
        array[C_CYLINDER_MASS] = model.cylinder_mass
        array[C_PISTON_MASS] = model.piston_mass
        array[C_PLATFORM_MASS] = model.platform_mass
        array[C_CYLINDER_COM] = model.cylinder_com
        array[C_PISTON_COM] = model.piston_com
        array[C_CYLINDER_INERTIA : C_CYLINDER_INERTIA + 3] = model.cylinder_inertia
        array[C_PISTON_INERTIA : C_PISTON_INERTIA + 3] = model.piston_inertia
        array[C_GRAVITY] = model.gravity
        array[C_ERROR_LIMIT] = limits.error
        array[C_WARNING_LIMIT] = limits.warning
        array[C_VIRTUAL_LIMIT] = 1.0 / SINGULAR_TOLERANCE
        joint_limits = model.joint_limits
        array[C_JOINT_LIMITS : C_JOINT_LIMITS + 6] = joint_limits.ranges().reshape(6)
        array[C_ANGLES_LIMITED] = 1.0 if joint_limits.angles_limited else 0.0
        array[C_FORCE_LIMIT] = FORCE_LIMIT
        cls.pack_friction(array, model)
        array.flags.writeable = False
        return cls(model=model, limits=limits, array=array)

    @staticmethod
    def pack_friction(array: np.ndarray, model: Model) -> None:
        """``model``'s friction into the ``C_FRICTION`` slots of packed rows ``array``."""
        array[..., C_FRICTION] = 1.0 if model.has_friction else 0.0
        array[..., C_VISCOUS : C_VISCOUS + 3] = model.viscous_friction
        array[..., C_COULOMB : C_COULOMB + 3] = model.coulomb_friction


def _leg_friction(model, leg, v32):
    """``viscous v32 + coulomb sign(v32)`` of one actuator (:mod:`upu3.dynamics.friction`)."""
    sign = 1.0 if v32 > 0.0 else (-1.0 if v32 < 0.0 else 0.0)
    return model[C_VISCOUS + leg] * v32 + model[C_COULOMB + leg] * sign


def _friction(model, f, va, vb, vc):
    """The actuators' forces: the rigid bodies' ``f`` plus each actuator's friction at its
    slider velocity; ``f`` itself when the model has none."""
    if model[C_FRICTION] == 0.0:
        return f
    return (
        f[0] + _leg_friction(model, 0, va),
        f[1] + _leg_friction(model, 1, vb),
        f[2] + _leg_friction(model, 2, vc),
    )


# ---------------------------------------------------------------------------- 3-vector algebra
def _vec(a, k):
    return (a[k], a[k + 1], a[k + 2])


def _mat(a, k):
    return (a[k], a[k + 1], a[k + 2], a[k + 3], a[k + 4], a[k + 5], a[k + 6], a[k + 7], a[k + 8])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


def _mv(m, v):
    """``m v``, m row-major."""
    return (
        m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
        m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
        m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
    )


def _mtv(m, v):
    """``m^T v``, m row-major."""
    return (
        m[0] * v[0] + m[3] * v[1] + m[6] * v[2],
        m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
        m[2] * v[0] + m[5] * v[1] + m[8] * v[2],
    )


def _mm(a, b):
    """``a b``, both row-major."""
    return (
        a[0] * b[0] + a[1] * b[3] + a[2] * b[6],
        a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
        a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
        a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
        a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
        a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
        a[6] * b[0] + a[7] * b[3] + a[8] * b[6],
        a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
        a[6] * b[2] + a[7] * b[5] + a[8] * b[8],
    )


def _rot_z_times(c, s, m):
    """``rot(z, a) m`` with ``c, s = cos a, sin a`` (passive rotation, eq. 3)."""
    return (
        c * m[0] + s * m[3],
        c * m[1] + s * m[4],
        c * m[2] + s * m[5],
        c * m[3] - s * m[0],
        c * m[4] - s * m[1],
        c * m[5] - s * m[2],
        m[6],
        m[7],
        m[8],
    )


def _p32(v):
    """``p32 v`` with ``p32 = rot(y, pi/2)`` (eqs. 2-3)."""
    return (-v[2], v[1], v[0])


def _p32t(v):
    """``p32^T v``."""
    return (v[2], v[1], -v[0])


def _cross_u3(v):
    """``u3~ v``."""
    return (-v[1], v[0], 0.0)


def _inverse(m):
    """Inverse of a 3x3 matrix (row-major) by its adjugate; also the determinant and
    ``||adj m||_F^2`` (for the Frobenius condition number ``||m||_F ||adj m||_F / |det|``)."""
    a00 = m[4] * m[8] - m[5] * m[7]
    a01 = m[2] * m[7] - m[1] * m[8]
    a02 = m[1] * m[5] - m[2] * m[4]
    a10 = m[5] * m[6] - m[3] * m[8]
    a11 = m[0] * m[8] - m[2] * m[6]
    a12 = m[2] * m[3] - m[0] * m[5]
    a20 = m[3] * m[7] - m[4] * m[6]
    a21 = m[1] * m[6] - m[0] * m[7]
    a22 = m[0] * m[4] - m[1] * m[3]
    det = m[0] * a00 + m[1] * a10 + m[2] * a20
    r = 1.0 / det
    adjugate_norm2 = (
        a00 * a00
        + a01 * a01
        + a02 * a02
        + a10 * a10
        + a11 * a11
        + a12 * a12
        + a20 * a20
        + a21 * a21
        + a22 * a22
    )
    inverse = (a00 * r, a01 * r, a02 * r, a10 * r, a11 * r, a12 * r, a20 * r, a21 * r, a22 * r)
    return inverse, det, adjugate_norm2


def _frobenius2(m):
    return (
        m[0] * m[0]
        + m[1] * m[1]
        + m[2] * m[2]
        + m[3] * m[3]
        + m[4] * m[4]
        + m[5] * m[5]
        + m[6] * m[6]
        + m[7] * m[7]
        + m[8] * m[8]
    )


def _condition(m):
    """Frobenius condition number ``||m||_F ||m^-1||_F`` (inf when singular) and ``m^-1``."""
    inverse, det, adjugate_norm2 = _inverse(m)
    return sqrt(_frobenius2(m)) * sqrt(adjugate_norm2) / abs(det), inverse


# ---------------------------------------------------------------------------- shared geometry
def _leg_pose(model, leg, position):
    """Inverse kinematics of one leg (eqs. 1-4), without the angles themselves.

    Returns the unit leg vector (frame 0), the gimbal condition ``|A1A4| / rho``, the
    slider position ``lambda32``, the cosines and sines of ``phi10`` and ``phi21``, and
    ``angles``, the arguments of the two ``atan2`` that give ``phi10, phi21``
    (see :func:`_joint_angles`).
    """
    k = leg * LEG_STRIDE
    leg_vector = _sub(_add(position, _vec(model, k + L_PLATFORM_OFFSET)), _vec(model, k))
    lx, ly, lz = _mv(_mat(model, k + L_BASE_FRAME), leg_vector)  # in the cross at phi10 = 0
    rho = sqrt(lx * lx + ly * ly)
    length = sqrt(_dot(leg_vector, leg_vector))
    to_rho, to_length = 1.0 / rho, 1.0 / length
    gimbal = length * to_rho
    slider = length - model[C_PISTON_LENGTH]  # lambda32 = |A1A4| - l3
    # phi10 = atan2(ly, lx); phi21 = theta - beta with tan(theta) = -lz / rho.
    c10, s10 = lx * to_rho, ly * to_rho
    ct, st = rho * to_length, -lz * to_length
    cb, sb = model[k + L_COS_BETA], model[k + L_SIN_BETA]
    c21, s21 = ct * cb + st * sb, st * cb - ct * sb
    unit = _scale(to_length, leg_vector)
    return unit, gimbal, slider, c10, s10, c21, s21, (ly, lx, -lz, rho)


def _joint_angles(model, leg, angles):
    """``phi10, phi21`` of one leg from the ``angles`` of :func:`_leg_pose`, rad."""
    return atan2(angles[0], angles[1]), atan2(angles[2], angles[3]) - model[
        leg * LEG_STRIDE + L_BETA
    ]


def _frobenius_condition(m):
    """``||m||_F ||adj m||_F / |det m|`` (:func:`upu3.conditioning.actuation_condition`)."""
    _, det, adjugate_norm2 = _inverse(m)
    return sqrt(_frobenius2(m)) * sqrt(adjugate_norm2) / abs(det)


def _actuation_condition(e0, e1, e2):
    """Frobenius condition number of the matrix whose rows are e0, e1, e2."""
    return _frobenius_condition((e0[0], e0[1], e0[2], e1[0], e1[1], e1[2], e2[0], e2[1], e2[2]))


def _couple(p10, p20):
    """``c = z1 x z2`` of one leg, frame 0: the third rows of ``p10`` and ``p20``."""
    return _cross((p10[6], p10[7], p10[8]), (p20[6], p20[7], p20[8]))


def _constraint_condition(c0, c1, c2):
    """:func:`upu3.conditioning.constraint_condition` of the couples c0, c1, c2, from the
    same invariants; also whether one rotation is free and its unit axis (the largest
    of the adjugate's columns ``c1 x c2, c2 x c0, c0 x c1``, normal to every couple).

    Returns ``(condition, free, axis)``; ``condition`` is infinite when two or more
    rotations are free (``axis`` is then meaningless).
    """
    a0, a1, a2 = _cross(c1, c2), _cross(c2, c0), _cross(c0, c1)
    norm2 = _dot(c0, c0) + _dot(c1, c1) + _dot(c2, c2)
    adjugate2 = _dot(a0, a0) + _dot(a1, a1) + _dot(a2, a2)
    det = _dot(c0, a0)
    free_two = not (sqrt(adjugate2) > FREE_TOLERANCE * norm2)
    free_one = free_two or not (abs(det) > FREE_TOLERANCE * sqrt(norm2 * adjugate2))
    n0, n1, n2 = _dot(a0, a0), _dot(a1, a1), _dot(a2, a2)
    axis = a0
    largest = n0
    if n1 > largest:
        axis, largest = a1, n1
    if n2 > largest:
        axis, largest = a2, n2
    if free_two:
        return np.inf, True, (0.0, 0.0, 1.0)
    if free_one:
        return norm2 / sqrt(adjugate2), True, _scale(1.0 / sqrt(largest), axis)
    return sqrt(norm2) * sqrt(adjugate2) / abs(det), False, axis


def _least_norm_couples(couples, free, axis, required):
    """:func:`upu3.dynamics.holding.platform_couples`: the least-norm ``mu`` with ``sum_i
    mu_i c_i`` the part of ``required`` in the couples' span.

    When the couples span space, ``mu = C^-T m``; with one free rotation about the unit
    ``n`` (``C n = 0``), ``mu = C (C^T C + n n^T)^-1 m``, the pseudo-inverse of ``C^T``
    (whose range is the plane normal to ``n``) in closed form.
    """
    c0, c1, c2 = couples
    if not free:
        couple_inverse, _, _ = _inverse(
            (c0[0], c0[1], c0[2], c1[0], c1[1], c1[2], c2[0], c2[1], c2[2])
        )
        return _mtv(couple_inverse, required)
    n = axis
    shifted = (
        c0[0] * c0[0] + c1[0] * c1[0] + c2[0] * c2[0] + n[0] * n[0],
        c0[0] * c0[1] + c1[0] * c1[1] + c2[0] * c2[1] + n[0] * n[1],
        c0[0] * c0[2] + c1[0] * c1[2] + c2[0] * c2[2] + n[0] * n[2],
        c0[1] * c0[0] + c1[1] * c1[0] + c2[1] * c2[0] + n[1] * n[0],
        c0[1] * c0[1] + c1[1] * c1[1] + c2[1] * c2[1] + n[1] * n[1],
        c0[1] * c0[2] + c1[1] * c1[2] + c2[1] * c2[2] + n[1] * n[2],
        c0[2] * c0[0] + c1[2] * c1[0] + c2[2] * c2[0] + n[2] * n[0],
        c0[2] * c0[1] + c1[2] * c1[1] + c2[2] * c2[1] + n[2] * n[1],
        c0[2] * c0[2] + c1[2] * c1[2] + c2[2] * c2[2] + n[2] * n[2],
    )
    shifted_inverse, _, _ = _inverse(shifted)
    x = _mv(shifted_inverse, required)
    return (_dot(c0, x), _dot(c1, x), _dot(c2, x))
