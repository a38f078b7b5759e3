"""Inverse dynamics by the recursive matrix method (virtual work), eqs. (12)-(17).

Each leg is cut from the platform and treated as an open chain cross (1),
cylinder (2), piston (3). For every body the wrench of inertia and weight is
taken about its joint centre A_k in its own frame (eqs. 12, 13, 15), carried
down the chain (eqs. 14, 16), projected on each joint axis, and combined with
the virtual velocities of eq. (8) to give the actuator forces (eq. 17).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..conditioning import free_rotations
from ..kinematics.constraints import constraint_couples
from ..kinematics.velocity import Kinematics
from ..kinematics.virtual import VirtualVelocities, virtual_velocities
from ..model.constants import Model, as_model
from ..spatial import P32, U1, U3, apply, apply_transpose, cross, rotate_about
from .holding import platform_couples
from .result import JointReactions

if TYPE_CHECKING:
    from ..model.manipulator import Manipulator


@dataclass(frozen=True)
class BodyMotion:
    """Velocities and accelerations of the bodies of every leg, each in its own frame.

    All arrays have shape (N, 3, 3): sample, leg, component.

    Attributes
    ----------
    cross_angular_velocity, cross_angular_acceleration
        ``omega10``, ``eps10`` of body 1 in frame 1 (rad/s, rad/s^2).
    cylinder_angular_velocity, cylinder_angular_acceleration
        ``omega20``, ``eps20`` of body 2 in frame 2.
    piston_angular_velocity, piston_angular_acceleration
        ``omega30``, ``eps30`` of body 3 in frame 3.
    slider_point_velocity, slider_point_acceleration
        ``v30``, ``gamma30``: velocity and acceleration of A3 in frame 3 (m/s, m/s^2).
    """

    cross_angular_velocity: np.ndarray
    cross_angular_acceleration: np.ndarray
    cylinder_angular_velocity: np.ndarray
    cylinder_angular_acceleration: np.ndarray
    piston_angular_velocity: np.ndarray
    piston_angular_acceleration: np.ndarray
    slider_point_velocity: np.ndarray
    slider_point_acceleration: np.ndarray


def body_motion(kinematics: Kinematics) -> BodyMotion:
    """Angular velocities and accelerations of bodies 1-3 and the motion of A3 (eq. 23)."""
    c = kinematics.configuration
    omega10, omega21, v32 = np.moveaxis(kinematics.joint_velocity, -1, 0)
    eps10, eps21, gamma32 = np.moveaxis(kinematics.joint_acceleration, -1, 0)
    w10 = omega10[..., None] * U3
    e10 = eps10[..., None] * U3
    w20 = apply(c.p21, w10) + omega21[..., None] * U3
    e20 = apply(c.p21, e10) + eps21[..., None] * U3 + omega21[..., None] * cross(w20, U3)
    w30 = apply(P32, w20)
    e30 = apply(P32, e20)
    r32 = c.slider_position[..., None] * U1  # frame 2
    v30 = apply(P32, cross(w20, r32)) + v32[..., None] * U3
    g30 = (
        apply(P32, cross(w20, cross(w20, r32)) + cross(e20, r32))
        + 2.0 * v32[..., None] * cross(w30, U3)
        + gamma32[..., None] * U3
    )
    return BodyMotion(w10, e10, w20, e20, w30, e30, v30, g30)


@dataclass(frozen=True)
class RecursiveResult:
    """What the recursive method computes beyond the forces.

    Attributes
    ----------
    force : ndarray, shape (N, 3)
        ``f32`` of actuators A, B, C along ``u3``, N (eq. 17).
    joint_wrench_projection : ndarray, shape (N, 3, 3)
        ``(u3^T M1, u3^T M2, u3^T F3)`` of every leg: the wrench of inertia and
        weight of the bodies beyond each joint, projected on its axis
        (N m, N m, N).
    platform_wrench : ndarray, shape (N, 3)
        ``mp (gamma_G - g)``: inertia and weight of the platform, frame 0, N.
    chain_force, chain_moment : ndarray, shape (N, 3, 3)
        ``F2`` and ``M2`` of eq. (16): wrench of inertia and weight of cylinder
        and piston about A2, frame 2 (N, N m).
    virtual : VirtualVelocities
        The virtual velocities of eq. (8).
    body : BodyMotion
        The bodies' velocities and accelerations.
    reactions : JointReactions or None
        Joint reactions and the orientation-holding moment (None when not asked for).
    """

    force: np.ndarray
    joint_wrench_projection: np.ndarray
    platform_wrench: np.ndarray
    chain_force: np.ndarray
    chain_moment: np.ndarray
    virtual: VirtualVelocities
    body: BodyMotion
    reactions: JointReactions | None


def recursive_inverse_dynamics(
    manipulator: Manipulator | Model,
    kinematics: Kinematics,
    time: np.ndarray | None = None,
    reactions: bool = True,
) -> RecursiveResult:
    """Actuator forces by the recursive matrix method, eqs. (12)-(17).

    Parameters
    ----------
    reactions : bool
        Also compute the joint reactions and the holding moment (default).
    manipulator : Manipulator or Model
        The mechanism.
    kinematics : Kinematics
        From :func:`upu3.kinematics.solve_kinematics`, N samples.
    time : ndarray, shape (N,), optional
        Times, s, for error messages.
    """
    model = as_model(manipulator)
    c = kinematics.configuration
    body = body_motion(kinematics)
    g = model.gravity
    m2, m3, mp = model.cylinder_mass, model.piston_mass, model.platform_mass
    j2 = np.diag(model.cylinder_inertia)  # about A2, frame 2
    j3 = np.diag(model.piston_inertia)  # about A3, frame 3
    r_c2 = model.cylinder_com * U1  # A2 -> C2, frame 2
    r_c3 = model.piston_com * U3  # A3 -> C3, frame 3
    w20, e20 = body.cylinder_angular_velocity, body.cylinder_angular_acceleration
    w30, e30 = body.piston_angular_velocity, body.piston_angular_acceleration
    g30 = body.slider_point_acceleration

    # Eq. (12): inertia wrench about A_k (A2 is fixed: gamma20 = 0).
    force_in2 = -m2 * (cross(w20, cross(w20, r_c2)) + cross(e20, r_c2))
    moment_in2 = -(apply(j2, e20) + cross(w20, apply(j2, w20)))
    force_in3 = -m3 * (g30 + cross(w30, cross(w30, r_c3)) + cross(e30, r_c3))
    moment_in3 = -(m3 * cross(r_c3, g30) + apply(j3, e30) + cross(w30, apply(j3, w30)))

    # Eq. (13): weight m_k g a_k0 u3 in frame k (gravity along +z0), and its moment.
    down2 = c.p20[..., :, 2]  # p20 u3: the z0 direction in frame 2
    down3 = c.p30[..., :, 2]
    force_w2 = m2 * g * down2
    moment_w2 = m2 * g * cross(r_c2, down2)
    force_w3 = m3 * g * down3
    moment_w3 = m3 * g * cross(r_c3, down3)

    # Eq. (15). The cross (body 1) is massless: F10 = M10 = 0.
    force20, moment20 = -force_in2 - force_w2, -moment_in2 - moment_w2
    force30, moment30 = -force_in3 - force_w3, -moment_in3 - moment_w3

    # Eq. (16), with r32 = lambda32 u1 and r21 = 0.
    r32 = c.slider_position[..., None] * U1
    force3, moment3 = force30, moment30
    force3_in2 = apply_transpose(P32, force3)
    force2 = force20 + force3_in2  # F2: needed for the joint reactions, not for (17)
    moment2 = moment20 + apply_transpose(P32, moment3) + cross(r32, force3_in2)
    moment1 = apply_transpose(c.p21, moment2)

    projection = np.stack([moment1[..., 2], moment2[..., 2], force3[..., 2]], -1)
    platform_wrench = mp * (kinematics.platform_acceleration - model.gravity_vector)

    # Eq. (17): virtual work of every body under the unit virtual motion of each actuator.
    virtual = virtual_velocities(kinematics.q_inverse, time)
    force = np.einsum("namj,nmj->na", virtual.joint, projection) + np.einsum(
        "nak,nk->na", virtual.platform, platform_wrench
    )
    joint_reactions = (
        _reactions(
            model,
            kinematics,
            force,
            projection,
            platform_wrench,
            virtual,
            force2,
            moment2,
            force3,
            moment3,
        )
        if reactions
        else None
    )
    return RecursiveResult(
        force=force,
        joint_wrench_projection=projection,
        platform_wrench=platform_wrench,
        chain_force=force2,
        chain_moment=moment2,
        virtual=virtual,
        body=body,
        reactions=joint_reactions,
    )


def platform_momentum_rate(model: Model, kinematics: Kinematics) -> np.ndarray:
    """Rate of the platform's angular momentum about G, frame 0; N m, shape (N, 3).

    Zero unless the platform turns. Turning by ``psi`` about the fixed unit axis
    ``a`` through G, its tensor about G is ``I = R I0 R^T`` (``I0 =
    diag(platform_inertia)`` in the axes of frame 0 at the central orientation,
    ``R`` the rotation by ``psi`` about ``a``, so ``R^T a = a``) and its angular
    velocity ``psi' a``: ``dH/dt = psi'' R I0 a + psi'^2 a x (R I0 a)``. Along
    ``a`` that is ``(a^T I0 a) psi''``; the normal part is carried by the couples.
    For vertical axes (``a = z0``, a principal axis) it is ``I_zz psi'' z0``.
    """
    n = kinematics.platform_velocity.shape[0]
    if kinematics.yaw_acceleration is None:
        return np.zeros((n, 3))
    axis = kinematics.rotation_axis if kinematics.rotation_axis is not None else U3
    angle = kinematics.yaw if kinematics.yaw is not None else np.zeros(n)
    rate = kinematics.yaw_rate if kinematics.yaw_rate is not None else np.zeros(n)
    inertia_axis = rotate_about(
        axis, angle, np.broadcast_to(np.asarray(model.platform_inertia) * axis, (n, 3))
    )  # R I0 a
    return kinematics.yaw_acceleration[:, None] * inertia_axis + (rate**2)[:, None] * cross(
        axis, inertia_axis
    )


def _holding_moment(
    kinematics: Kinematics,
    projection: np.ndarray,
    platform_wrench: np.ndarray,
    virtual: VirtualVelocities,
    couples: np.ndarray,
    momentum_rate: np.ndarray,
) -> np.ndarray:
    """The moment an outside agent must apply to the platform about each free rotation axis,
    by virtual work (as eq. 17) under the virtual motion that turns the platform at unit
    rate about that axis through G with every slider still; N m, shape (N, 3).

    ``momentum_rate`` (N, 3) is the platform's own rate of angular momentum about G
    (zero unless it turns)."""
    directions, free = free_rotations(couples)
    holding = np.zeros_like(platform_wrench)
    lever = kinematics.configuration.platform_offset  # A4 - G, frame 0
    legs = kinematics.configuration.p20[..., 0, :]  # leg unit vectors (rows of J)
    jacobian_inverse = np.swapaxes(virtual.platform, -1, -2)
    for k in range(3):
        if not np.any(free[:, k]):
            continue
        axis = directions[:, k]  # (N, 3)
        rotation_velocity = cross(axis[:, None, :], lever)  # of A4 - G, (N, 3, 3)
        # Keep the sliders still: e_i . (v_G + axis x rho_i) = 0 (eq. 5, third rows).
        platform_velocity = -np.einsum(
            "nij,nj->ni", jacobian_inverse, np.einsum("nij,nij->ni", legs, rotation_velocity)
        )
        joint_rates = np.einsum(
            "nlij,nlj->nli",
            kinematics.q_inverse,
            platform_velocity[:, None, :] + rotation_velocity,
        )
        moment = (
            np.einsum("nlj,nlj->n", joint_rates, projection)
            + np.einsum("nk,nk->n", platform_velocity, platform_wrench)
            + np.einsum("nk,nk->n", axis, momentum_rate)
        )
        holding += np.where(free[:, k, None], moment[:, None] * axis, 0.0)
    return holding


def _reactions(
    model: Model,
    kinematics: Kinematics,
    force: np.ndarray,
    projection: np.ndarray,
    platform_wrench: np.ndarray,
    virtual: VirtualVelocities,
    chain_force2: np.ndarray,
    chain_moment2: np.ndarray,
    piston_force3: np.ndarray,
    piston_moment3: np.ndarray,
) -> JointReactions:
    """Joint reactions from the recursive wrenches (eqs. 14-16) and the virtual work."""
    c = kinematics.configuration
    # The leg's joint equations: u3^T M1, u3^T M2, u3^T F3 (the wrench of inertia and weight
    # beyond each joint) = f32 on the slider + the work of the platform's force at A4
    # through Q_i (eq. 5); the platform joint's couple does no work on the leg's joints.
    generalized = projection.copy()
    generalized[..., 2] -= force
    platform_force = np.einsum("nlji,nlj->nli", kinematics.q_inverse, generalized)  # Q^-T
    couples = constraint_couples(c)
    momentum_rate = platform_momentum_rate(model, kinematics)
    holding = _holding_moment(
        kinematics, projection, platform_wrench, virtual, couples, momentum_rate
    )
    # Platform about G: -sum(M4 + rho x F4) + M_hold = its rate of angular momentum.
    lever_moment = cross(c.platform_offset, platform_force).sum(1)
    couple, _ = platform_couples(couples, holding - lever_moment - momentum_rate)
    platform_moment = couple[..., None] * couples
    legs = c.p20[..., 0, :]
    # Cylinder + piston about A1 (eq. 16): base + platform reactions balance F2, M2.
    base_force = apply_transpose(c.p20, chain_force2) - platform_force
    base_moment = (
        apply_transpose(c.p20, chain_moment2)
        - platform_moment
        - cross(c.leg_vector, platform_force)
    )
    # Piston about A3: slider + platform reactions balance F3, M3.
    piston_arm = model.piston_length * legs
    slider_force = apply_transpose(c.p30, piston_force3) - platform_force
    slider_moment = (
        apply_transpose(c.p30, piston_moment3) - platform_moment - cross(piston_arm, platform_force)
    )
    return JointReactions(
        base_force=base_force,
        base_moment=base_moment,
        slider_force=slider_force,
        slider_moment=slider_moment,
        platform_force=platform_force,
        platform_moment=platform_moment,
        couple=couple,
        holding_moment=holding,
    )
