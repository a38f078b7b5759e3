"""The constant models of many designs at once: the fast path of a sweep.

Building one :class:`~upu3.model.manipulator.Manipulator` (checks, then
:func:`~upu3.model.constants.build_model`, then the kernel's packing) costs a few hundred
microseconds of small NumPy calls, more than the compiled kernel spends on a 241-sample
trajectory. :func:`stacked_models` does the same arithmetic (eqs. 1-3) for D designs in
one pass of (D, ...) arrays and writes the kernel's packed rows directly.

It only vouches for designs that are plainly valid: every check of the manipulator
(centres of mass on their bodies, physical inertia, no leg along its base axis, the
central configuration away from a singularity and within the cylinder) is made here
with a safety margin, and a design near any limit is left to the ordinary path, which
raises the manipulator's own error for it. ``tests/test_sweep.py`` compares the packed
rows with :class:`~upu3.dynamics.kernel.algebra.PackedModel` design by design.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..conditioning import DEFAULT_LIMITS, SINGULAR_TOLERANCE, ConditionLimits, actuation_condition
from ..dynamics.kernel import algebra as ka
from ..model.checks import LIMITS, DerivedFloat, DerivedMoments
from ..model.constants import LegConstants, Model
from ..model.manipulator import Manipulator
from ..model.paper import LEG_AZIMUTHS
from ..spatial import cross, rot_x

# The scalar parameters of a manipulator that a sweep may vary on the fast path.
SCALARS = (
    "base_radius",
    "platform_radius",
    "height",
    "twist_deg",
    "cylinder_length",
    "piston_length",
    "cylinder_mass",
    "piston_mass",
    "platform_mass",
    "cylinder_com",
    "piston_com",
    "gravity",
)
# A design this close (relative) to a limit of the manipulator's checks goes the
# ordinary way, so that the fast path never accepts what the checks would refuse.
MARGIN = 1e-9


@dataclass(frozen=True)
class StackedModels:
    """The packed models of D designs.

    Attributes
    ----------
    packed : ndarray, shape (D, PACKED_SIZE)
        Each design's :attr:`~upu3.dynamics.kernel.algebra.PackedModel.array`.
    clear : ndarray of bool, shape (D,)
        The designs the fast path vouches for (the others: build them the ordinary way).
    central_position : ndarray, shape (D, 3)
        G at each central configuration, m.
    base_joints, platform_joint_offsets : ndarray, shape (D, 3, 3)
        ``A1_i`` and ``A4_i - G``, frame 0, m.
    """

    packed: np.ndarray
    clear: np.ndarray
    central_position: np.ndarray
    base_joints: np.ndarray
    platform_joint_offsets: np.ndarray
    parameters: dict[str, np.ndarray]
    base: Manipulator

    def constants(self, design: int) -> Model:
        """The :class:`~upu3.model.constants.Model` of design ``design`` (a row index), from
        the arrays computed here: the numbers :func:`~upu3.model.constants.build_model`
        gives the ordinary path (``tests/test_sweep.py`` compares every field)."""
        p, d = self.parameters, design

        def number(name: str) -> float:
            return float(p[name][d])

        def moments(name: str) -> tuple[float, float, float]:
            return tuple(p[name][d].tolist())

        legs = self.packed[d, : 3 * ka.LEG_STRIDE].reshape(3, ka.LEG_STRIDE)
        # The scalars of eq. (1) by math, as build_model computes them.
        l0, r, h = number("base_radius"), number("platform_radius"), number("height")
        nu = math.radians(number("twist_deg"))
        horizontal = math.hypot(l0 - r * math.cos(nu), r * math.sin(nu))
        beta = math.atan2(h, horizontal)
        central_leg_length = h / math.sin(beta)
        return Model(
            base_radius=number("base_radius"),
            platform_radius=number("platform_radius"),
            height=number("height"),
            twist=nu,
            cylinder_length=number("cylinder_length"),
            piston_length=number("piston_length"),
            cylinder_mass=number("cylinder_mass"),
            piston_mass=number("piston_mass"),
            platform_mass=number("platform_mass"),
            cylinder_com=number("cylinder_com"),
            piston_com=number("piston_com"),
            cylinder_inertia=moments("cylinder_inertia"),
            piston_inertia=moments("piston_inertia"),
            cylinder_inertia_com=moments("cylinder_inertia_com"),
            piston_inertia_com=moments("piston_inertia_com"),
            platform_inertia=moments("platform_inertia"),
            gravity=number("gravity"),
            gravity_vector=np.array([0.0, 0.0, number("gravity")]),
            delta=math.atan2(r * math.sin(nu), l0 - r * math.cos(nu)),
            beta=beta,
            horizontal_leg_length=horizontal,
            central_leg_length=central_leg_length,
            initial_slider=central_leg_length - number("piston_length"),
            central_position=self.central_position[d].copy(),
            azimuths=np.array(LEG_AZIMUTHS),
            base_joints=self.base_joints[d].copy(),
            platform_joint_offsets=self.platform_joint_offsets[d].copy(),
            central_leg_vectors=p["central_leg_vectors"][d].copy(),
            base_axis_vectors=self.base.model.base_axis_vectors,
            base_joint_frames=p["base_joint_frames"][d].copy(),
            cylinder_offsets=legs[:, ka.L_BETA].copy(),
            cylinder_frame_offsets=p["cylinder_frame_offsets"][d].copy(),
            lagrange_constants=tuple(
                LegConstants(*legs[leg, ka.L_LAGRANGE :].tolist()) for leg in range(3)
            ),
            joint_limits=self.base.limits.resolved(number("cylinder_length")),
        )


def _moments_problem(moments: np.ndarray) -> np.ndarray:
    """Where principal moments (D, 3) are not plainly physical (see ``_inertia_problem``)."""
    total = moments.sum(axis=1)
    slack = np.min(total[:, None] - 2.0 * moments, axis=1)  # each <= the sum of the others
    return ~(
        (moments.max(axis=1) < LIMITS["inertia"] * (1 - MARGIN))
        & (moments.min(axis=1) > 0.0)
        & (slack >= -0.5e-12 * total)  # the check allows 1e-12 * total
    )


def stacked_models(
    base: Manipulator,
    values: dict[str, np.ndarray],
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
) -> StackedModels:
    """The packed models of the designs that replace attributes of ``base``.

    Parameters
    ----------
    base : Manipulator
        The base model; its base axes, inertia tensors and every attribute not in
        ``values`` are every design's. A default derived from other parameters (a centre
        of mass at mid-length, the platform's disc inertia) is derived per design.
    values : dict of str to ndarray, shape (D,)
        Attribute (one of :data:`SCALARS`) -> its value in each design (SI units, as the
        constructor takes them).
    condition_limits : ConditionLimits
        Packed with each model, as :class:`~upu3.dynamics.kernel.algebra.PackedModel`.
    """
    count = len(next(iter(values.values()))) if values else 1

    def column(name: str) -> np.ndarray:
        if name in values:
            return np.asarray(values[name], dtype=float)
        return np.full(count, float(getattr(base, name)))

    p = {name: column(name) for name in SCALARS if name not in ("cylinder_com", "piston_com")}
    for name, length in (("cylinder_com", "cylinder_length"), ("piston_com", "piston_length")):
        derived = isinstance(getattr(base, name), DerivedFloat) and name not in values
        p[name] = p[length] / 2.0 if derived else column(name)
    clear = np.ones(count, dtype=bool)
    for name, length in (("cylinder_com", "cylinder_length"), ("piston_com", "piston_length")):
        clear &= (p[name] >= 0.0) & (p[name] <= p[length])
    j2 = np.tile(np.array(base.cylinder_inertia, dtype=float), (count, 1))
    j3 = np.tile(np.array(base.piston_inertia, dtype=float), (count, 1))
    # The moments about each centre of mass (inertia_about_com) must be physical.
    j2_com = j2 - (p["cylinder_mass"] * p["cylinder_com"] ** 2)[:, None] * [0.0, 1.0, 1.0]
    j3_com = j3 - (p["piston_mass"] * p["piston_com"] ** 2)[:, None] * [1.0, 1.0, 0.0]
    clear &= ~_moments_problem(j2_com) & ~_moments_problem(j3_com)
    if isinstance(base.platform_inertia, DerivedMoments):
        disc = p["platform_mass"] * p["platform_radius"] ** 2  # uniform disc of radius r
        platform = np.stack([disc / 4.0, disc / 4.0, disc / 2.0], -1)
    else:
        platform = np.tile(np.array(base.platform_inertia, dtype=float), (count, 1))
    clear &= ~_moments_problem(platform)

    # build_model, eqs. (1)-(3), for every design at once.
    nu = np.radians(p["twist_deg"])
    r, l0, h = p["platform_radius"], p["base_radius"], p["height"]
    horizontal = np.hypot(l0 - r * np.cos(nu), r * np.sin(nu))
    beta = np.arctan2(h, horizontal)  # eq. (1), tan(beta) = h / horizontal
    central_leg_length = h / np.sin(beta)
    initial_slider = central_leg_length - p["piston_length"]  # l1 = h / sin(beta) - l3
    azimuths = np.array(LEG_AZIMUTHS)
    base_joints = l0[:, None, None] * np.stack(
        [np.cos(azimuths), np.sin(azimuths), np.zeros(3)], -1
    )
    turned = azimuths + nu[:, None]
    circle = np.stack([np.cos(turned), np.sin(turned), np.zeros((count, 3))], -1)
    offsets = r[:, None, None] * circle
    central = np.stack([np.zeros(count), np.zeros(count), h], -1)
    legs = central[:, None, :] + offsets - base_joints
    axes = np.asarray(base.base_axis_vectors, dtype=float)  # (3, 3), every design's
    # The products as base_joint_frames and cylinder_offsets make them, to the last bit
    # (a 3-vector dot product by matmul, the rows of a (3, 3) einsum and norm by einsum).
    dot = (legs[..., None, :] @ axes[:, :, None])[..., 0, 0]
    normal = legs - axes * dot[..., None]
    x1 = normal / np.sqrt((normal[..., None, :] @ normal[..., :, None])[..., 0])
    frames = np.stack([x1, cross(axes, x1), np.broadcast_to(axes, x1.shape)], 2)
    rows = legs.reshape(-1, 3)
    along = np.einsum("ij,ij->i", rows, np.tile(axes, (count, 1))).reshape(count, 3)
    normal_length = np.linalg.norm(legs - along[..., None] * axes, axis=2)
    cylinder_offsets = np.arctan2(-along, normal_length)
    c, s = np.cos(cylinder_offsets), np.sin(cylinder_offsets)
    zero, one = np.zeros_like(c), np.ones_like(c)
    # rot_z(beta_i) @ rot_x(pi / 2).T, eq. (2)
    theta1_t = rot_x(math.pi / 2.0).T  # eq. (3), as build_model has it (cos = 6e-17)
    rot = np.stack(
        [np.stack([c, s, zero], -1), np.stack([-s, c, zero], -1), np.stack([zero, zero, one], -1)],
        -2,
    )
    cylinder_frames = rot @ theta1_t

    unit_legs = legs / central_leg_length[:, None, None]
    clear &= np.all(np.abs(np.einsum("dij,ij->di", unit_legs, axes)) < 1.0 - 1e-9, axis=1)
    condition = actuation_condition(unit_legs)
    clear &= condition < DEFAULT_LIMITS.error * (1.0 - MARGIN)
    length = p["cylinder_length"]
    clear &= (initial_slider > MARGIN * length) & (initial_slider < length * (1.0 - MARGIN))
    clear &= np.all(np.isfinite(frames), axis=(1, 2, 3)) & np.isfinite(beta)

    packed = np.empty((count, ka.PACKED_SIZE))
    leg_part = packed[:, : 3 * ka.LEG_STRIDE].reshape(count, 3, ka.LEG_STRIDE)
    leg_part[:, :, ka.L_BASE_JOINT : ka.L_BASE_JOINT + 3] = base_joints
    leg_part[:, :, ka.L_PLATFORM_OFFSET : ka.L_PLATFORM_OFFSET + 3] = offsets
    leg_part[:, :, ka.L_BASE_FRAME : ka.L_BASE_FRAME + 9] = frames.reshape(count, 3, 9)
    leg_part[:, :, ka.L_CYLINDER_FRAME : ka.L_CYLINDER_FRAME + 9] = cylinder_frames.reshape(
        count, 3, 9
    )
    leg_part[:, :, ka.L_BETA] = cylinder_offsets
    leg_part[:, :, ka.L_COS_BETA] = c
    leg_part[:, :, ka.L_SIN_BETA] = s
    down = frames @ np.array([0.0, 0.0, 1.0])  # +z0 in the base-joint frame, as build_model
    # LegConstants, in their order: beta, l3, m2, m3, c2, c3, J2 (3), J3 (3), g, k (3).
    constants = [
        cylinder_offsets,
        *(
            np.broadcast_to(p[name][:, None], (count, 3))
            for name in ("piston_length", "cylinder_mass", "piston_mass")
        ),
        *(np.broadcast_to(p[name][:, None], (count, 3)) for name in ("cylinder_com", "piston_com")),
        *(np.broadcast_to(j2[:, None, k], (count, 3)) for k in range(3)),
        *(np.broadcast_to(j3[:, None, k], (count, 3)) for k in range(3)),
        np.broadcast_to(p["gravity"][:, None], (count, 3)),
        *(down[:, :, k] for k in range(3)),
    ]
    leg_part[:, :, ka.L_LAGRANGE :] = np.stack(constants, -1)
    packed[:, ka.C_PISTON_LENGTH] = p["piston_length"]
    packed[:, ka.C_CYLINDER_LENGTH] = p["cylinder_length"]
    packed[:, ka.C_CYLINDER_MASS] = p["cylinder_mass"]
    packed[:, ka.C_PISTON_MASS] = p["piston_mass"]
    packed[:, ka.C_PLATFORM_MASS] = p["platform_mass"]
    packed[:, ka.C_CYLINDER_COM] = p["cylinder_com"]
    packed[:, ka.C_PISTON_COM] = p["piston_com"]
    packed[:, ka.C_CYLINDER_INERTIA : ka.C_CYLINDER_INERTIA + 3] = j2
    packed[:, ka.C_PISTON_INERTIA : ka.C_PISTON_INERTIA + 3] = j3
    packed[:, ka.C_GRAVITY] = p["gravity"]
    packed[:, ka.C_ERROR_LIMIT] = condition_limits.error
    packed[:, ka.C_WARNING_LIMIT] = condition_limits.warning
    packed[:, ka.C_VIRTUAL_LIMIT] = 1.0 / SINGULAR_TOLERANCE
    # The joint limits (Limits.ranges() of each design's resolved limits): the base's
    # angle ranges, and its stroke, or the default [0, l2] derived from each l2.
    ranges = np.broadcast_to(base.limits.ranges(), (count, 3, 2)).copy()
    if base.limits.stroke_derived:
        ranges[:, 2, 0], ranges[:, 2, 1] = 0.0, length
    else:  # a stroke given: it must fit each cylinder (else the manipulator refuses)
        clear &= base.limits.stroke[1] <= length * (1.0 - MARGIN)
    packed[:, ka.C_JOINT_LIMITS : ka.C_JOINT_LIMITS + 6] = ranges.reshape(count, 6)
    packed[:, ka.C_ANGLES_LIMITED] = 1.0 if base.limits.angles_limited else 0.0
    packed[:, ka.C_FORCE_LIMIT] = ka.FORCE_LIMIT
    ka.PackedModel.pack_friction(packed, base.model)  # the base's actuators (friction is not swept)
    clear &= np.all(np.isfinite(packed[:, : ka.C_JOINT_LIMITS]), axis=1)  # limits may be inf
    # Read-only, as a PackedModel's array: numba compiles the kernel anew for each kind of
    # array, and a writable one made every worker of a fresh cache compile its own
    # version of the batch loop (minutes of processor time each) beside the one every
    # solve uses.
    packed.flags.writeable = False
    parameters = p | {
        "cylinder_inertia": j2,
        "piston_inertia": j3,
        "cylinder_inertia_com": j2_com,
        "piston_inertia_com": j3_com,
        "platform_inertia": platform,
        "central_leg_vectors": legs,
        "base_joint_frames": frames,
        "cylinder_frame_offsets": cylinder_frames,
    }
    return StackedModels(packed, clear, central, base_joints, offsets, parameters, base)
