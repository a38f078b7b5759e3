"""The equations of motion of forward dynamics: ``Q = A(q) qddot + b(q, qdot)``.

The generalized forces ``Q = (f_A, f_B, f_C[, M])`` a platform motion needs, from the
recursive inverse dynamics (affine in the accelerations, so that
:func:`upu3.simulation.forward.simulate` reads ``A`` and ``b`` off its calls), and the
rotation the legs leave the platform free along any motion (:func:`free_axis`), which
becomes a degree of freedom of the simulation.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..conditioning import DEFAULT_LIMITS, ConditionLimits, free_rotations
from ..dynamics.friction import with_friction
from ..dynamics.recursive import recursive_inverse_dynamics
from ..errors import SingularPoseError
from ..kinematics.constraints import constraint_couples, permanent_free_axis
from ..kinematics.inverse import inverse_kinematics
from ..kinematics.velocity import solve_kinematics
from ..model.constants import Model, as_model
from ..spatial import Z0

if TYPE_CHECKING:
    from ..model.manipulator import Manipulator


def free_axis(
    manipulator: Manipulator | Model, position: np.ndarray | None = None
) -> np.ndarray | None:
    """The axis through G about which the legs leave the platform free along any motion
    (:func:`upu3.kinematics.constraints.permanent_free_axis`, at ``position``, default the central
    one), or None; unit, frame 0, towards +z0."""
    model = as_model(manipulator)
    where = model.central_position if position is None else position
    return permanent_free_axis(model, inverse_kinematics(model, where))


def yaw_is_free(model: Model) -> bool:
    """True when the legs leave the platform a rotation free along any motion (the one
    about z0 for vertical base axes, see :func:`free_axis`)."""
    return free_axis(model) is not None


def generalized_forces(
    manipulator: Manipulator | Model,
    q: np.ndarray,
    qdot: np.ndarray,
    qddot: np.ndarray,
    axis: np.ndarray | None = None,
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
) -> np.ndarray:
    """``(f_A, f_B, f_C[, M])`` needed for the platform motion ``q = (x, y, z[, psi])``.

    Parameters
    ----------
    q, qdot, qddot : ndarray, shape (N, 3) or (N, 4)
        Position of G (m) and, with four columns, the platform's rotation ``psi``
        about ``axis`` (rad), with their rates and accelerations.
    axis : ndarray, shape (3,), optional
        Unit axis of that rotation through G, frame 0; default +z0. It must be
        free at every sample (:func:`upu3.conditioning.free_rotations`).
    condition_limits : ConditionLimits
        When to refuse a pose near a singularity.

    Returns
    -------
    ndarray, shape (N, 3) or (N, 4)
        Actuator forces (N) and, with the rotation, the moment about ``axis``
        that must act on the platform (N m).

    Raises
    ------
    SingularPoseError
        When the legs leave the platform free about ``axis`` at some samples and
        not at others (a constraint singularity the motion reaches), or beyond
        ``condition_limits.error``.
    """
    model = as_model(manipulator)
    rotates = q.shape[1] == 4
    axis = (Z0 if axis is None else axis) if rotates else None
    yaw = (q[:, 3], qdot[:, 3], qddot[:, 3]) if rotates else None
    kinematics = solve_kinematics(
        model,
        q[:, :3],
        qdot[:, :3],
        qddot[:, :3],
        condition_limits=condition_limits,
        yaw=yaw,
        axis=axis,
    )
    directions, free = free_rotations(constraint_couples(kinematics.configuration))
    if rotates:
        free_about_axis = np.any(
            free & (np.abs(np.einsum("nkj,j->nk", directions, axis)) > 1.0 - 1e-9), axis=1
        )
        stuck = ~free_about_axis
    else:
        stuck = np.any(free, axis=1)
    if np.any(stuck):
        i = int(np.flatnonzero(stuck)[0])
        raise SingularPoseError(
            f"position = {q[i, :3].tolist()!r}: constraint singularity, the legs' freedom to "
            "rotate the platform changes here"
        )
    result = recursive_inverse_dynamics(model, kinematics, reactions=rotates)
    force = with_friction(model, result.force, kinematics.joint_velocity)  # the actuators'
    if not rotates:
        return force
    return np.column_stack([force, result.reactions.holding_moment @ axis])
