"""Mechanical energy of the whole mechanism from joint positions and rates.

A check on any inverse-dynamics method: the sum of the actuator powers must
equal d/dt of kinetic plus potential energy. The energy is computed here in
frame 0 from each body's centre-of-mass velocity and angular velocity, with
inertia tensors moved to the centres of mass, a formulation used by neither
solver.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..kinematics.inverse import leg_rotations
from ..model.constants import Model, as_model
from ..spatial import cross

if TYPE_CHECKING:
    from ..model.manipulator import Manipulator


def mechanical_energy(
    manipulator: Manipulator | Model,
    platform_position: np.ndarray,
    platform_velocity: np.ndarray,
    joint_position: np.ndarray,
    joint_velocity: np.ndarray,
) -> np.ndarray:
    """Kinetic plus potential energy, J; shape (N,).

    Parameters
    ----------
    platform_position, platform_velocity : ndarray, shape (N, 3)
        Of G (the platform only translates); m, m/s.
    joint_position, joint_velocity : ndarray, shape (N, 3, 3)
        ``(phi10, phi21, lambda32)`` of each leg and their rates.
    """
    model = as_model(manipulator)
    m = model
    p10, _, p20, p30 = leg_rotations(m, joint_position[..., 0], joint_position[..., 1])
    z1, x2, z2 = p10[..., 2, :], p20[..., 0, :], p20[..., 2, :]
    omega = joint_velocity[..., 0, None] * z1 + joint_velocity[..., 1, None] * z2  # frame 0
    slider, slider_rate = joint_position[..., 2, None], joint_velocity[..., 2, None]
    c2 = m.base_joints + m.cylinder_com * x2
    c3 = m.base_joints + (slider + m.piston_com) * x2
    v2 = cross(omega, c2 - m.base_joints)
    v3 = slider_rate * x2 + cross(omega, c3 - m.base_joints)

    def rotational(moments: tuple[float, float, float], frame: np.ndarray) -> np.ndarray:
        components = np.einsum("...ij,...j->...i", frame, omega)  # omega in the body frame
        return 0.5 * np.sum(np.asarray(moments) * components**2, -1)

    legs = (
        0.5 * m.cylinder_mass * np.sum(v2**2, -1)
        + rotational(m.cylinder_inertia_com, p20)
        + 0.5 * m.piston_mass * np.sum(v3**2, -1)
        + rotational(m.piston_inertia_com, p30)
        - m.gravity * (m.cylinder_mass * c2[..., 2] + m.piston_mass * c3[..., 2])
    ).sum(-1)
    platform = m.platform_mass * (
        0.5 * np.sum(platform_velocity**2, -1) - m.gravity * platform_position[:, 2]
    )
    return legs + platform
