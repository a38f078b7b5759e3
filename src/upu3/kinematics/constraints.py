"""The legs' constraint couples and the rotation of the platform they leave free.

A UPU leg whose platform joint satisfies the translational conditions transmits,
besides forces, one couple along ``c = z1 x z2``, normal to every axis of both universal
joints. The platform can turn about any axis normal to all three couples
(:func:`~upu3.conditioning.free_rotations`, the library's one definition of "free").
"""

from __future__ import annotations

import numpy as np

from ..conditioning import (
    FREE_TOLERANCE,
    free_rotations,
)
from ..errors import SingularPoseError
from ..model.constants import Model
from ..spatial import Z0, cross
from .inverse import Configuration, constraint_couples


def oriented_axis(axis: np.ndarray) -> np.ndarray:
    """``axis`` (3,) turned towards +z0 (then +x0, then +y0), for a readable report."""
    for component in (axis[2], axis[0], axis[1]):
        if abs(component) > 1e-12:
            return (-axis if component < 0 else axis) + 0.0  # + 0.0: no negative zeros
    return axis


def permanent_free_axis(model: Model, configuration: Configuration) -> np.ndarray | None:
    """The axis through G about which the platform can turn along any motion, or None.

    The rotations free at the first pose of ``configuration`` come from
    :func:`free_rotations`. Each couple is normal to its leg's base axis and
    takes every direction normal to it as the leg moves, so a rotation stays
    free along a motion exactly when every base axis is parallel to it (all
    three base axes parallel, e.g. vertical as in the paper): then the axis is
    that common axis, whatever the pose.

    Returns
    -------
    ndarray, shape (3,) or None
        Unit axis, frame 0, turned towards +z0 (+z0 itself for vertical axes).

    Raises
    ------
    SingularPoseError
        If the pose has a free rotation that the base axes do not keep free (an
        isolated constraint singularity).
    """
    directions, free = free_rotations(constraint_couples(configuration))
    if not np.any(free[0]):
        return None
    axes = model.base_axis_vectors
    common = oriented_axis(axes[0])
    free_axes = directions[0][free[0]]
    parallel = np.linalg.norm(cross(axes, common), axis=1).max() < FREE_TOLERANCE
    if free_axes.shape[0] == 1 and parallel:
        return common
    raise SingularPoseError(
        f"position = {configuration.platform_position[0].tolist()!r}: constraint singularity, "
        f"the platform can rotate about {axis_text(oriented_axis(free_axes[0]))} at this pose "
        "only (the base axes are not all parallel to it)"
    )


def axis_text(axis: np.ndarray) -> str:
    if abs(abs(axis @ Z0) - 1.0) < 1e-9:
        return "z0"
    # Components of round-off size (|v| < 1e-9 of a unit axis) print as 0, never -1.2e-16.
    return "(" + ", ".join(f"{v:.4g}" if abs(v) >= 1e-9 else "0" for v in axis) + ")"
