"""The mechanism's mass matrix in the coordinates of G, from its kinetic energy.

The platform translates, so ``T = 1/2 v^T M_x v`` with ``v`` the velocity of G and

``M_x = m_p I + sum over legs of (m2 Jc2^T Jc2 + m3 Jc3^T Jc3 + Jw^T (I2 + I3) Jw)``,

``Jw``, ``Jc2``, ``Jc3`` the velocity Jacobians of a leg's angular velocity and of its
cylinder's and piston's centres of mass, read off the joint velocities of eq. (5)
(``V_i = [Q_i]^-1 v``): ``w = omega10 z1 + omega21 z2`` (the two axes of the base
universal joint; the piston turns with its cylinder), ``v_c2 = w x (c2 u)`` and
``v_c3 = v32 u + w x ((lambda32 + c3) u)``; ``I2``, ``I3`` the bodies' tensors about their
centres of mass in frame 0.
"""

from __future__ import annotations

import numpy as np

from ..kinematics.velocity import Kinematics
from ..model.manipulator import Manipulator

__all__ = ["mass_matrix"]


def _skew(v: np.ndarray) -> np.ndarray:
    """``[v]x`` with ``[v]x w = v x w``; shape (..., 3, 3)."""
    zero = np.zeros_like(v[..., 0])
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    return np.stack(
        [np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)],
        -2,
    )


def _tensor(frame: np.ndarray, moments: tuple[float, float, float]) -> np.ndarray:
    """``p^T diag(moments) p``: a body tensor in frame 0 from its frame ``p`` (rows the
    body's axes in frame 0); shape (..., 3, 3)."""
    return np.einsum("...ki,k,...kj->...ij", frame, np.asarray(moments), frame)


def mass_matrix(manipulator: Manipulator, kinematics: Kinematics) -> np.ndarray:
    """``M_x`` at the poses of ``kinematics`` (from :func:`~upu3.solve_kinematics`), kg;
    shape (N, 3, 3), symmetric positive definite."""
    configuration = kinematics.configuration
    q_inverse = kinematics.q_inverse  # (N, leg, joint, component of v)
    z1 = configuration.p10[..., 2, :]  # first axis of the base joint, frame 0
    z2 = configuration.p20[..., 2, :]  # its second axis
    u = configuration.p20[..., 0, :]  # the leg's axis x2
    spin = np.einsum("nli,nlj->nlij", z1, q_inverse[..., 0, :]) + np.einsum(
        "nli,nlj->nlij", z2, q_inverse[..., 1, :]
    )  # Jw: v -> angular velocity of the leg
    axis_cross = _skew(u)
    cylinder = -manipulator.cylinder_com * axis_cross @ spin  # w x (c2 u) = -(c2 [u]x) w
    reach = configuration.slider_position + manipulator.piston_com  # lambda32 + c3
    piston = np.einsum("nli,nlj->nlij", u, q_inverse[..., 2, :]) - (
        reach[..., None, None] * axis_cross @ spin
    )
    rotation = _tensor(configuration.p20, manipulator.cylinder_inertia_com) + _tensor(
        configuration.p30, manipulator.piston_inertia_com
    )
    transpose = np.swapaxes
    legs = (
        manipulator.cylinder_mass * transpose(cylinder, -1, -2) @ cylinder
        + manipulator.piston_mass * transpose(piston, -1, -2) @ piston
        + transpose(spin, -1, -2) @ rotation @ spin
    ).sum(axis=1)
    return manipulator.platform_mass * np.eye(3) + legs
