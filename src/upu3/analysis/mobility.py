"""Mobility of the platform: the legs' constraint wrenches, their rank, the free motions.

A UPU leg whose platform joint satisfies the translational conditions
(platform-fixed axis parallel to the base-fixed axis ``a``, the two middle
axes parallel to ``b``) transmits, besides forces, one couple: along
``c = a x b``, normal to every axis of both universal joints. The three
couples decide the platform's rotations: the platform can turn about any axis
normal to all of them. With vertical base axes (the paper) every ``c`` is
horizontal, so the rotation about ``z0`` is free: three actuators cannot hold
the orientation (docs/theory.md, "The moment the paper forgets").

Screw conventions: a twist is ``(omega, v_G)`` (rad/s, m/s), a wrench
``(force, moment about G)`` (N, N m); a wrench does no work on a twist when
``force . v_G + moment . omega = 0``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..conditioning import (
    DEFAULT_LIMITS,
    FREE_TOLERANCE,
    NO_LIMITS,
    ConditionLimits,
    actuation_condition,
    constraint_condition,
    free_rotations,
)
from ..kinematics.constraints import axis_text, constraint_couples, oriented_axis
from ..kinematics.inverse import Configuration, inverse_kinematics
from ..model.constants import Model, as_model
from ..model.manipulator import Manipulator  # at run time: typing.get_type_hints resolves it
from ..spatial import Z0, apply, cross
from ..views import Viewed

RANK_TOLERANCE = FREE_TOLERANCE  # singular values below this fraction of the largest are zero
# A condition number beyond these is "near" a singularity and "at" one: the default
# ConditionLimits, which inverse dynamics enforces.
NEAR_SINGULAR = DEFAULT_LIMITS.warning
SINGULAR = DEFAULT_LIMITS.error


# The columns of MobilityReport.condition, as the verdict names them.
CONDITION_KINDS = ("gimbal lock", "parallel singularity", "constraint singularity")


def leg_directions(configuration: Configuration) -> np.ndarray:
    """Unit vector of each leg from A1 to A4, frame 0; shape (N, 3, 3)."""
    return configuration.p20[..., 0, :]


@dataclass(frozen=True, repr=False)
class MobilityReport(Viewed):
    """Mobility along N samples.

    Attributes
    ----------
    time : ndarray, shape (N,) or None
        s.
    constraint_couples : ndarray, shape (N, 3, 3)
        Unit couple direction of legs A, B, C.
    constraint_singular_values : ndarray, shape (N, 3)
        Of the 3 x 3 matrix whose rows are the couples (dimensionless).
    constraint_rank : ndarray of int, shape (N,)
        3 when the legs hold the orientation; 2 or less leaves rotations free.
    free_rotation_axes : list of N ndarrays, each shape (k, 3)
        Unit axes (through G) about which the platform can rotate with the
        actuators working; ``k = 3 - constraint_rank``.
    locked_rank : ndarray of int, shape (N,)
        Rank of the six wrenches (three couples, three actuator forces along the
        legs) with the actuators held: 6 means the platform is rigidly held.
    locked_free_twists : list of N ndarrays, each shape (k, 6)
        Unit twists ``(omega, v_G)`` left free with the actuators held.
    condition : ndarray, shape (N, 3)
        The three condition numbers :func:`~upu3.kinematics.inverse_kinematics`
        checks, per sample: of the base universal joints (worst leg, 1 / sine of the
        angle between leg and base axis; infinite in gimbal lock), of the actuation
        matrix E whose rows are the legs' unit vectors (``||E||_F ||E^-1||_F``,
        :func:`~upu3.conditioning.actuation_condition`: 3 for orthogonal legs,
        infinite at a parallel singularity; the dexterity of ``upu3 workspace``), and
        of the constraint couples (:func:`~upu3.conditioning.constraint_condition`,
        free rotations left out); dimensionless, columns named by
        :data:`CONDITION_KINDS`. The library's only measure of how near a pose is to a
        singularity: what ``upu3 check`` prints and ``--condition-limit`` bounds.
    singular_condition : float
        The condition number beyond which ``upu3 solve`` refuses a pose
        (``ConditionLimits.error``, default 1e10): :attr:`singular` compares with it.
    """

    time: np.ndarray | None
    constraint_couples: np.ndarray
    constraint_singular_values: np.ndarray
    constraint_rank: np.ndarray
    free_rotation_axes: list[np.ndarray]
    locked_rank: np.ndarray
    locked_free_twists: list[np.ndarray]
    condition: np.ndarray
    singular_condition: float = DEFAULT_LIMITS.error

    @property
    def actuation_conditioning(self) -> np.ndarray:
        """Deprecated: ``1 / condition[:, 1]``, the reciprocal of the actuation condition
        number; use :attr:`condition` (one quantity, one name)."""
        warnings.warn(
            "MobilityReport.actuation_conditioning is deprecated: it is 1 / condition[:, 1]; "
            "use condition[:, 1], the actuation condition number",
            DeprecationWarning,
            stacklevel=2,
        )
        return 1.0 / self.condition[:, 1]

    @property
    def constraint_conditioning(self) -> np.ndarray:
        """Deprecated: smallest / largest singular value of the couples (0 wherever a
        rotation is free); use ``condition[:, 2]``, the constraint condition number."""
        warnings.warn(
            "MobilityReport.constraint_conditioning is deprecated: use condition[:, 2], "
            "the constraint condition number (free rotations left out)",
            DeprecationWarning,
            stacklevel=2,
        )
        values = self.constraint_singular_values
        return np.abs(values[:, -1] / values[:, 0])

    @property
    def singular(self) -> np.ndarray:
        """Per sample and kind (:data:`CONDITION_KINDS`), whether the condition number is
        beyond :attr:`singular_condition`: a pose ``solve`` refuses; shape (N, 3), bool."""
        return ~(self.condition <= self.singular_condition)  # nan counts as beyond

    @property
    def rotation_about_vertical_free(self) -> np.ndarray:
        """Per sample, whether the platform can turn about z0; shape (N,), bool."""
        return np.array(
            [
                axes.shape[0] > 0 and np.linalg.norm(axes @ Z0) > 1.0 - 1e-9
                for axes in self.free_rotation_axes
            ]
        )

    @property
    def free_motion(self) -> np.ndarray:
        """Per sample, whether the platform has any free motion: a rotation the legs leave
        free, or any motion with the actuators held; shape (N,), bool."""
        return (self.constraint_rank < 3) | (self.locked_rank < 6)

    def verdict(self) -> str:
        """A plain-language summary for a designer."""
        return _verdict(self)


def _null_space(matrix: np.ndarray, singular_values: np.ndarray, vt: np.ndarray) -> np.ndarray:
    """Rows of ``vt`` whose singular values are zero to round-off (as :func:`free_rotations`)."""
    scale = max(singular_values[0], 1e-300)
    rank = int(np.sum(singular_values > RANK_TOLERANCE * scale))
    return vt[rank:]


def mobility(
    manipulator: Manipulator | Model,
    position: ArrayLike,
    times: ArrayLike | None = None,
    condition_limits: ConditionLimits = NO_LIMITS,
    singular_condition: float = DEFAULT_LIMITS.error,
) -> MobilityReport:
    """Constraint wrenches, their rank and the free motions of the platform at N poses.

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism (its base axes decide the couples).
    position : array_like, shape (N, 3)
        Position of G in frame 0, m.
    times : ndarray, shape (N,), optional
        Times of the samples, s (reported back, and used in the verdict).
    condition_limits : ConditionLimits
        When to warn about, and when to refuse, poses near a singularity, as
        :func:`~upu3.kinematics.inverse_kinematics` does; default: neither, so that a
        singular pose is reported rather than refused.
    singular_condition : float
        The condition number beyond which a pose counts as singular
        (:attr:`MobilityReport.singular`); default that of :data:`DEFAULT_LIMITS`,
        where ``solve`` refuses.
    """
    model = as_model(manipulator)
    configuration = inverse_kinematics(model, position, times, condition_limits)
    couples = constraint_couples(configuration)
    legs = leg_directions(configuration)
    s_c = np.linalg.svd(couples, compute_uv=False)
    directions, free = free_rotations(couples)
    lever = model.platform_joint_offsets  # A4 - G
    # Wrench rows (force, moment about G): couples (0, c_i) and actuator forces (e_i, rho_i x e_i).
    wrenches = np.concatenate(
        [
            np.concatenate([np.zeros_like(couples), couples], -1),
            np.concatenate([legs, cross(lever, legs)], -1),
        ],
        axis=-2,
    )  # (N, 6, 6)
    # Reciprocity: force . v + moment . omega = 0 -> act on twists ordered (omega, v).
    reciprocal = np.concatenate([wrenches[..., 3:], wrenches[..., :3]], -1)
    _, s_w, vt_w = np.linalg.svd(reciprocal)
    free_axes = [
        np.array([oriented_axis(axis) for axis in directions[n][free[n]]]).reshape(-1, 3)
        for n in range(len(s_c))
    ]
    free_twists = [_null_space(reciprocal[n], s_w[n], vt_w[n]) for n in range(len(s_w))]
    # As inverse_kinematics: 1 / sine of the angle between each leg and its base axis.
    in_cross = apply(model.base_joint_frames[None], configuration.leg_vector)
    with np.errstate(divide="ignore", invalid="ignore"):
        gimbal = np.linalg.norm(in_cross, axis=-1) / np.hypot(in_cross[..., 0], in_cross[..., 1])
    condition = np.column_stack(
        [np.max(gimbal, axis=1), actuation_condition(legs), constraint_condition(couples)]
    )
    return MobilityReport(
        time=times,
        constraint_couples=couples,
        constraint_singular_values=s_c,
        constraint_rank=np.array([3 - a.shape[0] for a in free_axes]),
        free_rotation_axes=free_axes,
        locked_rank=np.array([6 - t.shape[0] for t in free_twists]),
        locked_free_twists=free_twists,
        condition=condition,
        singular_condition=float(singular_condition),
    )


def _when(report: MobilityReport, index: int) -> str:
    if report.time is None:
        return f"sample {index}"
    return f"t = {float(report.time[index]):.6g} s"


def _verdict(report: MobilityReport) -> str:
    n = len(report.constraint_rank)
    lines = _singular_lines(report)
    free = [k for k in range(n) if report.free_rotation_axes[k].shape[0] > 0]
    if len(free) == n:
        axes = {
            axis_text(axis) for axis in _distinct([report.free_rotation_axes[k][0] for k in free])
        }
        where = "at every pose" if n > 1 else "at this pose"
        if axes == {"z0"}:
            lines.append(
                f"the platform can rotate about z0 {where}: three actuators cannot hold its "
                "orientation; something else must supply the moment about z0 (M_yaw in "
                "`upu3 solve`)"
            )
        else:
            lines.append(
                f"the platform can rotate about {', '.join(sorted(axes))} {where}: three "
                "actuators cannot hold its orientation"
            )
    elif free:
        first = free[0]
        axis = axis_text(report.free_rotation_axes[first][0])
        lines.append(
            f"constraint singularity at {len(free)} of {n} samples, first at "
            f"{_when(report, first)}: there the platform can rotate about {axis}"
        )
    elif lines:
        others = "every other pose" if not np.all(np.any(report.singular, axis=1)) else "no pose"
        lines.append(
            f"the legs hold the platform's orientation at {others} within the error limit; "
            "the three actuators control the platform's translation"
        )
    else:
        lines.append(
            "the legs hold the platform's orientation at every pose: it only translates, "
            "and the three actuators control that translation"
        )
    actuation = report.condition[:, 1]
    parallel = np.flatnonzero(~(actuation <= SINGULAR))
    if parallel.size:
        lines.append(
            f"parallel singularity at {parallel.size} of {n} samples, first at "
            f"{_when(report, int(parallel[0]))}: the actuators cannot control every translation"
        )
    else:
        lines.append(_worst_line(report, 1, "actuation", "parallel"))
    if not free:
        lines.append(_worst_line(report, 2, "constraint", "constraint"))
    return "\n".join(lines)


def _worst_line(report: MobilityReport, kind: int, name: str, singularity: str) -> str:
    """The largest condition number of column ``kind`` and where it is."""
    worst = int(np.argmax(report.condition[:, kind]))
    value = report.condition[worst, kind]
    near = f" (near a {singularity} singularity)" if value > NEAR_SINGULAR else ""
    return f"{name} condition number <= {value:.3g} (worst at {_when(report, worst)}){near}"


def _singular_lines(report: MobilityReport) -> list[str]:
    """A line per kind of singularity beyond :attr:`MobilityReport.singular_condition`."""
    lines = []
    singular = report.singular
    for kind, name in enumerate(CONDITION_KINDS):
        where = np.flatnonzero(singular[:, kind])
        if where.size:
            first = int(where[0])
            lines.append(
                f"singular pose at {where.size} of {len(singular)} samples, first at "
                f"{_when(report, first)}: {name}, condition number "
                f"{report.condition[first, kind]:.3g} beyond the error limit "
                f"{report.singular_condition:.3g} (`upu3 solve` refuses it)"
            )
    return lines


def _distinct(axes: list[np.ndarray]) -> list[np.ndarray]:
    """``axes`` (unit, oriented) with those equal to round-off (``|a x b| < 1e-9``, same
    sense) kept once: the first of each group."""
    kept: list[np.ndarray] = []
    for axis in axes:
        if not any(np.linalg.norm(cross(axis, k)) < 1e-9 and axis @ k > 0 for k in kept):
            kept.append(axis)
    return kept
