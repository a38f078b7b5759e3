"""Where every body of the mechanism is, for drawing it: the joint points, the ends of
each cylinder and piston, and the axes of the universal joints, from the joint variables.

The points are reached *through the joints* (the rotation chain of eq. (2) and the
position vectors ``r32 = lambda32 u1``, ``r43 = l3 u3`` of eq. (6)), so that a drawing
made from them shows the legs as the solver moved them; the platform's joints reached
this way close each leg's loop on the platform (tested against the inverse kinematics).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import Upu3Error
from ..model.constants import Model, as_model
from ..model.manipulator import Manipulator  # at run time: typing.get_type_hints resolves it
from ..views import Viewed
from .inverse import leg_rotations


@dataclass(frozen=True, repr=False)
class MechanismPoints(Viewed):
    """The bodies of the mechanism at N samples, frame 0 (z0 down), m.

    Arrays of shape (N, 3, 3) are ``[sample, leg A/B/C, component x/y/z]``.

    Attributes
    ----------
    base_joint : ndarray, shape (N, 3, 3)
        A1 = A2, the centre of each base universal joint (the cylinder's end on the base).
    cylinder_end : ndarray, shape (N, 3, 3)
        The cylinder's other end, ``A2 + l2 x2``.
    slider_joint : ndarray, shape (N, 3, 3)
        A3, the slider: the piston's end inside the cylinder, ``A2 + lambda32 x2``.
    platform_joint : ndarray, shape (N, 3, 3)
        A4, the piston's end on the platform, ``A3 + l3 z3``: the centre of the
        platform's universal joint.
    leg_axis : ndarray, shape (N, 3, 3)
        Unit vector of each leg from A1 to A4 (``x2 = z3``).
    first_axis : ndarray, shape (N, 3, 3)
        Unit first axis ``z1`` of each base universal joint; the platform joint's
        platform-fixed axis is parallel to it.
    second_axis : ndarray, shape (N, 3, 3)
        Unit second axis ``z2`` of each base universal joint (normal to ``z1`` and to
        the leg); the platform joint's middle axis is parallel to it.
    platform_centre : ndarray, shape (N, 3)
        G, found from the legs: the mean over the legs of ``A4 - (A4 - G)``.
    """

    base_joint: np.ndarray
    cylinder_end: np.ndarray
    slider_joint: np.ndarray
    platform_joint: np.ndarray
    leg_axis: np.ndarray
    first_axis: np.ndarray
    second_axis: np.ndarray
    platform_centre: np.ndarray

    def __len__(self) -> int:
        return self.base_joint.shape[0]


def mechanism_points(
    manipulator: Manipulator | Model, joint_position: ArrayLike
) -> MechanismPoints:
    """The joint points, body ends and joint axes of every leg from its joint variables.

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism.
    joint_position : array_like, shape (N, 3, 3)
        ``[sample, leg, (phi10 rad, phi21 rad, lambda32 m)]``, as
        ``InverseDynamicsResult.joint_position`` or ``Configuration.joint_position``
        hold them (a single (3, 3) sample is N = 1).

    Returns
    -------
    MechanismPoints
        In frame 0, m.
    """
    model = as_model(manipulator)
    joints = np.asarray(joint_position, dtype=float)
    if joints.ndim == 2:
        joints = joints[None]
    if joints.ndim != 3 or joints.shape[1:] != (3, 3):
        raise Upu3Error(f"joint_position: expected shape (N, 3, 3), got {np.shape(joint_position)}")
    # Eq. (2): p10 = rot(z, phi10) (constant frame), p20 = p21 p10, p30 = p32 p20; an axis
    # of frame k in frame 0 is a row of p_k0.
    p10, _, p20, p30 = leg_rotations(model, joints[..., 0], joints[..., 1])
    base = np.broadcast_to(model.base_joints, joints.shape).copy()
    cylinder_axis = p20[..., 0, :]  # x2
    piston_axis = p30[..., 2, :]  # z3
    slider = base + joints[..., 2, None] * cylinder_axis  # A3 = A2 + r32, r32 = lambda32 u1 (6)
    platform = slider + model.piston_length * piston_axis  # A4 = A3 + r43, r43 = l3 u3 (6)
    centre = np.mean(platform - model.platform_joint_offsets, axis=1)
    return MechanismPoints(
        base_joint=base,
        cylinder_end=base + model.cylinder_length * cylinder_axis,
        slider_joint=slider,
        platform_joint=platform,
        leg_axis=piston_axis,
        first_axis=p10[..., 2, :],
        second_axis=p20[..., 2, :],
        platform_centre=centre,
    )
