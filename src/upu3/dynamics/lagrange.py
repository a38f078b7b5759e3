"""Inverse dynamics from Lagrange's equations with multipliers, eqs. (18)-(23).

An independent second method. It shares with the recursive one only the
model, the motion and the inverse-kinematics *positions*: the joint rates and
accelerations come from the constraint equations (21) and their time
derivative, and the left-hand sides ``d/dt(dL/dqdot) - dL/dq`` come from the
Lagrangian of eq. (22) differentiated by SymPy, ahead of time, in
``tools/generate_lagrange.py`` (module :mod:`upu3.dynamics._lagrange_generated`).

Generalized coordinates (eq. 18): ``q = (xG, yG, zG, phi10^A, phi21^A,
lambda32^A, ..., lambda32^C)``. Constraints (eq. 21), three per leg i:
``(A4 through leg i) - (G + A4_i - G) = 0``, whose rows ``c_sk`` are ``-I`` on
the platform's coordinates and ``B_i^T J_i`` on leg i's, with ``J_i`` the
Jacobian of A4 - A1 in the base-joint frame and ``B_i`` that frame. The
multiplier ``lambda_s`` of constraint ``s = 3 i + j`` is then the component
j (frame 0) of the force the platform exerts on leg i at A4.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..conditioning import DEFAULT_LIMITS, ConditionLimits, free_rotations
from ..kinematics.inverse import constraint_couples, inverse_kinematics
from ..model.constants import Model, as_model
from ..spatial import cross
from . import _lagrange_generated as generated
from .holding import platform_couples
from .result import JointReactions

if TYPE_CHECKING:
    from ..model.manipulator import Manipulator

PLATFORM, LEGS = 3, 3
COORDINATES = PLATFORM + 3 * LEGS  # 12, eq. (18)
CONSTRAINTS = 3 * LEGS  # 9, eq. (21)


@dataclass(frozen=True)
class LagrangeResult:
    """What the Lagrange method computes.

    Attributes
    ----------
    joint_position, joint_velocity, joint_acceleration : ndarray, shape (N, 3, 3)
        ``q``, ``qdot``, ``qddot`` of each leg (phi10, phi21, lambda32).
    force : ndarray, shape (N, 3)
        Generalized forces ``Q6, Q9, Q12`` of eq. (20): the actuator forces, N.
    multipliers : ndarray, shape (N, 9)
        ``lambda_1 .. lambda_9`` of eq. (19), N.
    reactions : JointReactions or None
        Joint reactions (from the multipliers and the legs' momentum rates) and
        the orientation-holding moment (from the multipliers); None when not asked for.
    """

    joint_position: np.ndarray
    joint_velocity: np.ndarray
    joint_acceleration: np.ndarray
    force: np.ndarray
    multipliers: np.ndarray
    reactions: JointReactions | None


def _stack(values: tuple[np.ndarray, ...], shape: tuple[int, ...]) -> np.ndarray:
    return np.stack(values, -1).reshape(shape)


def constraint_matrix(model: Model, joint_position: np.ndarray) -> np.ndarray:
    """The legs' blocks of ``c_sk`` (eq. 21): ``B_i^T J_i``; shape (N, 3, 3, 3).

    ``[sample, leg, component of A4 in frame 0, joint]``: velocity of A4
    through leg i per unit rate of each of its joints.
    """
    n = joint_position.shape[0]
    blocks = np.empty((n, LEGS, 3, 3))
    for leg, frame in enumerate(model.base_joint_frames):
        q = joint_position[:, leg]
        jac = generated.leg_end_jacobian(
            q[:, 0], q[:, 1], q[:, 2], model.cylinder_offsets[leg], model.piston_length
        )
        blocks[:, leg] = frame.T @ _stack(jac, (n, 3, 3))
    return blocks


def lagrange_inverse_dynamics(
    manipulator: Manipulator | Model,
    position: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    time: np.ndarray | None = None,
    reactions: bool = True,
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
) -> LagrangeResult:
    """Actuator forces and multipliers from the 12 equations (19), solved at each sample.

    Parameters
    ----------
    position, velocity, acceleration : ndarray, shape (N, 3)
        Of G in frame 0; m, m/s, m/s^2.
    time : ndarray, shape (N,), optional
        For error messages, s.
    reactions : bool
        Also compute the joint reactions and the holding moment (default).
    condition_limits : ConditionLimits
        When to warn about, and when to refuse, poses near a singularity.
    """
    model = as_model(manipulator)
    m = model
    configuration = inverse_kinematics(
        m, position, time, condition_limits
    )  # shared: positions only
    q = configuration.joint_position  # (N, 3, 3)
    n = q.shape[0]
    blocks = constraint_matrix(m, q)
    # Eq. (21) at velocity level: c_leg qdot_leg = velocity of G (A4 moves with the platform).
    rhs = np.broadcast_to(velocity[:, None, :], (n, LEGS, 3))
    qdot = np.linalg.solve(blocks, rhs[..., None])[..., 0]
    # Its time derivative: c_leg qddot_leg + d/dt(c_leg) qdot_leg = acceleration of G.
    quadratic = np.empty((n, LEGS, 3))
    for leg, frame in enumerate(m.base_joint_frames):
        beta = m.cylinder_offsets[leg]
        terms = generated.leg_end_quadratic(*q[:, leg].T, *qdot[:, leg].T, beta, m.piston_length)
        quadratic[:, leg] = _stack(terms, (n, 3)) @ frame  # B^T v, batched
    qddot = np.linalg.solve(blocks, (acceleration[:, None, :] - quadratic)[..., None])[..., 0]

    # Left-hand sides of eq. (19), from the generated derivatives of eq. (22).
    lhs = np.empty((n, COORDINATES))
    lhs[:, :PLATFORM] = _stack(
        generated.platform_equations(*acceleration.T, m.platform_mass, m.gravity), (n, 3)
    )
    for leg, constants in enumerate(m.lagrange_constants):  # named, in the generator's order
        terms = generated.leg_equations(*q[:, leg].T, *qdot[:, leg].T, *qddot[:, leg].T, *constants)
        lhs[:, PLATFORM + 3 * leg : PLATFORM + 3 * leg + 3] = _stack(terms, (n, 3))

    # Right-hand sides: Q_k (eq. 20) + sum_s lambda_s c_sk. Unknowns x = (f_A, f_B, f_C,
    # lambda_1..lambda_9); equation k of (19) is row k.
    system = np.zeros((n, COORDINATES, COORDINATES))
    for leg in range(LEGS):
        rows = slice(PLATFORM + 3 * leg, PLATFORM + 3 * leg + 3)
        columns = slice(LEGS + 3 * leg, LEGS + 3 * leg + 3)
        system[:, PLATFORM + 3 * leg + 2, leg] = 1.0  # Q6, Q9, Q12 = f32 (eq. 20)
        system[:, rows, columns] = np.swapaxes(blocks[:, leg], -1, -2)  # c_sk of the leg
        system[:, :PLATFORM, columns] = -np.eye(3)  # c_sk of the platform
    solution = np.linalg.solve(system, lhs[..., None])[..., 0]
    force, multipliers = solution[:, :LEGS], solution[:, LEGS:]
    joint_reactions = _reactions(m, configuration, qdot, qddot, multipliers) if reactions else None
    return LagrangeResult(
        joint_position=q,
        joint_velocity=qdot,
        joint_acceleration=qddot,
        force=force,
        multipliers=multipliers,
        reactions=joint_reactions,
    )


def _reactions(
    m: Manipulator,
    configuration,
    qdot: np.ndarray,
    qddot: np.ndarray,
    multipliers: np.ndarray,
) -> JointReactions:
    """Joint reactions from the multipliers and the generated momentum rates of each body."""
    q = configuration.joint_position
    n = q.shape[0]
    platform_force = multipliers.reshape(n, LEGS, 3)  # lambda_(3i+j): platform on leg i at A4
    couples = constraint_couples(configuration)
    # Platform about G: -sum(M4 + rho x F4) + M_hold = 0. The couples carry what lies in
    # their span; the rest, about the free rotation axes, must come from outside.
    lever_moment = cross(m.platform_joint_offsets, platform_force).sum(1)
    directions, free = free_rotations(couples)
    along = np.einsum("nkj,nj->nk", directions, lever_moment)
    holding = np.einsum("nk,nkj->nj", np.where(free, along, 0.0), directions)
    couple, _ = platform_couples(couples, holding - lever_moment)
    platform_moment = couple[..., None] * couples
    rates = np.empty((n, LEGS, 4, 3))
    for leg, frame in enumerate(m.base_joint_frames):
        terms = generated.leg_momentum_rates(
            *q[:, leg].T,
            *qdot[:, leg].T,
            *qddot[:, leg].T,
            m.cylinder_offsets[leg],
            m.cylinder_mass,
            m.piston_mass,
            m.cylinder_com,
            m.piston_com,
            *m.cylinder_inertia,
            *m.piston_inertia,
        )
        rates[:, leg] = _stack(terms, (n, 4, 3)) @ frame  # to frame 0
    momentum2, angular2, momentum3, angular3 = np.moveaxis(rates, 2, 0)
    leg_vector = configuration.leg_vector
    unit = leg_vector / np.linalg.norm(leg_vector, axis=-1, keepdims=True)
    slider = q[..., 2, None]
    weight2 = m.cylinder_mass * m.gravity_vector
    weight3 = m.piston_mass * m.gravity_vector
    # Piston: F32 + F4 + W3 = dp3/dt; about A1: M32 + A1A3 x F32 + M4 + A1A4 x F4 + M_W3 = dH3/dt.
    slider_force = momentum3 - weight3 - platform_force
    slider_moment = (
        angular3
        - cross((slider + m.piston_com) * unit, weight3)
        - platform_moment
        - cross(leg_vector, platform_force)
        - cross(slider * unit, slider_force)
    )
    # Cylinder: F1 - F32 + W2 = dp2/dt; about A1: M1 - M32 - A1A3 x F32 + M_W2 = dH2/dt.
    base_force = momentum2 - weight2 + slider_force
    base_moment = (
        angular2
        - cross(m.cylinder_com * unit, weight2)
        + slider_moment
        + cross(slider * unit, slider_force)
    )
    return JointReactions(
        base_force=base_force,
        base_moment=base_moment,
        slider_force=slider_force,
        slider_moment=slider_moment,
        platform_force=platform_force,
        platform_moment=platform_moment,
        couple=couple,
        holding_moment=holding,
    )
