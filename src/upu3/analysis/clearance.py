"""The legs' clearance and the rods' buckling margin, along a motion or at poses.

Clearance: each leg is two capsules (``[collision]``), the cylinder on the segment ``A1``
to ``A1 + l2 u`` and the piston from the cylinder's end to ``A4``; the clearance of two
legs is the smallest distance between their capsules' axes less the two radii (m,
negative: they overlap), over the cylinder-cylinder, cylinder-piston and piston-piston
pairs. The distance of two segments is the closest-points computation of C. Ericson,
*Real-Time Collision Detection* (2005), sec. 5.1.9.

Buckling: each leg a pinned-pinned Euler column of length ``L = |A1 A4|`` with the solid
rod's second moment of area ``I = pi d^4 / 64``: ``P_cr = pi^2 E I / L^2``; the margin is
``P_cr / f`` where the leg is in compression (``f > 0`` pushes the piston out, so the leg
pushes on its ends), infinite otherwise.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.manipulator import Manipulator
from ..model.paper import LEG_NAMES

__all__ = [
    "LEG_PAIRS",
    "PAIR_NAMES",
    "buckling_margin",
    "critical_load",
    "leg_capsules",
    "leg_clearance",
    "segment_distance",
]

# The pairs of legs, (i, j), named AB, BC, CA.
LEG_PAIRS = ((0, 1), (1, 2), (2, 0))
PAIR_NAMES = tuple(LEG_NAMES[i] + LEG_NAMES[j] for i, j in LEG_PAIRS)


def segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """The smallest distance between the segments ``p1 q1`` and ``p2 q2``, m.

    Parameters
    ----------
    p1, q1, p2, q2 : ndarray, shape (..., 3)
        The segments' end points, m.

    Returns
    -------
    ndarray, shape (...)
        m. Degenerate segments (a point) are handled.
    """
    d1 = q1 - p1
    d2 = q2 - p2
    r = p1 - p2
    a = np.einsum("...i,...i->...", d1, d1)
    e = np.einsum("...i,...i->...", d2, d2)
    f = np.einsum("...i,...i->...", d2, r)
    c = np.einsum("...i,...i->...", d1, r)
    b = np.einsum("...i,...i->...", d1, d2)
    tiny = 1e-300
    with np.errstate(divide="ignore", invalid="ignore"):
        denominator = a * e - b * b  # >= 0; 0 for parallel segments
        s = np.where(denominator > tiny, np.clip((b * f - c * e) / denominator, 0.0, 1.0), 0.0)
        s_low = np.where(a > tiny, np.clip(-c / a, 0.0, 1.0), 0.0)  # nearest to p2
        s_high = np.where(a > tiny, np.clip((b - c) / a, 0.0, 1.0), 0.0)  # nearest to q2
        s = np.where(a > tiny, np.where(e > tiny, s, s_low), 0.0)
        t = np.where(e > tiny, (b * s + f) / e, 0.0)
        # t outside [0, 1]: clamp it and take s nearest that end of the second segment.
    s = np.where(t < 0.0, s_low, np.where(t > 1.0, s_high, s))
    t = np.clip(t, 0.0, 1.0)
    closest1 = p1 + s[..., None] * d1
    closest2 = p2 + t[..., None] * d2
    return np.linalg.norm(closest1 - closest2, axis=-1)


def leg_capsules(manipulator: Manipulator, position: np.ndarray) -> np.ndarray:
    """The axes of each leg's two capsules at the poses ``position`` (N, 3), m: shape
    (N, 3, 3 points, 3): per sample and leg ``A1``, the cylinder's end ``A1 + l2 u`` and
    ``A4``: the cylinder's capsule is its full length, the piston's runs from the
    cylinder's end to A4 (backwards, inside the cylinder, when A4 is the nearer)."""
    base = manipulator.base_joints  # (3, 3)
    tip = position[:, None, :] + manipulator.platform_joint_offsets  # A4, (N, 3, 3)
    leg = tip - base
    length = np.linalg.norm(leg, axis=-1, keepdims=True)
    cylinder_end = base + manipulator.cylinder_length * leg / length
    return np.stack([np.broadcast_to(base, tip.shape), cylinder_end, tip], axis=2)


def leg_clearance(manipulator: Manipulator, position: np.ndarray) -> np.ndarray:
    """Clearance of the pairs of legs AB, BC, CA at the poses ``position``, m.

    Parameters
    ----------
    manipulator : Manipulator
        With its ``[collision]`` section (``structure.cylinder_radius``, ``piston_radius``).
    position : ndarray, shape (N, 3)
        G, frame 0, m.

    Returns
    -------
    ndarray, shape (N, 3)
        The smallest distance of the two legs' capsule axes less the two radii, m
        (negative: the capsules overlap), for the pairs AB, BC, CA.
    """
    structure = manipulator.structure
    radius = np.array([structure.cylinder_radius, structure.piston_radius])
    points = leg_capsules(manipulator, position)
    pairs = []
    for i, j in LEG_PAIRS:
        gaps = []
        for part_i in (0, 1):  # 0: cylinder, 1: piston
            for part_j in (0, 1):
                distance = segment_distance(
                    points[:, i, part_i], points[:, i, part_i + 1],
                    points[:, j, part_j], points[:, j, part_j + 1],
                )  # fmt: skip
                gaps.append(distance - radius[part_i] - radius[part_j])
        pairs.append(np.min(gaps, axis=0))
    return np.stack(pairs, axis=-1)


def critical_load(manipulator: Manipulator, position: np.ndarray) -> np.ndarray:
    """Euler's load of each leg as a pinned-pinned column, ``pi^2 E I / L^2`` with
    ``I = pi d^4 / 64`` and ``L = |A1 A4|``, N; shape (N, 3). Needs ``[structure]``."""
    structure = manipulator.structure
    second_moment = math.pi * structure.rod_diameter**4 / 64.0  # m^4, solid round rod
    leg = position[:, None, :] + manipulator.platform_joint_offsets - manipulator.base_joints
    length_squared = np.einsum("nli,nli->nl", leg, leg)
    return math.pi**2 * structure.youngs_modulus * second_moment / length_squared


def buckling_margin(
    manipulator: Manipulator, position: np.ndarray, force: np.ndarray
) -> np.ndarray:
    """``P_cr / f`` for each leg in compression (``f > 0``, N), ``inf`` for one in tension or
    unloaded; shape (N, 3). Needs ``[structure]``."""
    load = critical_load(manipulator, position)
    with np.errstate(divide="ignore"):
        return np.where(force > 0.0, load / np.where(force > 0.0, force, 1.0), np.inf)
