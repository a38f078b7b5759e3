"""Independent physics for the tests: written from first principles, not from upu3's code.

Nothing here uses upu3's kinematics or dynamics; it takes only the model's
numbers (joint points, lengths, masses, inertia) and the motion of G.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

import upu3


def across_ends(motion, times):
    """``motion.evaluate(times)``, a cosine motion's formula evaluated beyond its ends too
    (finite differences at the ends of a motion)."""
    if isinstance(motion, upu3.CosineMotion):
        return motion.evaluate(times, extrapolate=True)
    return motion.evaluate(times)


# z0 points down: gravity direction (docs/theory.md#frames-and-geometry)
DOWN = np.array([0.0, 0.0, 1.0])


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def platform_points(m: upu3.Manipulator, yaw: np.ndarray, axis=None):
    """A4 - G of each leg with the platform turned by yaw (N,) about the unit ``axis``
    through G (default +z0), and d/d(yaw)."""
    if axis is None:
        c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
        x, y = m.platform_joint_offsets[:, 0], m.platform_joint_offsets[:, 1]
        zero = np.zeros_like(c * x)
        offset = np.stack([c * x - s * y, s * x + c * y, zero], -1)
        turning = np.stack([-(s * x + c * y), c * x - s * y, zero], -1)
        return offset, turning
    axis = np.asarray(axis, dtype=float)
    rotation = Rotation.from_rotvec(np.asarray(yaw)[:, None] * axis)
    offset = np.stack([rotation.apply(rho) for rho in m.platform_joint_offsets], 1)
    return offset, np.cross(axis, offset)


def leg_geometry(m, position, velocity, yaw=None, yaw_rate=None, axis=None):
    """Leg vector d = A4 - A1, its rate, unit axis and rate; the platform translates and,
    when given, turns by ``yaw`` at ``yaw_rate`` about ``axis`` (default +z0) through G."""
    if yaw is None:
        d = position[:, None, :] + m.platform_joint_offsets - m.base_joints
        d_dot = np.broadcast_to(velocity[:, None, :], d.shape)
    else:
        offset, turning = platform_points(m, yaw, axis)
        d = position[:, None, :] + offset - m.base_joints
        d_dot = velocity[:, None, :] + yaw_rate[:, None, None] * turning
    length = np.linalg.norm(d, axis=-1, keepdims=True)
    e = d / length
    e_dot = (d_dot - e * np.sum(e * d_dot, -1, keepdims=True)) / length
    return d, d_dot, e, e_dot, length[..., 0]


def base_axes(m: upu3.Manipulator) -> np.ndarray:
    """First axis of each base joint, (3, 3), from the model's description
    (docs/theory.md#rotations-and-joint-axes)."""
    if m.base_axis == "vertical":
        return np.tile(-DOWN, (3, 1))
    alpha = np.array([0.0, 2 * np.pi / 3, -2 * np.pi / 3])
    if m.base_axis == "tangent":
        return np.stack([-np.sin(alpha), np.cos(alpha), np.zeros(3)], -1)
    return _unit(np.array(m.base_axis, dtype=float))


def leg_angular_velocity(e, e_dot, axes):
    """Angular velocity of a leg hung from a universal joint whose first axis is ``axes``.

    The part normal to the leg is e x de/dt. The leg cannot spin freely: its
    angular velocity omega10 a + omega21 b lies in the plane of the joint's two
    axes (a fixed, b normal to a and e), i.e. it is normal to
    c = a x b ~ a (a.e) - e. That fixes the spin s along e:
    (e x de/dt + s e) . c = 0.
    """
    normal = np.cross(e, e_dot)
    couple = axes * np.sum(axes * e, -1, keepdims=True) - e
    spin = -np.sum(normal * couple, -1) / np.sum(e * couple, -1)
    return normal + spin[..., None] * e


def body_inertia_world(moments_about_joint, axes, mass, com, e):
    """Inertia tensor about the centre of mass in frame 0.

    ``axes`` are the three body axes (unit vectors in frame 0, any sign) to
    which ``moments_about_joint`` refer; the parallel-axis theorem moves them
    from the joint to the centre of mass at distance ``com`` along e.
    """
    tensor = sum(
        mom * np.einsum("...i,...j->...ij", ax, ax)
        for mom, ax in zip(moments_about_joint, axes, strict=True)
    )
    transverse = np.eye(3) - np.einsum("...i,...j->...ij", e, e)
    return tensor - mass * com**2 * transverse


def mechanical_energy(m, position, velocity, yaw=None, yaw_rate=None, axis=None):
    """Kinetic plus potential energy of the whole mechanism, J; shape (N,).

    Body frames (docs/theory.md#rotations-and-joint-axes and eqs. 2-3): cylinder x2 along
    the leg, z2 horizontal and normal to it; piston z3 along the leg, x3 along -z2 and y3
    along y2 (p32 = rot(y, pi/2)). The crosses are massless. The platform may turn by
    ``yaw`` about the fixed unit ``axis`` a (default +z0) through G: its kinetic energy of
    rotation is ``(a^T I a) yaw_rate^2 / 2``, with I the diagonal of its principal moments
    in frame 0 (a turns into itself).
    """
    d, d_dot, e, e_dot, length = leg_geometry(m, position, velocity, yaw, yaw_rate, axis)
    axes = base_axes(m)
    omega = leg_angular_velocity(e, e_dot, axes)
    z2 = _unit(np.cross(axes, e))
    y2 = np.cross(z2, e)
    l3, c2, c3 = m.piston_length, m.cylinder_com, m.piston_com
    m2, m3, g = m.cylinder_mass, m.piston_mass, m.gravity
    # Centres of mass and their velocities.
    c2_pos = m.base_joints + c2 * e
    c2_vel = c2 * e_dot
    s3 = length - l3 + c3  # distance of the piston's centre of mass from A1
    s3_dot = np.sum(e * d_dot, -1)
    c3_pos = m.base_joints + s3[..., None] * e
    c3_vel = s3_dot[..., None] * e + s3[..., None] * e_dot
    j2 = body_inertia_world(m.cylinder_inertia, (e, y2, z2), m2, c2, e)
    j3 = body_inertia_world(m.piston_inertia, (z2, y2, e), m3, c3, e)

    def rotational(j):
        return 0.5 * np.einsum("...i,...ij,...j->...", omega, j, omega)

    kinetic_legs = (
        0.5 * m2 * np.sum(c2_vel**2, -1)
        + rotational(j2)
        + 0.5 * m3 * np.sum(c3_vel**2, -1)
        + rotational(j3)
    ).sum(-1)
    potential_legs = -g * (m2 * c2_pos[..., 2] + m3 * c3_pos[..., 2]).sum(-1)
    mp = m.platform_mass
    platform = 0.5 * mp * np.sum(velocity**2, -1) - mp * g * position[:, 2]
    if yaw_rate is not None:
        a = np.array([0.0, 0.0, 1.0]) if axis is None else np.asarray(axis, dtype=float)
        platform = platform + 0.5 * (a @ np.diag(m.platform_inertia) @ a) * yaw_rate**2
    return kinetic_legs + potential_legs + platform


def energy_rate(m: upu3.Manipulator, motion, times: np.ndarray, h: float = 1.25e-4) -> np.ndarray:
    """d/dt of :func:`mechanical_energy` by a fourth-order central difference, W.

    The step ``h`` (s) keeps the difference's truncation error (``h^4`` times the fifth
    derivative) below the energy balance's 1e-7 for the fastest motions the tests draw: a
    0.5 s cosine near a leg's stroke end gave 1.4e-5 of 58 W with ``h = 1e-3``, falling 16
    times each halving of ``h`` (a truncation error, not upu3's), 3.6e-9 at 1.25e-4; the
    rounding error, about ``1e-16 E / h``, stays near 1e-10 W there."""
    total = np.zeros_like(times)
    for offset, weight in zip((-2, -1, 1, 2), (1, -8, 8, -1), strict=True):
        s = across_ends(motion, times + offset * h)
        total += weight * mechanical_energy(m, s.position, s.velocity)
    return total / (12 * h)


def body_momenta(m: upu3.Manipulator, position: np.ndarray, velocity: np.ndarray):
    """Linear momentum and angular momentum about A1 of each cylinder and piston, frame 0:
    four arrays (N, 3, 3): p2, H2, p3, H3."""
    d, d_dot, e, e_dot, length = leg_geometry(m, position, velocity)
    axes = base_axes(m)
    omega = leg_angular_velocity(e, e_dot, axes)
    z2 = _unit(np.cross(axes, e))
    y2 = np.cross(z2, e)
    m2, m3, c2, c3 = m.cylinder_mass, m.piston_mass, m.cylinder_com, m.piston_com
    s3 = length - m.piston_length + c3
    v2 = c2 * e_dot
    v3 = np.sum(e * d_dot, -1)[..., None] * e + s3[..., None] * e_dot
    j2 = body_inertia_world(m.cylinder_inertia, (e, y2, z2), m2, c2, e)
    j3 = body_inertia_world(m.piston_inertia, (z2, y2, e), m3, c3, e)
    h2 = np.einsum("...ij,...j->...i", j2, omega) + m2 * np.cross(c2 * e, v2)
    h3 = np.einsum("...ij,...j->...i", j3, omega) + m3 * np.cross(s3[..., None] * e, v3)
    return m2 * v2, h2, m3 * v3, h3


def body_momentum_rates(m: upu3.Manipulator, motion, times: np.ndarray, h: float = 1e-3):
    """Fourth-order central differences in time of :func:`body_momenta`."""
    rates = [0.0, 0.0, 0.0, 0.0]
    for offset, weight in zip((-2, -1, 1, 2), (1, -8, 8, -1), strict=True):
        s = across_ends(motion, np.asarray(times) + offset * h)
        for k, value in enumerate(body_momenta(m, s.position, s.velocity)):
            rates[k] = rates[k] + weight * value / (12 * h)
    return rates


def _leg_momenta(m: upu3.Manipulator, position: np.ndarray, velocity: np.ndarray):
    """Angular momentum about A1 of cylinder + piston (N, 3, 3), piston momentum along
    the leg direction (N, 3, 3), and the leg unit vectors; all in frame 0."""
    d, d_dot, e, e_dot, length = leg_geometry(m, position, velocity)
    axes = base_axes(m)
    omega = leg_angular_velocity(e, e_dot, axes)
    z2 = _unit(np.cross(axes, e))
    y2 = np.cross(z2, e)
    l3, c2, c3 = m.piston_length, m.cylinder_com, m.piston_com
    m2, m3 = m.cylinder_mass, m.piston_mass
    s3 = length - l3 + c3
    c3_vel = np.sum(e * d_dot, -1)[..., None] * e + s3[..., None] * e_dot
    j2 = body_inertia_world(m.cylinder_inertia, (e, y2, z2), m2, c2, e)
    j3 = body_inertia_world(m.piston_inertia, (z2, y2, e), m3, c3, e)
    angular = (
        np.einsum("...ij,...j->...i", j2 + j3, omega)
        + m2 * np.cross(c2 * e, c2 * e_dot)
        + m3 * np.cross(s3[..., None] * e, c3_vel)
    )
    return angular, m3 * c3_vel


class Stationary:
    """The platform held at one position: zero velocity and acceleration."""

    def __init__(self, position):
        self.position = np.asarray(position, dtype=float)

    def evaluate(self, times):
        n = np.size(times)
        zeros = np.zeros((n, 3))
        return upu3.MotionSamples(
            np.atleast_1d(times), np.tile(self.position, (n, 1)), zeros, zeros
        )


def free_body_forces(m: upu3.Manipulator, motion, times: np.ndarray, h: float = 1e-3):
    """Actuator forces, and the force each leg receives from the platform at A4, by
    Newton-Euler free bodies; shapes (N, 3) and (N, 3, 3).

    Unknowns per sample: the force Lambda_i of the platform on leg i at A4, and
    f_i. Per leg: about the fixed point A1, the moment of the weights and of
    Lambda_i equals the rate of angular momentum of cylinder + piston, in the
    components along both axes of the base universal joint (z1 the base axis,
    z2 normal to z1 and the leg), which carry no couple, as do the platform
    joint's axes (parallel to them). The piston along the leg: f_i + its weight
    + Lambda_i = rate of its momentum. The platform: its weight minus the sum of
    Lambda_i = mp times its acceleration. Momentum rates by a fourth-order
    central difference in time of momenta computed from the motion.
    """
    times = np.atleast_1d(np.asarray(times, dtype=float))
    now = motion.evaluate(times)
    angular_rate = 0.0
    linear_rate = 0.0
    for offset, weight in zip((-2, -1, 1, 2), (1, -8, 8, -1), strict=True):
        s = across_ends(motion, times + offset * h)
        angular, linear = _leg_momenta(m, s.position, s.velocity)
        angular_rate = angular_rate + weight * angular / (12 * h)
        linear_rate = linear_rate + weight * linear / (12 * h)
    d, _, e, _, length = leg_geometry(m, now.position, now.velocity)
    axes = base_axes(m)
    g = m.gravity
    forces = np.zeros((times.size, 3))
    leg_end = np.zeros((times.size, 3, 3))
    for n in range(times.size):
        a = np.zeros((12, 12))
        b = np.zeros(12)
        row = 0
        for i in range(3):
            ei = e[n, i]
            z1 = axes[i]
            z2 = _unit(np.cross(z1, ei))
            weight_arm = m.cylinder_mass * m.cylinder_com + m.piston_mass * (
                length[n, i] - m.piston_length + m.piston_com
            )
            weight_moment = g * weight_arm * np.cross(ei, DOWN)
            for axis in (z1, z2):
                # (L e x Lambda) . axis = (axis x L e) . Lambda
                a[row, 3 * i : 3 * i + 3] = np.cross(axis, length[n, i] * ei)
                b[row] = (angular_rate[n, i] - weight_moment) @ axis
                row += 1
            a[row, 3 * i : 3 * i + 3] = ei
            a[row, 9 + i] = 1.0
            b[row] = (linear_rate[n, i] - m.piston_mass * g * DOWN) @ ei
            row += 1
        for k in range(3):
            a[row, [k, 3 + k, 6 + k]] = -1.0
            b[row] = m.platform_mass * (now.acceleration[n, k] - g * DOWN[k])
            row += 1
        x = np.linalg.solve(a, b)
        forces[n] = x[9:]
        leg_end[n] = x[:9].reshape(3, 3)
    return forces, leg_end


def static_forces(m: upu3.Manipulator, position: np.ndarray):
    """:func:`free_body_forces` for the platform at rest at ``position``; (3,), (3, 3)."""
    forces, leg_end = free_body_forces(m, Stationary(position), np.zeros(1))
    return forces[0], leg_end[0]
