"""Inverse kinematics in closed form (eqs. 1-4) and the rotation chain of eq. (2).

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

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..arrays import as_samples
from ..conditioning import (
    DEFAULT_LIMITS,
    FREE_TOLERANCE,
    ConditionLimits,
    SampleText,
    actuation_condition,
    check_condition,
    constraint_condition,
    sample_data,
)
from ..errors import UnreachablePoseError, at_sample, sample_number, show_time
from ..model.constants import Model, as_model
from ..model.manipulator import Manipulator  # at run time: typing.get_type_hints resolves it
from ..model.paper import LEG_NAMES
from ..spatial import P32, U1, U3, Z0, apply, apply_transpose, cross, rot_z, rotate_about
from ..views import Viewed


def sample_text(index: int, time: np.ndarray | None) -> str:
    """``"t = 1.5 s (sample 12)"`` for sample ``index`` of the arrays being computed,
    numbered in the whole run (:func:`~upu3.errors.sample_number`)."""
    if time is None:
        return f"sample {sample_number(index)}"
    return f"t = {show_time(time[index])} s (sample {sample_number(index)})"


def _pose_text(index: int, position: np.ndarray, time: np.ndarray | None) -> str:
    """``"position[12] = [x, y, z] at t = 1.5 s (sample 12)"``, numbered in the whole run."""
    shown = position[index].tolist()
    return f"position[{sample_number(index)}] = {shown!r} at {sample_text(index, time)}"


@dataclass(frozen=True, repr=False)
class Configuration(Viewed):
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


def _slider_rule(model: Model, below: bool) -> str:
    """The rule a slider position breaks: below 0, or (``below=False``) above ``l2``."""
    if below:
        return "below 0 (the piston would pass the base joint)"
    return (
        f"above cylinder_length = {model.cylinder_length!r} m (the piston would leave its cylinder)"
    )


def slider_outside_cylinder(model: Model, sliders: np.ndarray) -> tuple[int, int, str] | None:
    """The first sample and leg whose slider position (``sliders`` (N, 3), m) the
    mechanism cannot take (below 0, or beyond the cylinder ``l2``), with the rule it
    breaks; None when every one lies in ``[0, l2]``."""
    for bad, below in ((sliders < 0.0, True), (sliders > model.cylinder_length, False)):
        if np.any(bad):
            i, leg = np.argwhere(bad)[0]
            return int(i), int(leg), _slider_rule(model, below)
    return None


def slider_message(
    manipulator: Manipulator | Model,
    position: np.ndarray,
    i: int,
    leg: int,
    value: float,
    time: np.ndarray | None,
) -> str:
    """The error about leg ``leg`` at sample ``i`` of ``position`` (N, 3), m, whose slider
    position ``value`` (``lambda32``, m) lies below 0 or above ``l2``: the words of
    :class:`~upu3.errors.UnreachablePoseError` from :func:`inverse_kinematics`."""
    rule = _slider_rule(as_model(manipulator), value < 0.0)
    return (
        f"{_pose_text(i, position, time)}: leg {LEG_NAMES[leg]} cannot reach it, slider "
        f"position lambda32 = {float(value)!r} m is {rule}"
    )


def slider_data(
    manipulator: Manipulator | Model, i: int, leg: int, value: float, time: np.ndarray | None
) -> dict:
    """The data of the error of :func:`slider_message`: the pose, the slider position
    ``value`` (m) and the bound it is beyond (0, or the cylinder's length ``l2``, m)."""
    bound = 0.0 if value < 0.0 else float(as_model(manipulator).cylinder_length)
    return {"parameter": "position", "value": value, "limit": bound, **at_sample(i, time, leg)}


def inverse_kinematics(
    manipulator: Manipulator | Model,
    position: ArrayLike,
    times: ArrayLike | None = None,
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
    yaw: ArrayLike | None = None,
    axis: ArrayLike | None = None,
) -> Configuration:
    """Joint variables ``phi10, phi21, lambda32`` of every leg, in closed form (eqs. 1-4).

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism.
    position : array_like, shape (N, 3)
        Position of G in frame 0, m. The platform keeps the orientation of
        the central configuration.
    times : ndarray, shape (N,), optional
        Times of the samples, s; only used to name the times in error messages.
    condition_limits : ConditionLimits
        When to warn about, and when to refuse, a pose near a singularity.
    yaw : array_like, shape (N,), optional
        Rotation of the platform about ``axis`` through G from its central
        orientation, rad (only meaningful about a free axis of the platform,
        :func:`upu3.kinematics.constraints.permanent_free_axis`).
    axis : array_like, shape (3,), optional
        Unit axis of that rotation, frame 0; default +z0.

    Raises
    ------
    UnreachablePoseError
        If a slider would leave its cylinder (``0 <= lambda32 <= l2``).
    SingularPoseError
        If a leg lies along the first axis of its base joint (gimbal lock), the
        legs' directions are coplanar (parallel singularity), or their
        constraint couples nearly so (constraint singularity), beyond
        ``condition_limits.error``.

    Warns
    -----
    NearSingularWarning
        Beyond ``condition_limits.warning``.
    """
    model = as_model(manipulator)
    position = as_samples(position, "position")
    offset = platform_offsets(model, position.shape[0], yaw, axis)
    leg_vector = position[:, None, :] + offset - model.base_joints  # A1A4 = G + GA4 - A1
    cross_angle, cylinder_angle, rho = _leg_angles(model, leg_vector)
    length = np.linalg.norm(leg_vector, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        gimbal = length / rho  # 1 / sin(angle between the leg and its base axis)
    check_condition(
        gimbal,
        condition_limits,
        times,
        lambda i, leg, value: gimbal_message(position, i, leg, value, times),
        legs=True,
    )
    slider_position = length - model.piston_length  # lambda32 = |A1A4| - l3
    outside = slider_outside_cylinder(model, slider_position)
    if outside is not None:
        i, leg, _ = outside
        value = float(slider_position[i, leg])
        raise UnreachablePoseError(
            slider_message(model, position, i, leg, value, times),
            **slider_data(model, i, leg, value, times),
        )
    actuation = actuation_condition(leg_vector / length[..., None])
    check_condition(
        actuation[:, None],
        condition_limits,
        times,
        lambda i, leg, value: actuation_message(position, i, value, times),
    )
    p10, p21, p20, p30 = leg_rotations(model, cross_angle, cylinder_angle)
    constraint = constraint_condition(_couples(p10, p20))
    check_condition(
        constraint[:, None],
        condition_limits,
        times,
        lambda i, leg, value: constraint_message(position, i, value, times),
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


def _leg_angles(model: Model, leg_vector: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``phi10``, ``phi21`` (rad) of each leg from its vector ``A1A4`` (N, 3, 3), and the
    leg's distance ``rho`` from the first axis of its base joint (m); each (N, 3)."""
    # In the frame of the cross at phi10 = 0 (eq. 2: p10 = rot(z, phi10) a_delta theta3 a_alpha
    # for vertical axes), the leg is (rho cos phi10, rho sin phi10, z); in frame 1, eq. (2)
    # makes it |A1A4| (cos(beta + phi21), 0, -sin(beta + phi21)).
    leg_in_cross = apply(model.base_joint_frames[None], leg_vector)
    rho = np.hypot(leg_in_cross[..., 0], leg_in_cross[..., 1])
    cross_angle = np.arctan2(leg_in_cross[..., 1], leg_in_cross[..., 0])  # phi10
    cylinder_angle = np.arctan2(-leg_in_cross[..., 2], rho) - model.cylinder_offsets
    return cross_angle, cylinder_angle, rho


def universal_joint_angles(
    manipulator: Manipulator | Model,
    position: np.ndarray,
    yaw: np.ndarray | None = None,
    axis: np.ndarray | None = None,
) -> np.ndarray:
    """The base universal joints' angles ``phi10, phi21`` of every leg at N platform
    positions, as :func:`inverse_kinematics` computes them (eqs. 2-3), without its checks
    of reach and conditioning (for poses already known to be assembled: forward
    kinematics, forward dynamics).

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism.
    position : array_like, shape (N, 3)
        G in frame 0, m.
    yaw, axis : optional
        The platform's rotation about ``axis`` through G, rad (as :func:`inverse_kinematics`).

    Returns
    -------
    ndarray, shape (N, 3, 2)
        ``[sample, leg, (phi10, phi21)]``, rad.
    """
    model = as_model(manipulator)
    position = as_samples(position, "position")
    offset = platform_offsets(model, position.shape[0], yaw, axis)
    cross_angle, cylinder_angle, _ = _leg_angles(
        model, position[:, None, :] + offset - model.base_joints
    )
    return np.stack([cross_angle, cylinder_angle], -1)


def gimbal_message(
    position: np.ndarray, i: int, leg: int, value: float, time: np.ndarray | None
) -> str:
    """Start of the error or warning about leg ``leg`` near gimbal lock at sample ``i``."""
    return SampleText(
        f"{_pose_text(i, position, time)}: "
        f"leg {LEG_NAMES[leg]} lies {'along' if not np.isfinite(value) else 'close to'} the "
        f"first axis of its base joint (universal joint near gimbal lock, condition number "
        f"{value:.3g}",
        "gimbal",
        **sample_data(position, i, time, value, LEG_NAMES[leg]),
    )


def actuation_message(position: np.ndarray, i: int, value: float, time: np.ndarray | None) -> str:
    """Start of the error or warning about a parallel singularity at sample ``i``."""
    return SampleText(
        f"{_pose_text(i, position, time)}: "
        f"the legs' directions are {'nearly ' if np.isfinite(value) else ''}coplanar "
        f"(parallel singularity, condition number of the actuation matrix {value:.3g}",
        "actuation",
        **sample_data(position, i, time, value),
    )


def constraint_message(position: np.ndarray, i: int, value: float, time: np.ndarray | None) -> str:
    """Start of the error or warning about a constraint singularity at sample ``i``."""
    return SampleText(
        f"{_pose_text(i, position, time)}: the legs' "
        f"constraint couples are nearly coplanar, so the joints hold the platform's "
        f"orientation only with couples about {value:.3g} times the moment they resist "
        f"(constraint singularity; couples coplanar to a relative {FREE_TOLERANCE:.0e} "
        f"leave the rotation free, to be held from outside; condition number {value:.3g}",
        "constraint",
        **sample_data(position, i, time, value),
    )


def platform_offsets(
    model: Model, n: int, yaw: np.ndarray | None, axis: np.ndarray | None = None
) -> np.ndarray:
    """``A4 - G`` of each leg, turned by ``yaw`` (N,) about the unit ``axis`` (3,) through G
    (default +z0) when given; (N, 3, 3), m."""
    offsets = np.broadcast_to(model.platform_joint_offsets, (n, 3, 3))
    if yaw is None:
        return offsets
    return rotate_about(Z0 if axis is None else axis, yaw, offsets)


def leg_rotations(
    model: Model, cross_angle: np.ndarray, cylinder_angle: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rotation chain of every leg, eq. (2): ``p10, p21, p20 = p21 p10, p30 = p32 p20``.

    Parameters
    ----------
    cross_angle, cylinder_angle : ndarray, shape (N, 3)
        ``phi10`` and ``phi21`` of each leg, rad.

    Returns
    -------
    p10, p21, p20, p30 : ndarray, shape (N, 3, 3, 3)
    """
    p10 = rot_z(cross_angle) @ model.base_joint_frames[None]  # rot(z, phi10) a_delta theta3 a_alpha
    p21 = rot_z(cylinder_angle) @ model.cylinder_frame_offsets  # rot(z, phi21) a_beta theta1^T
    p20 = p21 @ p10
    return p10, p21, p20, P32 @ p20


def leg_vector_in_frame2(model: Model, configuration: Configuration) -> np.ndarray:
    """``A2A4 = r32 + p32^T r43`` in frame 2 (eq. 6), m; shape (N, 3, 3)."""
    r32 = configuration.slider_position[..., None] * U1
    return r32 + apply_transpose(P32, model.piston_length * U3)


def leg_end_points(manipulator: Manipulator | Model, configuration: Configuration) -> np.ndarray:
    """A4 of each leg reached through its joints, ``A1 + p20^T A2A4``; (N, 3, 3), m."""
    model = as_model(manipulator)
    return model.base_joints + apply_transpose(
        configuration.p20, leg_vector_in_frame2(model, configuration)
    )


def _couples(p10: np.ndarray, p20: np.ndarray) -> np.ndarray:
    return cross(p10[..., 2, :], p20[..., 2, :])  # z1 x z2


def constraint_couples(configuration: Configuration) -> np.ndarray:
    """Unit direction ``c_i = z1 x z2`` of each leg's constraint couple, frame 0; (N, 3, 3).

    The couple is normal to both axes of the leg's universal joints (the
    platform joint's axes are parallel to the base joint's)."""
    return _couples(configuration.p10, configuration.p20)
