"""The constant model: everything a manipulator fixes, computed once.

As Pinocchio keeps ``Model`` (constant) apart from ``Data`` (per call), upu3
turns a :class:`~upu3.model.manipulator.Manipulator` (the numbers a designer
gives) into a frozen :class:`Model` once: the constant angles of eq. (1), the
joint points, the constant rotation matrices of eqs. (2)-(3), the inertias
about the points the equations use, and the constants of the generated
Lagrange equations as named fields. Every method takes it; the per-call work
uses only it and the samples. The compiled kernel packs exactly this object.

Frames follow the project's conventions (docs/theory.md, "Frames and geometry"): fixed frame
``O x0 y0 z0`` at the centre of the base with ``z0`` pointing down; legs A, B, C at azimuths
``alpha = (0, 2pi/3, -2pi/3)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..spatial import cross, rot_x, rot_z
from .checks import friction_per_actuator
from .limits import Limits  # at run time: typing.get_type_hints(Model) resolves it
from .paper import LEG_AZIMUTHS

if TYPE_CHECKING:  # manipulator.py imports this module
    from .manipulator import Manipulator


class LegConstants(NamedTuple):
    """The constants of one leg in the generated Lagrange equations (eqs. 19-23), in the
    order of their arguments (``LEG_CONSTANTS`` of :mod:`upu3.dynamics._lagrange_generated`).

    Inertia moments are about the joints (eq. 22): ``J2`` about A2 in frame 2, ``J3``
    about A3 in frame 3; ``(k0, k1, k2)`` is the direction of +z0 (gravity) in the
    leg's base-joint frame at ``phi10 = 0``.
    """

    beta: float  # rad, the leg's cylinder offset (eq. 1)
    l3: float  # m, piston length
    m2: float  # kg, cylinder mass
    m3: float  # kg, piston mass
    c2: float  # m, cylinder centre of mass from A2
    c3: float  # m, piston centre of mass from A3
    J2x: float  # kg m^2
    J2y: float  # kg m^2
    J2z: float  # kg m^2
    J3x: float  # kg m^2
    J3y: float  # kg m^2
    J3z: float  # kg m^2
    g: float  # m/s^2
    k0: float
    k1: float
    k2: float


@dataclass(frozen=True, eq=False)
class Model:
    """Everything a manipulator fixes, in SI units (built by :func:`build_model`).

    Frozen; its arrays are shared by every call and must not be changed in place.

    Attributes
    ----------
    base_radius, platform_radius, height : float
        ``l0``, ``r``, ``h``, m.
    twist : float
        ``nu``, rad.
    cylinder_length, piston_length : float
        ``l2``, ``l3``, m.
    cylinder_mass, piston_mass, platform_mass : float
        ``m2``, ``m3``, ``mp``, kg.
    cylinder_com, piston_com : float
        Centres of mass from A2 and A3 along the leg, m.
    cylinder_inertia, piston_inertia : tuple of 3 floats
        About A2 in frame 2 and about A3 in frame 3, kg m^2 (eqs. 12, 22).
    cylinder_inertia_com, piston_inertia_com : tuple of 3 floats
        The same about each centre of mass, kg m^2.
    platform_inertia : tuple of 3 floats
        About G along the platform's axes, kg m^2.
    gravity : float
        ``g``, m/s^2, along +z0.
    gravity_vector : ndarray, shape (3,)
        ``g (0, 0, 1)``, m/s^2.
    delta, beta : float
        The constant angles of eq. (1), rad.
    horizontal_leg_length, central_leg_length : float
        Horizontal projection and length ``A1A4 = h / sin(beta)`` of each leg at the
        central configuration, m.
    initial_slider : float
        ``l1 = h / sin(beta) - l3``, m.
    central_position : ndarray, shape (3,)
        G at the central configuration, ``(0, 0, h)``, m.
    azimuths : ndarray, shape (3,)
        ``alpha_i``, rad.
    base_joints, platform_joint_offsets : ndarray, shape (3, 3)
        ``A1_i`` and ``A4_i - G`` in frame 0, m.
    central_leg_vectors : ndarray, shape (3, 3)
        ``A4 - A1`` at the central configuration, m.
    base_axis_vectors : ndarray, shape (3, 3)
        Unit first axis ``z1`` of each base joint, frame 0.
    base_joint_frames : ndarray, shape (3, 3, 3)
        Constant part of ``p10`` (eq. 2): ``p10^i = rot(z, phi10^i) base_joint_frames[i]``.
    cylinder_offsets : ndarray, shape (3,)
        ``beta_i``, so that ``phi21 = 0`` at the central configuration, rad.
    cylinder_frame_offsets : ndarray, shape (3, 3, 3)
        Constant part of ``p21`` (eq. 2): ``p21^i = rot(z, phi21^i) cylinder_frame_offsets[i]``.
    lagrange_constants : tuple of 3 LegConstants
        The constants of each leg's generated Lagrange equations.
    joint_limits : Limits
        The joint limits every solve checks (the manipulator's ``limits``, resolved:
        the stroke in m, angle ranges in degrees).
    viscous_friction, coulomb_friction : ndarray, shape (3,)
        Each actuator's friction, N s/m and N: its force is the rigid bodies' plus
        ``viscous * v32 + coulomb * sign(v32)``; zeros: none.
    """

    base_radius: float
    platform_radius: float
    height: float
    twist: float
    cylinder_length: float
    piston_length: float
    cylinder_mass: float
    piston_mass: float
    platform_mass: float
    cylinder_com: float
    piston_com: float
    cylinder_inertia: tuple[float, float, float]
    piston_inertia: tuple[float, float, float]
    cylinder_inertia_com: tuple[float, float, float]
    piston_inertia_com: tuple[float, float, float]
    platform_inertia: tuple[float, float, float]
    gravity: float
    gravity_vector: np.ndarray
    delta: float
    beta: float
    horizontal_leg_length: float
    central_leg_length: float
    initial_slider: float
    central_position: np.ndarray
    azimuths: np.ndarray
    base_joints: np.ndarray
    platform_joint_offsets: np.ndarray
    central_leg_vectors: np.ndarray
    base_axis_vectors: np.ndarray
    base_joint_frames: np.ndarray
    cylinder_offsets: np.ndarray
    cylinder_frame_offsets: np.ndarray
    lagrange_constants: tuple[LegConstants, LegConstants, LegConstants]
    joint_limits: Limits
    viscous_friction: np.ndarray = field(default_factory=lambda: np.zeros(3))
    coulomb_friction: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def has_friction(self) -> bool:
        """Whether any actuator has friction (none: the forces are the rigid bodies')."""
        return bool(np.any(self.viscous_friction) or np.any(self.coulomb_friction))


def base_axis_vectors(base_axis: str | tuple, azimuths: np.ndarray) -> np.ndarray:
    """Unit first axis ``z1`` of each base joint in frame 0; shape (3, 3)."""
    if base_axis == "vertical":
        return np.tile([0.0, 0.0, -1.0], (3, 1))  # eqs. (2)-(3): z1 = -z0
    if base_axis == "tangent":
        return np.stack([-np.sin(azimuths), np.cos(azimuths), np.zeros(3)], -1)
    axes = np.array(base_axis, dtype=float)
    return axes / np.linalg.norm(axes, axis=1, keepdims=True)


def base_joint_frames(axes: np.ndarray, central_legs: np.ndarray) -> np.ndarray:
    """Constant part of ``p10`` of eq. (2), one frame per leg; shape (3, 3, 3).

    Rows: ``x1`` along the leg's central direction projected normal to the base
    axis, ``y1 = z1 x x1``, ``z1`` the base axis; so that ``phi10 = 0`` at the
    central configuration. For vertical axes this is the paper's ``a_delta
    theta_3 a_alpha^i`` (eqs. 2-3).
    """
    frames = []
    for axis, leg in zip(axes, central_legs, strict=True):
        normal = leg - axis * (axis @ leg)
        with np.errstate(divide="ignore", invalid="ignore"):  # a leg along its axis: refused
            x1 = normal / np.linalg.norm(normal)  # by the manipulator's checks

        frames.append(np.stack([x1, cross(axis, x1), axis]))
    return np.stack(frames)


def cylinder_offsets(axes: np.ndarray, central_legs: np.ndarray) -> np.ndarray:
    """``beta_i``: the angle of each leg from the plane normal to its base axis at the
    central configuration, so that ``phi21 = 0`` there, rad; shape (3,).

    For vertical axes every ``beta_i`` is the ``beta`` of eq. (1).
    """
    along = np.einsum("ij,ij->i", central_legs, axes)
    normal = np.linalg.norm(central_legs - along[:, None] * axes, axis=1)
    return np.arctan2(-along, normal)


def inertia_about_com(
    moments: tuple[float, float, float], axis: int, mass: float, distance: float
) -> tuple[float, float, float]:
    """Principal moments about the centre of mass from those about a joint on the body's
    axis ``axis`` at ``distance`` (parallel axes), kg m^2."""
    shifted = np.array(moments, dtype=float)
    for k in range(3):
        if k != axis:
            shifted[k] -= mass * distance**2
    return tuple(float(v) for v in shifted)


def build_model(manipulator: Manipulator) -> Model:
    """The constant :class:`Model` of ``manipulator`` (eqs. 1-3)."""
    m = manipulator
    nu, r, l0, h = math.radians(m.twist_deg), m.platform_radius, m.base_radius, m.height
    horizontal = math.hypot(l0 - r * math.cos(nu), r * math.sin(nu))
    delta = math.atan2(r * math.sin(nu), l0 - r * math.cos(nu))  # eq. (1)
    # Eq. (1), r sin(nu) tan(beta) = h sin(delta), written as tan(beta) = h / horizontal
    # (r sin nu / sin delta is the horizontal leg length), which also holds for nu = 0.
    beta = math.atan2(h, horizontal)
    central_leg_length = h / math.sin(beta)  # A1A4 = h / sin(beta)
    central_position = np.array([0.0, 0.0, h])
    azimuths = np.array(LEG_AZIMUTHS)
    base_joints = l0 * np.stack([np.cos(azimuths), np.sin(azimuths), np.zeros(3)], -1)
    turned = azimuths + nu
    platform_offsets = r * np.stack([np.cos(turned), np.sin(turned), np.zeros(3)], -1)
    central_legs = central_position + platform_offsets - base_joints
    axes = base_axis_vectors(m.base_axis, azimuths)
    frames = base_joint_frames(axes, central_legs)
    offsets = cylinder_offsets(axes, central_legs)
    theta1 = rot_x(math.pi / 2.0)  # eq. (3)
    lagrange = tuple(
        LegConstants(
            float(offsets[leg]),
            m.piston_length,
            m.cylinder_mass,
            m.piston_mass,
            m.cylinder_com,
            m.piston_com,
            *m.cylinder_inertia,
            *m.piston_inertia,
            m.gravity,
            *(frames[leg] @ np.array([0.0, 0.0, 1.0])),  # +z0 in the base-joint frame
        )
        for leg in range(3)
    )
    return Model(
        base_radius=l0,
        platform_radius=r,
        height=h,
        twist=nu,
        cylinder_length=m.cylinder_length,
        piston_length=m.piston_length,
        cylinder_mass=m.cylinder_mass,
        piston_mass=m.piston_mass,
        platform_mass=m.platform_mass,
        cylinder_com=m.cylinder_com,
        piston_com=m.piston_com,
        cylinder_inertia=m.cylinder_inertia,
        piston_inertia=m.piston_inertia,
        cylinder_inertia_com=inertia_about_com(
            m.cylinder_inertia, 0, m.cylinder_mass, m.cylinder_com
        ),
        piston_inertia_com=inertia_about_com(m.piston_inertia, 2, m.piston_mass, m.piston_com),
        platform_inertia=m.platform_inertia,
        gravity=m.gravity,
        gravity_vector=np.array([0.0, 0.0, m.gravity]),
        delta=delta,
        beta=beta,
        horizontal_leg_length=horizontal,
        central_leg_length=central_leg_length,
        initial_slider=central_leg_length - m.piston_length,  # l1 = h / sin(beta) - l3
        central_position=central_position,
        azimuths=azimuths,
        base_joints=base_joints,
        platform_joint_offsets=platform_offsets,
        central_leg_vectors=central_legs,
        base_axis_vectors=axes,
        base_joint_frames=frames,
        cylinder_offsets=offsets,
        cylinder_frame_offsets=rot_z(offsets) @ theta1.T,  # a_beta theta_1^T, eq. (2)
        lagrange_constants=lagrange,
        joint_limits=m.limits,
        viscous_friction=friction_per_actuator(m.viscous_friction),
        coulomb_friction=friction_per_actuator(m.coulomb_friction),
    )


def as_model(manipulator: Manipulator | Model) -> Model:
    """The constant :class:`Model` of ``manipulator`` (a :class:`Model` passes through)."""
    return manipulator if isinstance(manipulator, Model) else manipulator.model
