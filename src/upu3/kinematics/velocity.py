"""Velocities and accelerations of every joint from the connectivity conditions, eqs. (5)-(11)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..arrays import as_samples
from ..conditioning import DEFAULT_LIMITS, ConditionLimits
from ..errors import MotionError
from ..model.constants import Model, as_model
from ..model.manipulator import Manipulator  # at run time: typing.get_type_hints resolves it
from ..spatial import U1, Z0, apply_transpose, cross, cross_u3
from ..views import Viewed
from .inverse import Configuration, inverse_kinematics, leg_vector_in_frame2


def platform_point_motion(
    configuration: Configuration,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    yaw_rate: np.ndarray | None = None,
    yaw_acceleration: np.ndarray | None = None,
    axis: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Velocity and acceleration of each A4 (the columns ``P_i`` and ``dP_i/dt`` of eqs. 6
    and 11), from those of G and of the platform's rotation about the unit ``axis`` (3,)
    through G (default +z0), at ``yaw_rate`` (rad/s) and ``yaw_acceleration`` (rad/s^2);
    shapes (N, 3, 3), m/s, m/s^2.

    ``v4 = vG + w a x rho`` and ``a4 = aG + dw/dt a x rho + w^2 a x (a x rho)``."""
    n = velocity.shape[0]
    point_velocity = np.broadcast_to(velocity[:, None, :], (n, 3, 3))
    point_acceleration = np.broadcast_to(acceleration[:, None, :], (n, 3, 3))
    if yaw_rate is None:
        return point_velocity, point_acceleration
    axis = Z0 if axis is None else axis
    rotation_velocity = cross(axis, configuration.platform_offset)  # a x rho, per unit rate
    point_velocity = point_velocity + yaw_rate[:, None, None] * rotation_velocity
    point_acceleration = (
        point_acceleration
        + yaw_acceleration[:, None, None] * rotation_velocity
        + yaw_rate[:, None, None] ** 2 * cross(axis, rotation_velocity)
    )
    return point_velocity, point_acceleration


def connectivity_matrix(model: Model, configuration: Configuration) -> np.ndarray:
    """``[Q_i]`` of eq. (6), frame 0; shape (N, 3, 3, 3): sample, leg, row j, column.

    Columns: ``p10^T u3~ p21^T {r32 + p32^T r43}`` (rotation about z1),
    ``p20^T u3~ {r32 + p32^T r43}`` (rotation about z2) and ``p20^T u1``
    (the leg axis).
    """
    d2 = leg_vector_in_frame2(model, configuration)
    d1 = apply_transpose(configuration.p21, d2)
    column1 = apply_transpose(configuration.p10, cross_u3(d1))
    column2 = apply_transpose(configuration.p20, cross_u3(d2))
    column3 = configuration.p20[..., 0, :]  # p20^T u1: the row x2 of p20
    return np.stack([column1, column2, column3], -1)


def joint_velocities(q_inverse: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """``V_i = [Q_i]^-1 P_i`` of eqs. (5)-(7): ``(omega10, omega21, v32)`` per leg.

    Parameters
    ----------
    q_inverse : ndarray, shape (N, 3, 3, 3)
        ``[Q_i]^-1``, the inverse of :func:`connectivity_matrix`.
    velocity : ndarray, shape (N, 3) or (N, 3, 3)
        ``P_i`` of eq. (6): the velocity of G (the platform translates), or that of
        each leg's A4, m/s.

    Returns
    -------
    ndarray, shape (N, 3, 3)
        rad/s, rad/s, m/s.
    """
    if velocity.ndim == 2:
        return np.einsum("nlij,nj->nli", q_inverse, velocity)
    return np.einsum("nlij,nlj->nli", q_inverse, velocity)


def joint_accelerations(
    model: Model,
    configuration: Configuration,
    q_inverse: np.ndarray,
    joint_velocity: np.ndarray,
    acceleration: np.ndarray,
) -> np.ndarray:
    """``Gamma_i = [Q_i]^-1 S_i`` of eqs. (9)-(11): ``(eps10, eps21, gamma32)`` per leg.

    ``S_i = dP_i/dt - [dQ_i/dt] V_i`` with the quadratic velocity terms of eq. (11)
    (there ``u3 u3^T`` is read as ``u3~ u3~``, the derivative of eq. (5)).

    Parameters
    ----------
    acceleration : ndarray, shape (N, 3) or (N, 3, 3)
        Acceleration of G, or of each leg's A4 (``dP_i/dt``), m/s^2.

    Returns
    -------
    ndarray, shape (N, 3, 3)
        rad/s^2, rad/s^2, m/s^2.
    """
    omega10 = joint_velocity[..., 0, None]
    omega21 = joint_velocity[..., 1, None]
    v32 = joint_velocity[..., 2, None]
    p10, p21, p20 = configuration.p10, configuration.p21, configuration.p20
    d2 = leg_vector_in_frame2(model, configuration)
    d1 = apply_transpose(p21, d2)
    x2_1 = apply_transpose(p21, np.broadcast_to(U1, d2.shape))  # p21^T u1
    quadratic = (
        omega10**2 * apply_transpose(p10, cross_u3(cross_u3(d1)))
        + omega21**2 * apply_transpose(p20, cross_u3(cross_u3(d2)))
        + 2.0
        * omega10
        * omega21
        * apply_transpose(p10, cross_u3(apply_transpose(p21, cross_u3(d2))))
        + 2.0 * omega10 * v32 * apply_transpose(p10, cross_u3(x2_1))
        + 2.0 * omega21 * v32 * apply_transpose(p20, cross_u3(np.broadcast_to(U1, d2.shape)))
    )  # [dQ_i/dt] V_i, eq. (11)
    point = acceleration[:, None, :] if acceleration.ndim == 2 else acceleration
    s_column = point - quadratic  # S_i, eq. (11)
    return np.einsum("nlij,nlj->nli", q_inverse, s_column)


@dataclass(frozen=True, repr=False)
class Kinematics(Viewed):
    """Positions, velocities and accelerations of every joint for N samples.

    Attributes
    ----------
    configuration : Configuration
        Inverse kinematics (positions and rotation matrices).
    platform_velocity, platform_acceleration : ndarray, shape (N, 3)
        Of G, m/s and m/s^2.
    q_matrix : ndarray, shape (N, 3, 3, 3)
        ``[Q_i]`` of eq. (6).
    q_inverse : ndarray, shape (N, 3, 3, 3)
        ``[Q_i]^-1``.
    joint_velocity : ndarray, shape (N, 3, 3)
        ``(omega10, omega21, v32)``; rad/s, rad/s, m/s.
    joint_acceleration : ndarray, shape (N, 3, 3)
        ``(eps10, eps21, gamma32)``; rad/s^2, rad/s^2, m/s^2.
    yaw_acceleration : ndarray, shape (N,) or None
        Angular acceleration of the platform about ``rotation_axis``, when it
        turns; rad/s^2.
    yaw, yaw_rate : ndarray, shape (N,) or None
        Its rotation from the central orientation about that axis, and the rate;
        rad, rad/s.
    rotation_axis : ndarray, shape (3,) or None
        Unit axis of that rotation through G, frame 0 (None: +z0).
    """

    configuration: Configuration
    platform_velocity: np.ndarray
    platform_acceleration: np.ndarray
    q_matrix: np.ndarray
    q_inverse: np.ndarray
    joint_velocity: np.ndarray
    joint_acceleration: np.ndarray
    yaw_acceleration: np.ndarray | None = None
    yaw: np.ndarray | None = None
    yaw_rate: np.ndarray | None = None
    rotation_axis: np.ndarray | None = None


def solve_kinematics(
    manipulator: Manipulator | Model,
    position: ArrayLike,
    velocity: ArrayLike,
    acceleration: ArrayLike,
    times: ArrayLike | None = None,
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
    yaw: tuple[ArrayLike, ArrayLike, ArrayLike] | None = None,
    axis: ArrayLike | None = None,
) -> Kinematics:
    """Inverse kinematics, then eqs. (5)-(7) and (9)-(11), for arrays of shape (N, 3).

    ``yaw = (angle, rate, acceleration)`` (each (N,); rad, rad/s, rad/s^2) turns the
    platform about the unit ``axis`` (3,) through G (default +z0), for base axes that
    let it (forward dynamics, about :func:`upu3.kinematics.constraints.permanent_free_axis`).

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism.
    position, velocity, acceleration : array_like, shape (N, 3)
        Of G in frame 0; m, m/s, m/s^2 (a single sample may be given as shape (3,)).
    times : array_like, shape (N,), optional
        Times of the samples, s, named in error messages.
    condition_limits : ConditionLimits
        When to warn about, and when to refuse, poses near a singularity.
    yaw : (array_like, array_like, array_like), optional
        The platform's rotation about ``axis``: angle, rate, acceleration, each (N,);
        rad, rad/s, rad/s^2.
    axis : array_like, shape (3,), optional
        Unit axis of that rotation through G, frame 0 (default +z0).

    Returns
    -------
    Kinematics
        The joints' positions, velocities and accelerations (eqs. 5-7, 9-11).

    Raises
    ------
    UnreachablePoseError, SingularPoseError
        As :func:`~upu3.kinematics.inverse.inverse_kinematics`.
    """
    model = as_model(manipulator)
    angle, rate, turn = (
        (None, None, None) if yaw is None else (np.asarray(part, dtype=float) for part in yaw)
    )
    configuration = inverse_kinematics(model, position, times, condition_limits, angle, axis)
    n = configuration.platform_position.shape[0]
    velocity = as_samples(velocity, "velocity")
    acceleration = as_samples(acceleration, "acceleration")
    for name, array in (("velocity", velocity), ("acceleration", acceleration)):
        if array.shape[0] != n:
            raise MotionError(f"{name}: shape {array.shape} does not match position shape ({n}, 3)")
    q_matrix = connectivity_matrix(model, configuration)
    q_inverse = np.linalg.inv(q_matrix)  # regular away from gimbal lock (checked above)
    point_velocity, point_acceleration = platform_point_motion(
        configuration, velocity, acceleration, rate, turn, axis
    )
    joint_velocity = joint_velocities(q_inverse, point_velocity)
    joint_acceleration = joint_accelerations(
        model, configuration, q_inverse, joint_velocity, point_acceleration
    )
    return Kinematics(
        configuration=configuration,
        platform_velocity=velocity,
        platform_acceleration=acceleration,
        q_matrix=q_matrix,
        q_inverse=q_inverse,
        joint_velocity=joint_velocity,
        joint_acceleration=joint_acceleration,
        yaw_acceleration=turn,
        yaw=angle,
        yaw_rate=rate,
        rotation_axis=None if yaw is None else (Z0 if axis is None else axis),
    )
