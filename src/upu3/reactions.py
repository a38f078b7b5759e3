"""Joint reactions and the orientation-holding moment: the result contract and platform statics.

Both inverse-dynamics methods fill a :class:`JointReactions`; the statics of
the platform's couples below is shared geometry (which part of a moment the
legs' constraint couples can carry), not a dynamics computation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import free_rotations
from .mobility import RANK_TOLERANCE


@dataclass(frozen=True)
class JointReactions:
    """Forces and moments in the joints of every leg, frame 0.

    Arrays of shape (N, 3, 3) are ``[sample, leg A/B/C, component x/y/z]``.

    Attributes
    ----------
    base_force, base_moment : ndarray, shape (N, 3, 3)
        Exerted by the base on the leg (through the cross) at A1; N, N m. The
        moment is along the leg's constraint couple (the universal joint
        carries none about its two axes).
    slider_force, slider_moment : ndarray, shape (N, 3, 3)
        Exerted by the cylinder on the piston, moment about A3; N, N m. The
        component of the force along the leg is the actuator force.
    platform_force, platform_moment : ndarray, shape (N, 3, 3)
        Exerted by the platform on the leg at A4; N, N m. The moment is along
        the leg's constraint couple (``platform_moment = couple * c_i``).
    couple : ndarray, shape (N, 3)
        Signed magnitude of ``platform_moment`` along the unit couple direction
        ``c_i = z1 x z2``, N m. Where the couples cannot all be told apart
        (vertical base axes: three horizontal couples for two horizontal
        moment components) the distribution is statically indeterminate and
        the one of least norm is reported.
    holding_moment : ndarray, shape (N, 3)
        Moment about G that must act on the platform, beyond the actuators and
        the legs' joints, to keep its orientation; N m. Zero when the joints
        hold the orientation; along the platform's free axis when it has one (z0
        for vertical base axes, the common axis for parallel tilted ones).
    """

    base_force: np.ndarray
    base_moment: np.ndarray
    slider_force: np.ndarray
    slider_moment: np.ndarray
    platform_force: np.ndarray
    platform_moment: np.ndarray
    couple: np.ndarray
    holding_moment: np.ndarray


# The platform's free rotations: the library's one definition (see its docstring).
free_rotation_directions = free_rotations


def platform_couples(couples: np.ndarray, required: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split a moment on the platform into the legs' couples and an external remainder.

    Parameters
    ----------
    couples : ndarray, shape (N, 3, 3)
        Unit couple direction ``c_i`` of each leg, frame 0.
    required : ndarray, shape (N, 3)
        Moment the couples should supply, N m.

    Returns
    -------
    magnitude : ndarray, shape (N, 3)
        Least-norm ``mu`` with ``sum_i mu_i c_i`` the part of ``required`` in
        the span of the couples, N m (singular values that are zero to round-off,
        the free rotations of :func:`free_rotation_directions`, left out).
    remainder : ndarray, shape (N, 3)
        The part of ``required`` normal to every couple, N m.
    """
    transpose = np.swapaxes(couples, -1, -2)  # columns c_i
    magnitude = np.einsum("nij,nj->ni", np.linalg.pinv(transpose, rcond=RANK_TOLERANCE), required)
    carried = np.einsum("nij,nj->ni", transpose, magnitude)
    return magnitude, required - carried
