"""Forward kinematics in closed form, and the Jacobians between G and the sliders.

The platform only translates, so ``A4_i = G + o_i`` with the constant platform offset ``o_i
= A4_i - G`` of the central configuration (docs/theory.md, "Frames and geometry"), and the
length of leg i is ``|A1_i A4_i| = lambda32_i + l3`` (eq. 1, the slider ``lambda32`` plus
the piston). G is therefore on the sphere of radius ``lambda32_i + l3`` about ``c_i = A1_i -
o_i``, for each leg: the intersection of three spheres, two points mirrored in the plane of
the centres (the base plane ``z0 = 0``, since both the base joints and the platform offsets
lie in planes normal to z0). "below" is the one on the +z0 side, below the base, as in the
paper; "above" its mirror image.

Differentiating ``lambda32_i = |G + o_i - A1_i| - l3`` gives ``d lambda32_i / d G =
u_i``, the unit vector of leg i from A1 to A4: the actuation matrix whose condition
number :func:`~upu3.conditioning.actuation_condition` watches (parallel singularity).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from ..arrays import as_samples
from ..conditioning import (
    DEFAULT_LIMITS,
    ConditionLimits,
    SampleText,
    actuation_condition,
    check_condition,
    frobenius_invariants,
    sample_data,
)
from ..errors import (
    LimitError,
    LimitWarning,
    MotionError,
    UnreachablePoseError,
    at_sample,
    sample_number,
    show,
)
from ..model.constants import Model, as_model
from ..model.manipulator import Manipulator  # at run time: typing.get_type_hints resolves it
from ..model.paper import LEG_NAMES
from ..spatial import cross
from ..views import Viewed
from .inverse import slider_outside_cylinder, universal_joint_angles
from .limits import first_violation, joint_limit_text, limit_data

ASSEMBLY_MODES = ("below", "above")


@dataclass(frozen=True, repr=False)
class KinematicJacobian(Viewed):
    """The Jacobians between the platform position and the slider positions at N poses
    (result of :func:`kinematic_jacobian`).

    Attributes
    ----------
    position : ndarray, shape (N, 3)
        G in frame 0, m.
    d_slider_d_position : ndarray, shape (N, 3, 3)
        ``d lambda32_i / d G_j``, dimensionless: row i is the unit vector of leg i
        (A1 to A4), frame 0. Slider velocities are ``d_slider_d_position @ v_G``.
    d_position_d_slider : ndarray, shape (N, 3, 3)
        ``d G_j / d lambda32_i``, dimensionless: the inverse of the former, so that
        ``v_G = d_position_d_slider @ slider velocities``.
    condition : ndarray, shape (N,)
        Frobenius condition number of ``d_slider_d_position``
        (:func:`~upu3.conditioning.actuation_condition`); infinite where the legs are
        coplanar.
    """

    position: np.ndarray
    d_slider_d_position: np.ndarray
    d_position_d_slider: np.ndarray
    condition: np.ndarray


def _sphere_centres(model: Model) -> np.ndarray:
    """``c_i = A1_i - o_i``: G is at distance ``lambda32_i + l3`` from each; (3, 3), m."""
    return model.base_joints - model.platform_joint_offsets


def _slider_text(index: int, sliders: np.ndarray) -> str:
    """``sliders[2] = [0.3, 0.31, 0.29]``: sample ``index`` of the sliders, numbered in
    the whole run."""
    return f"sliders[{sample_number(index)}] = {show(sliders[index].tolist(), 200)}"


def forward_kinematics(
    manipulator: Manipulator | Model,
    sliders: ArrayLike,
    assembly: Literal["below", "above"] = "below",
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
    allow_limits: bool = False,
) -> np.ndarray:
    """The platform centre G from the three slider positions, in closed form.

    G is the intersection of the spheres of radius ``lambda32_i + l3`` about
    ``A1_i - (A4_i - G)`` (eq. 1 and docs/theory.md): two linear equations (differences of
    the spheres' equations) fix G's projection on the plane of the centres, the first
    sphere its distance from that plane. The platform keeps its central orientation.

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism.
    sliders : array_like, shape (N, 3)
        ``lambda32`` of legs A, B, C per sample (as ``Configuration.slider_position``,
        or ``InverseDynamicsResult.joint_position[..., 2]``), m; a single (3,) sample is
        N = 1.
    assembly : {"below", "above"}
        The assembly mode: ``"below"`` the base plane (``z > 0``, z0 pointing down, the
        paper's), or its mirror image ``"above"`` it (``z < 0``).
    condition_limits : ConditionLimits
        When to warn about, and when to refuse, a pose whose legs are nearly coplanar
        (where the two assembly modes meet; the condition number of
        :class:`KinematicJacobian`).
    allow_limits : bool
        A pose beyond the manipulator's joint limits (``[limits]``: a slider beyond the
        stroke, within ``[0, l2]``; a universal-joint angle of the assembled pose beyond
        its range) gives a :class:`~upu3.errors.LimitWarning` instead of a
        :class:`~upu3.errors.LimitError`, as every solve.

    Returns
    -------
    position : ndarray, shape (N, 3)
        G in frame 0, m.

    Raises
    ------
    MotionError
        ``sliders`` is not (N, 3) finite numbers, or ``assembly`` is not a mode.
    UnreachablePoseError
        A slider is outside its cylinder (``0 <= lambda32 <= l2``: the physical reach), or
        the three spheres do not meet (no platform position has these leg lengths); the
        message names the sample's index and its sliders.
    LimitError
        A slider within its cylinder is beyond the manipulator's stroke limits, or a
        universal-joint angle of the pose found is beyond its ``[limits]`` range (the
        first such sample and leg named, with the value and the limit), unless
        ``allow_limits``.
    SingularPoseError
        The legs are coplanar (condition number beyond ``condition_limits.error``).

    Warns
    -----
    NearSingularWarning
        Beyond ``condition_limits.warning``.
    LimitWarning
        With ``allow_limits``, for sliders beyond the stroke limits and for angles beyond
        theirs (each: the first named, and how many samples).
    """
    model = as_model(manipulator)
    if assembly not in ASSEMBLY_MODES:
        raise MotionError(
            f"assembly = {show(assembly)}: must be one of {', '.join(ASSEMBLY_MODES)}"
        )
    sliders = as_samples(sliders, "sliders")
    outside = slider_outside_cylinder(model, sliders)
    if outside is not None:
        i, leg, rule = outside
        value = float(sliders[i, leg])
        raise UnreachablePoseError(
            f"{_slider_text(i, sliders)}: leg {LEG_NAMES[leg]} slider position "
            f"lambda32 = {value!r} m is {rule}",
            parameter="sliders", value=value,
            limit=0.0 if value < 0.0 else float(model.cylinder_length), **at_sample(i, None, leg),
        )  # fmt: skip
    _check_stroke(model, sliders, allow_limits)
    centres = _sphere_centres(model)
    radius2 = (sliders + model.piston_length) ** 2  # |A1A4|^2 = (lambda32 + l3)^2, eq. (1)
    edges = centres[1:] - centres[0]  # e1 = c_B - c_A, e2 = c_C - c_A
    normal = cross(edges[0], edges[1])
    normal = normal / np.linalg.norm(normal)
    if normal[2] < 0.0:
        normal = -normal  # towards +z0: below the base
    # |G - c_A|^2 - |G - c_k|^2 = R_A^2 - R_k^2 gives (G - c_A) . e = (R_A^2 - R_k^2 + |e|^2) / 2
    # for e = c_k - c_A; with G - c_A = a e1 + b e2 + t n, a Gram system for (a, b).
    gram = edges @ edges.T
    right = 0.5 * (radius2[:, :1] - radius2[:, 1:] + np.einsum("kj,kj->k", edges, edges))
    in_plane = np.linalg.solve(gram, right.T).T @ edges  # (N, 3): a e1 + b e2
    height2 = radius2[:, 0] - np.einsum("nj,nj->n", in_plane, in_plane)
    if np.any(~(height2 >= 0.0)):
        i = int(np.flatnonzero(~(height2 >= 0.0))[0])
        lengths = (sliders[i] + model.piston_length).tolist()
        raise UnreachablePoseError(
            f"{_slider_text(i, sliders)}: no platform position has these leg lengths "
            f"|A1A4| = lambda32 + l3 = {show(lengths, 200)} m: the three spheres of those radii "
            f"about A1 - (A4 - G) do not meet (the squared distance of G from the base plane "
            f"would be {float(height2[i])!r} m^2 < 0)",
            parameter="sliders", value=float(height2[i]), limit=0.0, **at_sample(i),
        )  # fmt: skip
    side = 1.0 if assembly == "below" else -1.0
    position = centres[0] + in_plane + (side * np.sqrt(height2))[:, None] * normal
    legs = position[:, None, :] - centres  # A4 - A1 = G + o - A1
    condition = actuation_condition(legs / np.linalg.norm(legs, axis=-1, keepdims=True))
    check_condition(
        condition[:, None],
        condition_limits,
        None,
        lambda i, leg, value: _coplanar_message(sliders, i, value),
    )
    position = position + 0.0  # no negative zeros
    _check_angles(model, sliders, position, allow_limits)
    return position


def _check_stroke(model: Model, sliders: np.ndarray, allow: bool) -> None:
    """Refuse (or, when ``allow``, warn about) the first slider beyond ``[limits] stroke``."""
    low, high = (float(v) for v in model.joint_limits.stroke)
    beyond = (sliders < low) | (sliders > high)
    if not np.any(beyond):
        return
    i, leg = np.argwhere(beyond)[0]
    value = float(sliders[i, leg])
    side, bound = ("min", low) if value < low else ("max", high)
    text = (
        f"{_slider_text(i, sliders)}: leg {LEG_NAMES[leg]} slider position lambda32 = "
        f"{value!r} m is beyond the stroke limit {side} = {bound!r} m "
        f"(limits.stroke = [{low!r}, {high!r}])"
    )
    if not allow:
        raise LimitError(
            text, parameter="limits.stroke", value=value, limit=(low, high),
            **at_sample(int(i), None, int(leg)),
        )  # fmt: skip
    count = int(np.count_nonzero(np.any(beyond, axis=1)))
    warnings.warn(
        LimitWarning(f"{text}; {count} sample(s) beyond the joint limits (allowed)"), stacklevel=3
    )


def _check_angles(model: Model, sliders: np.ndarray, position: np.ndarray, allow: bool) -> None:
    """Refuse (or, when ``allow``, warn about) the first pose whose universal-joint angles
    (those inverse kinematics gives at ``position``) are beyond ``[limits]``."""
    joint_limits = model.joint_limits
    if not joint_limits.angles_limited:
        return
    joints = np.concatenate([universal_joint_angles(model, position), sliders[..., None]], -1)
    # The sliders are the given ones, within the stroke (checked before, or allowed).
    joints[..., 2] = np.clip(joints[..., 2], *joint_limits.stroke)
    found = first_violation(joint_limits, joints)
    if found is None:
        return
    i, leg, joint, count = found
    text = (
        f"{_slider_text(i, sliders)}: leg {LEG_NAMES[leg]} "
        + joint_limit_text(joint_limits, joint, float(joints[i, leg, joint]))
        + f" at G = {show(position[i].tolist(), 200)}"
    )
    if not allow:
        data = limit_data(joint_limits, joint, float(joints[i, leg, joint]))
        raise LimitError(text, **data, **at_sample(i, None, leg))
    warnings.warn(
        LimitWarning(f"{text}; {count} sample(s) beyond the joint limits (allowed)"), stacklevel=3
    )


def _coplanar_message(sliders: np.ndarray, i: int, value: float) -> str:
    """Start of the error or warning about coplanar legs at sample ``i`` of the sliders."""
    return SampleText(
        f"{_slider_text(i, sliders)}: the legs' directions are "
        f"{'nearly ' if np.isfinite(value) else ''}coplanar, the two assembly modes "
        f"{'nearly ' if np.isfinite(value) else ''}meet (parallel singularity, condition "
        f"number of the Jacobian {value:.3g}",
        "assembly",
        **sample_data(None, i, None, value),
    )


def kinematic_jacobian(
    manipulator: Manipulator | Model,
    position: ArrayLike,
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
) -> KinematicJacobian:
    """``d lambda32 / d G`` and ``d G / d lambda32`` at N platform positions.

    Row i of ``d lambda32 / d G`` is ``u_i = (G + o_i - A1_i) / |G + o_i - A1_i|``, the
    derivative of ``lambda32_i = |A1_i A4_i| - l3`` (eq. 1); its inverse comes from the
    adjugate, ``E^-1 = adj E / det E``. Geometry only: the sliders' stroke is not checked
    (:func:`~upu3.kinematics.inverse.inverse_kinematics` does).

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism.
    position : array_like, shape (N, 3)
        G in frame 0, m; a single (3,) sample is N = 1.
    condition_limits : ConditionLimits
        When to warn about, and when to refuse, nearly coplanar legs (the condition
        number of ``d lambda32 / d G``, the actuation matrix).

    Returns
    -------
    KinematicJacobian

    Raises
    ------
    SingularPoseError
        The legs are coplanar (or a leg has zero length) beyond ``condition_limits.error``.

    Warns
    -----
    NearSingularWarning
        Beyond ``condition_limits.warning``.
    """
    model = as_model(manipulator)
    position = as_samples(position, "position")
    legs = position[:, None, :] - _sphere_centres(model)  # A4 - A1 = G + o - A1
    with np.errstate(divide="ignore", invalid="ignore"):
        units = legs / np.linalg.norm(legs, axis=-1, keepdims=True)
        condition = actuation_condition(units)
    check_condition(
        condition[:, None],
        condition_limits,
        None,
        lambda i, leg, value: _singular_jacobian_message(position, i, value),
    )
    _, _, determinant, adjugate_rows = frobenius_invariants(units)
    with np.errstate(divide="ignore", invalid="ignore"):
        # The columns of adj E are r1 x r2, r2 x r0, r0 x r1 (the rows of adjugate_rows).
        inverse = np.swapaxes(adjugate_rows, 1, 2) / determinant[:, None, None]
    return KinematicJacobian(position, units, inverse, condition)


def _singular_jacobian_message(position: np.ndarray, i: int, value: float) -> str:
    """Start of the error or warning about coplanar legs at position ``i``."""
    if np.isnan(value):
        what = "a leg has zero length, so its direction is undefined"
    else:
        what = f"the legs' directions are {'nearly ' if np.isfinite(value) else ''}coplanar"
    return SampleText(
        f"position[{sample_number(i)}] = {show(position[i].tolist(), 200)}: {what} "
        f"(parallel singularity, condition number of d lambda32 / d G {value:.3g}",
        "actuation",
        **sample_data(position, i, None, value),
    )
