"""Inverse kinematics, velocities, accelerations and virtual velocities (eqs. 1-11).

Shapes are batch first. ``N`` is the number of samples; the second axis of
every per-leg array is the leg (A, B, C); the last axis of a joint array is
the joint of the leg, in the paper's order:

* ``0``: ``phi10``, rotation of the cross about ``z1`` (first axis of the base
  universal joint), rad;
* ``1``: ``phi21``, rotation of the cylinder about ``z2`` (second axis), rad;
* ``2``: ``lambda32``, position of the slider A3 along the cylinder, m.

Rotation matrices are the paper's passive ones: ``p_k0`` maps components in
frame 0 to components in frame k, so an axis of frame k in frame 0 is a row
of ``p_k0``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from .errors import MotionError, NearSingularWarning, SingularPoseError, UnreachablePoseError
from .model import LEG_NAMES, Manipulator, rot_y, rot_z, show

U1 = np.array([1.0, 0.0, 0.0])
U3 = np.array([0.0, 0.0, 1.0])
P32 = rot_y(np.pi / 2.0)  # p32 = theta_2 = rot(y, pi/2), eq. (2)-(3)

# Joints closer than this (relative) to a singularity are refused.
SINGULAR_TOLERANCE = 1e-10
# A singular value of the unit constraint couples below this fraction of the largest is
# zero to round-off (the couples come out of rotation matrices to about 1e-16): the
# platform is free about that direction. Between this and 1 / ConditionLimits.error the
# pose is refused as a constraint singularity, so no result ever jumps from one to the other.
FREE_TOLERANCE = 1e-12
Z0 = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class ConditionLimits:
    """How close to a singularity a pose may come.

    Three dimensionless condition numbers are watched at every sample, by
    :func:`inverse_kinematics` and so by every method: of each base universal
    joint, ``|A1A4| / (distance of A4 from the joint's first axis)`` (1 / sine
    of the angle between leg and axis; infinite in gimbal lock); of the
    actuation matrix whose rows are the legs' unit vectors (2-norm, see
    :func:`actuation_condition`; infinite at a parallel singularity); and of
    the legs' unit constraint couples (see :func:`constraint_condition`;
    infinite at a constraint singularity, where the legs can no longer hold
    the platform's orientation and the couples they need grow without bound).

    Attributes
    ----------
    warning : float
        Above this a :class:`~upu3.errors.NearSingularWarning` names the first
        sample, the joint and the condition number (default 1e3: about three
        digits of the forces are lost).
    error : float
        Above this the pose is refused with
        :class:`~upu3.errors.SingularPoseError` (default 1e10).
    """

    warning: float = 1e3
    error: float = 1.0 / SINGULAR_TOLERANCE

    def __post_init__(self) -> None:
        for name in ("warning", "error"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not (value >= 1.0):
                raise MotionError(f"condition limit {name} = {show(value)}: must be a number >= 1")
        if self.warning > self.error:
            raise MotionError(
                f"condition limit warning = {show(self.warning)}: must not exceed error = "
                f"{show(self.error)}"
            )


DEFAULT_LIMITS = ConditionLimits()
NO_LIMITS = ConditionLimits(warning=math.inf, error=math.inf)  # for reports on singular poses


def as_samples(array: np.ndarray, name: str) -> np.ndarray:
    """Validate an array of samples of shape (N, 3) (a single (3,) becomes (1, 3))."""
    value = np.asarray(array, dtype=float)
    if value.ndim == 1:
        value = value[None, :]
    if value.ndim != 2 or value.shape[1] != 3 or value.shape[0] == 0:
        raise MotionError(f"{name}: expected shape (N, 3) with N >= 1, got {np.shape(array)}")
    bad = np.argwhere(~np.isfinite(value))
    if bad.size:
        i, j = bad[0]
        raise MotionError(f"{name}[{i}, {j}] = {show(value[i, j])}: must be finite")
    return value


def _where(index: int, time: np.ndarray | None) -> str:
    if time is None:
        return f"sample {index}"
    return f"t = {float(time[index])!r} s (sample {index})"


def _cross_u3(v: np.ndarray) -> np.ndarray:
    """``u3~ v``: the skew matrix of ``u3`` applied to ``v`` (last axis)."""
    return np.stack([-v[..., 1], v[..., 0], np.zeros_like(v[..., 0])], -1)


def apply(matrix: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``matrix @ vector`` over the leading (batch) axes: ``p v``."""
    return np.einsum("...ij,...j->...i", matrix, vector)


def apply_transpose(matrix: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``matrix^T @ vector`` over the leading (batch) axes: ``p^T v``."""
    return np.einsum("...ji,...j->...i", matrix, vector)


@dataclass(frozen=True)
class Configuration:
    """The pose of every joint for N platform positions (result of :func:`inverse_kinematics`).

    Attributes
    ----------
    platform_position : ndarray, shape (N, 3)
        G in frame 0, m.
    joint_position : ndarray, shape (N, 3, 3)
        ``(phi10, phi21, lambda32)`` per sample and leg; rad, rad, m.
    p10, p21, p20, p30 : ndarray, shape (N, 3, 3, 3)
        Rotation matrices of eq. (2) per sample and leg.
    leg_vector : ndarray, shape (N, 3, 3)
        ``A4 - A1`` in frame 0, m.
    platform_offset : ndarray, shape (N, 3, 3)
        ``A4 - G`` of each leg in frame 0 (turned by the platform's rotation, if any), m.
    """

    platform_position: np.ndarray
    joint_position: np.ndarray
    p10: np.ndarray
    p21: np.ndarray
    p20: np.ndarray
    p30: np.ndarray
    leg_vector: np.ndarray
    platform_offset: np.ndarray

    @property
    def slider_position(self) -> np.ndarray:
        """``lambda32`` per sample and leg, m; shape (N, 3)."""
        return self.joint_position[..., 2]


def inverse_kinematics(
    manipulator: Manipulator,
    position: np.ndarray,
    time: np.ndarray | None = None,
    limits: ConditionLimits = DEFAULT_LIMITS,
    yaw: np.ndarray | None = None,
    axis: np.ndarray | None = None,
) -> Configuration:
    """Joint variables ``phi10, phi21, lambda32`` of every leg, in closed form (eqs. 1-4).

    Parameters
    ----------
    manipulator : Manipulator
        The mechanism.
    position : array_like, shape (N, 3)
        Position of G in frame 0, m. The platform keeps the orientation of
        the central configuration.
    time : ndarray, shape (N,), optional
        Times of the samples, s; only used to name the time in error messages.
    limits : ConditionLimits
        When to warn about, and when to refuse, a pose near a singularity.
    yaw : ndarray, shape (N,), optional
        Rotation of the platform about ``axis`` through G from its central
        orientation, rad (only meaningful about a free axis of the platform,
        :func:`upu3.mobility.permanent_free_axis`).
    axis : ndarray, shape (3,), optional
        Unit axis of that rotation, frame 0; default +z0.

    Raises
    ------
    UnreachablePoseError
        If a slider would leave its cylinder (``0 <= lambda32 <= l2``).
    SingularPoseError
        If a leg lies along the first axis of its base joint (gimbal lock), the
        legs' directions are coplanar (parallel singularity), or their
        constraint couples nearly so (constraint singularity), beyond
        ``limits.error``.

    Warns
    -----
    NearSingularWarning
        Beyond ``limits.warning``.
    """
    position = as_samples(position, "position")
    offset = platform_offsets(manipulator, position.shape[0], yaw, axis)
    leg_vector = position[:, None, :] + offset - manipulator.base_joints  # A1A4 = G + GA4 - A1
    # In the frame of the cross at phi10 = 0 (eq. 2: p10 = rot(z, phi10) a_delta theta3 a_alpha
    # for vertical axes), the leg is (rho cos phi10, rho sin phi10, z); in frame 1, eq. (2)
    # makes it |A1A4| (cos(beta + phi21), 0, -sin(beta + phi21)).
    leg_in_cross = apply(manipulator.base_joint_frames[None], leg_vector)
    rho = np.hypot(leg_in_cross[..., 0], leg_in_cross[..., 1])
    length = np.linalg.norm(leg_vector, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        gimbal = length / rho  # 1 / sin(angle between the leg and its base axis)
    _check_condition(
        gimbal,
        limits,
        time,
        lambda i, leg, value: (
            f"position[{i}] = {position[i].tolist()!r} at {_where(i, time)}: "
            f"leg {LEG_NAMES[leg]} lies {'along' if not np.isfinite(value) else 'close to'} the "
            f"first axis of its base joint (universal joint near gimbal lock, condition number "
            f"{value:.3g}"
        ),
    )
    cross_angle = np.arctan2(leg_in_cross[..., 1], leg_in_cross[..., 0])  # phi10
    cylinder_angle = np.arctan2(-leg_in_cross[..., 2], rho) - manipulator.cylinder_offsets
    slider_position = length - manipulator.piston_length  # lambda32 = |A1A4| - l3
    for bad, rule in (
        (slider_position < 0.0, "below 0 (the piston would pass the base joint)"),
        (
            slider_position > manipulator.cylinder_length,
            f"above cylinder_length = {manipulator.cylinder_length!r} m "
            "(the piston would leave its cylinder)",
        ),
    ):
        if np.any(bad):
            i, leg = np.argwhere(bad)[0]
            raise UnreachablePoseError(
                f"position[{i}] = {position[i].tolist()!r} at {_where(i, time)}: leg "
                f"{LEG_NAMES[leg]} cannot reach it, slider position lambda32 = "
                f"{float(slider_position[i, leg])!r} m is {rule}"
            )
    actuation = actuation_condition(leg_vector / length[..., None])
    _check_condition(
        actuation[:, None],
        limits,
        time,
        lambda i, leg, value: (
            f"position[{i}] = {position[i].tolist()!r} at {_where(i, time)}: "
            f"the legs' directions are {'nearly ' if np.isfinite(value) else ''}coplanar "
            f"(parallel singularity, condition number of the actuation matrix {value:.3g}"
        ),
    )
    p10 = rot_z(cross_angle) @ manipulator.base_joint_frames[None]
    p21 = rot_z(cylinder_angle) @ manipulator.cylinder_frame_offsets
    p20 = p21 @ p10
    p30 = P32 @ p20
    constraint = constraint_condition(_couples(p10, p20))
    _check_condition(
        constraint[:, None],
        limits,
        time,
        lambda i, leg, value: (
            f"position[{i}] = {position[i].tolist()!r} at {_where(i, time)}: the legs' "
            f"constraint couples are nearly coplanar, so the joints hold the platform's "
            f"orientation only with couples about {value:.3g} times the moment they resist "
            f"(constraint singularity; couples coplanar to a relative {FREE_TOLERANCE:.0e} "
            f"leave the rotation free, to be held from outside; condition number {value:.3g}"
        ),
    )
    return Configuration(
        platform_position=position,
        joint_position=np.stack([cross_angle, cylinder_angle, slider_position], -1),
        p10=p10,
        p21=p21,
        p20=p20,
        p30=p30,
        leg_vector=leg_vector,
        platform_offset=offset,
    )


def rotate_about(axis: np.ndarray, angle: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Rodrigues' rotation of ``vectors`` (N, ..., 3) by ``angle`` (N,) about the unit
    ``axis`` (3,): ``v cos + (a x v) sin + a (a . v)(1 - cos)``."""
    shape = (-1,) + (1,) * (vectors.ndim - 1)
    c, s = np.cos(angle).reshape(shape), np.sin(angle).reshape(shape)
    along = np.einsum("...j,j->...", vectors, axis)[..., None] * axis
    return vectors * c + np.cross(axis, vectors) * s + along * (1.0 - c)


def platform_offsets(
    manipulator: Manipulator, n: int, yaw: np.ndarray | None, axis: np.ndarray | None = None
) -> np.ndarray:
    """``A4 - G`` of each leg, turned by ``yaw`` (N,) about the unit ``axis`` (3,) through G
    (default +z0) when given; (N, 3, 3), m."""
    offsets = np.broadcast_to(manipulator.platform_joint_offsets, (n, 3, 3))
    if yaw is None:
        return offsets
    return rotate_about(Z0 if axis is None else axis, yaw, offsets)


def _couples(p10: np.ndarray, p20: np.ndarray) -> np.ndarray:
    return np.cross(p10[..., 2, :], p20[..., 2, :])  # z1 x z2


def constraint_couples(configuration: Configuration) -> np.ndarray:
    """Unit direction ``c_i = z1 x z2`` of each leg's constraint couple, frame 0; (N, 3, 3).

    The couple is normal to both axes of the leg's universal joints (the
    platform joint's axes are parallel to the base joint's)."""
    return _couples(configuration.p10, configuration.p20)


def _couple_svd(couples: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    _, singular_values, vt = np.linalg.svd(couples)
    free = singular_values < FREE_TOLERANCE * singular_values[:, :1]
    return singular_values, vt, free


def free_rotations(couples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The platform's free rotations: unit axes normal to every constraint couple.

    The one definition of "free" of the library: the platform can turn about a
    direction when the couples' singular value along it is zero to round-off
    (below ``FREE_TOLERANCE`` times the largest). With all base axes parallel
    (vertical, as in the paper, or tilted together) every couple is normal to
    that common axis at every pose; elsewhere a free rotation appears only at
    an isolated constraint singularity.

    Parameters
    ----------
    couples : ndarray, shape (N, 3, 3)
        Unit couple direction of each leg (:func:`constraint_couples`).

    Returns
    -------
    directions : ndarray, shape (N, 3, 3)
        Right singular vectors of the couples, ``[sample, k, component]``, by
        decreasing singular value (the free ones last).
    free : ndarray of bool, shape (N, 3)
        Whether direction k is free.
    """
    _, directions, free = _couple_svd(couples)
    return directions, free


def constraint_condition(couples: np.ndarray) -> np.ndarray:
    """Condition number of the constraint couples, (N,): the largest singular value over the
    smallest one that is not free (:func:`free_rotations`).

    It bounds how much larger than the moment they resist the couples must be.
    For vertical base axes (one free rotation) it is that of the two horizontal
    couples, about 1; for base axes tilted by ``eps`` rad apart it is of order
    ``1 / eps``: a constraint singularity, infinite when the couples degenerate
    at a pose that is not free by construction.

    Parameters
    ----------
    couples : ndarray, shape (N, 3, 3)
        Unit couple direction of each leg.
    """
    singular_values, _, free = _couple_svd(couples)
    held = np.where(free, np.inf, singular_values).min(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        condition = singular_values[:, 0] / held
    return np.where(np.isfinite(condition), condition, np.inf)


def actuation_condition(leg_unit_vectors: np.ndarray) -> np.ndarray:
    """2-norm condition number of the actuation matrix, whose rows are the legs' unit
    vectors; shape (N,), infinite at a parallel singularity.

    The library's one test for parallel singularities: :func:`inverse_kinematics`
    checks it against the caller's :class:`ConditionLimits` for every method.

    Parameters
    ----------
    leg_unit_vectors : ndarray, shape (N, 3, 3)
        ``[sample, leg, component]``, frame 0.
    """
    singular_values = np.linalg.svd(leg_unit_vectors, compute_uv=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        condition = singular_values[:, 0] / singular_values[:, -1]
    return np.where(np.isfinite(condition), condition, np.inf)


def _check_condition(condition: np.ndarray, limits: ConditionLimits, time, describe) -> None:
    """Raise beyond ``limits.error``, warn beyond ``limits.warning``; ``condition`` (N, k)."""
    for limit, action in ((limits.error, "error"), (limits.warning, "warning")):
        beyond = ~(condition <= limit)  # nan counts as beyond
        if not np.any(beyond):
            continue
        i, leg = np.argwhere(beyond)[0]
        text = describe(int(i), int(leg), float(condition[i, leg]))
        if action == "error":
            raise SingularPoseError(f"{text}, limit {limit:.3g})")
        count = int(np.count_nonzero(np.any(beyond, axis=1)))
        warnings.warn(
            NearSingularWarning(f"{text} > {limit:.3g}; {count} sample(s) beyond the limit)"),
            stacklevel=3,
        )
        return


def leg_end_points(manipulator: Manipulator, configuration: Configuration) -> np.ndarray:
    """A4 of each leg reached through its joints, ``A1 + p20^T (r32 + p32^T r43)``; (N, 3, 3), m."""
    r32 = configuration.slider_position[..., None] * U1  # frame 2
    r43 = manipulator.piston_length * U3  # frame 3
    in_frame2 = r32 + apply_transpose(P32, r43)
    return manipulator.base_joints + apply_transpose(configuration.p20, in_frame2)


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
    turning = np.cross(axis, configuration.platform_offset)  # a x rho
    point_velocity = point_velocity + yaw_rate[:, None, None] * turning
    point_acceleration = (
        point_acceleration
        + yaw_acceleration[:, None, None] * turning
        + yaw_rate[:, None, None] ** 2 * np.cross(axis, turning)
    )
    return point_velocity, point_acceleration


def _joint_to_platform_in_frame2(
    manipulator: Manipulator, configuration: Configuration
) -> np.ndarray:
    """``r32 + p32^T r43``: A2A4 in frame 2, m; shape (N, 3, 3)."""
    r32 = configuration.slider_position[..., None] * U1
    return r32 + apply_transpose(P32, manipulator.piston_length * U3)


def connectivity_matrix(manipulator: Manipulator, configuration: Configuration) -> np.ndarray:
    """``[Q_i]`` of eq. (6), frame 0; shape (N, 3, 3, 3): sample, leg, row j, column.

    Columns: ``p10^T u3~ p21^T {r32 + p32^T r43}`` (rotation about z1),
    ``p20^T u3~ {r32 + p32^T r43}`` (rotation about z2) and ``p20^T u1``
    (the leg axis).
    """
    d2 = _joint_to_platform_in_frame2(manipulator, configuration)
    d1 = apply_transpose(configuration.p21, d2)
    column1 = apply_transpose(configuration.p10, _cross_u3(d1))
    column2 = apply_transpose(configuration.p20, _cross_u3(d2))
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
    manipulator: Manipulator,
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
    d2 = _joint_to_platform_in_frame2(manipulator, configuration)
    d1 = apply_transpose(p21, d2)
    x2_1 = apply_transpose(p21, np.broadcast_to(U1, d2.shape))  # p21^T u1
    quadratic = (
        omega10**2 * apply_transpose(p10, _cross_u3(_cross_u3(d1)))
        + omega21**2 * apply_transpose(p20, _cross_u3(_cross_u3(d2)))
        + 2.0
        * omega10
        * omega21
        * apply_transpose(p10, _cross_u3(apply_transpose(p21, _cross_u3(d2))))
        + 2.0 * omega10 * v32 * apply_transpose(p10, _cross_u3(x2_1))
        + 2.0 * omega21 * v32 * apply_transpose(p20, _cross_u3(np.broadcast_to(U1, d2.shape)))
    )  # [dQ_i/dt] V_i, eq. (11)
    point = acceleration[:, None, :] if acceleration.ndim == 2 else acceleration
    s_column = point - quadratic  # S_i, eq. (11)
    return np.einsum("nlij,nlj->nli", q_inverse, s_column)


def actuation_jacobian(q_inverse: np.ndarray) -> np.ndarray:
    """Matrix mapping the velocity of G to the slider velocities: row i is the third row
    of ``[Q_i]^-1`` (the unit vector of leg i); shape (N, 3, 3)."""
    return q_inverse[..., 2, :]


@dataclass(frozen=True)
class VirtualVelocities:
    """The three virtual motions of eq. (8), one per actuator.

    Attributes
    ----------
    platform : ndarray, shape (N, 3, 3)
        ``[sample, motion a/b/c, component]``: virtual velocity of G, m/s per (m/s of slider).
    joint : ndarray, shape (N, 3, 3, 3)
        ``[sample, motion, leg, joint]``: virtual ``(omega10, omega21, v32)`` of every leg;
        ``joint[:, a, i, 2]`` is 1 for ``i == a`` and 0 otherwise (eq. 8).
    """

    platform: np.ndarray
    joint: np.ndarray


def virtual_velocities(q_inverse: np.ndarray, time: np.ndarray | None = None) -> VirtualVelocities:
    """Virtual velocities of eq. (8), from the connectivity conditions (5).

    The pose's distance from a parallel singularity is checked once, by
    :func:`inverse_kinematics` against the caller's :class:`ConditionLimits`
    (:func:`actuation_condition`); here only an actuation matrix that cannot be
    inverted at all is refused.

    Parameters
    ----------
    q_inverse : ndarray, shape (N, 3, 3, 3)
        ``[Q_i]^-1``.
    time : ndarray, shape (N,), optional
        Times of the samples, s, for the error message.

    Raises
    ------
    SingularPoseError
        If the actuation matrix is exactly singular (possible only when the
        limits allow any condition number).
    """
    jacobian = actuation_jacobian(q_inverse)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        try:
            inverse = np.linalg.inv(jacobian)
        except np.linalg.LinAlgError:
            inverse = np.full_like(jacobian, np.nan)
    bad = ~np.all(np.isfinite(inverse), axis=(-2, -1))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise SingularPoseError(
            f"{_where(i, time)}: parallel singularity, the actuation matrix cannot be inverted"
        )
    # Column a of J^-1 is the velocity of G when slider a moves at unit speed alone.
    platform = np.swapaxes(inverse, -1, -2)  # [sample, motion, component]
    joint = np.einsum("nlij,naj->nali", q_inverse, platform)  # eq. (5) for each motion
    return VirtualVelocities(platform=platform, joint=joint)


@dataclass(frozen=True)
class Kinematics:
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
    manipulator: Manipulator,
    position: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    time: np.ndarray | None = None,
    limits: ConditionLimits = DEFAULT_LIMITS,
    yaw: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    axis: np.ndarray | None = None,
) -> Kinematics:
    """Inverse kinematics, then eqs. (5)-(7) and (9)-(11), for arrays of shape (N, 3).

    ``yaw = (angle, rate, acceleration)`` (each (N,); rad, rad/s, rad/s^2) turns the
    platform about the unit ``axis`` (3,) through G (default +z0), for base axes that
    let it (forward dynamics, about :func:`upu3.mobility.permanent_free_axis`).
    """
    angle, rate, turn = (None, None, None) if yaw is None else yaw
    configuration = inverse_kinematics(manipulator, position, time, limits, angle, axis)
    n = configuration.platform_position.shape[0]
    velocity = as_samples(velocity, "velocity")
    acceleration = as_samples(acceleration, "acceleration")
    for name, array in (("velocity", velocity), ("acceleration", acceleration)):
        if array.shape[0] != n:
            raise MotionError(f"{name}: shape {array.shape} does not match position shape ({n}, 3)")
    q_matrix = connectivity_matrix(manipulator, configuration)
    q_inverse = np.linalg.inv(q_matrix)  # regular away from gimbal lock (checked above)
    point_velocity, point_acceleration = platform_point_motion(
        configuration, velocity, acceleration, rate, turn, axis
    )
    joint_velocity = joint_velocities(q_inverse, point_velocity)
    joint_acceleration = joint_accelerations(
        manipulator, configuration, q_inverse, joint_velocity, point_acceleration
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
