"""Paths: the geometry of a motion of G without its timing, parameterized by arc length.

A path gives, at arc lengths ``s`` (m) from its start, the position ``p(s)`` of G (m), the
unit tangent ``dp/ds`` and the second derivative ``d2p/ds2`` (1/m: the curvature vector,
normal to the tangent). A timing ``s(t)`` then gives the motion: velocity ``p' s_dot``,
acceleration ``p'' s_dot^2 + p' s_ddot`` (docs/theory.md, "Cycle time").

The kinds here have exact arc lengths: :class:`LinePath`, :class:`ArcPath`,
:class:`HelixPath`, and :class:`ChainPath`, lines and arcs end to end (the straight
segments through waypoints, with circular blends at inner points). The curve through
points (a spline, arc length by quadrature) is :class:`~upu3.motion.path_curve.CurvePath`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ..errors import MotionError, show

# Two directions closer than this (rad) are one: no corner between the segments.
STRAIGHT_ANGLE = 1e-9


@dataclass(frozen=True)
class PathSamples:
    """A path sampled at N arc lengths.

    Attributes
    ----------
    arc_length : ndarray, shape (N,)
        ``s``, m, from the path's start.
    position : ndarray, shape (N, 3)
        ``p(s)``, G in frame 0 (z0 down), m.
    tangent : ndarray, shape (N, 3)
        ``dp/ds``, dimensionless, of unit length.
    curvature : ndarray, shape (N, 3)
        ``d2p/ds2``, 1/m, normal to the tangent.
    """

    arc_length: np.ndarray
    position: np.ndarray
    tangent: np.ndarray
    curvature: np.ndarray


@runtime_checkable
class Path(Protocol):
    """What a path provides."""

    @property
    def length(self) -> float:  # pragma: no cover - protocol
        """Arc length of the whole path, m."""
        ...

    def evaluate(self, arc_length: Any) -> PathSamples:  # pragma: no cover - protocol
        """Position, tangent and curvature at ``arc_length`` (N,) m."""
        ...

    def pieces(self) -> list[Path]:  # pragma: no cover - protocol
        """The smooth pieces between the points where G must stop (sharp corners)."""
        ...


def arc_lengths(value: Any, length: float) -> np.ndarray:
    """``value`` as a float array (N,) of arc lengths within ``[0, length]`` m, refused
    (naming the first one outside) otherwise."""
    s = np.atleast_1d(np.asarray(value, dtype=float))
    if s.ndim != 1:
        raise MotionError(f"arc_length: expected shape (N,), got {s.shape}")
    outside = ~((s >= -1e-12 * length) & (s <= length * (1.0 + 1e-12)))
    if np.any(outside):
        k = int(np.flatnonzero(outside)[0])
        raise MotionError(
            f"arc_length[{k}] = {show(s[k])} m: outside the path, [0, {show(length)}] m"
        )
    return np.clip(s, 0.0, length)


@dataclass(frozen=True)
class LinePath:
    """The straight segment from ``start`` to ``end`` (3 floats each, m)."""

    start: tuple[float, float, float]
    end: tuple[float, float, float]

    @property
    def length(self) -> float:
        """``|end - start|``, m."""
        return float(np.linalg.norm(np.subtract(self.end, self.start)))

    def evaluate(self, arc_length: Any) -> PathSamples:
        """Exact: ``p = start + s u``, ``dp/ds = u``, ``d2p/ds2 = 0``."""
        s = arc_lengths(arc_length, self.length)
        direction = np.subtract(self.end, self.start) / self.length
        return PathSamples(
            arc_length=s,
            position=np.asarray(self.start) + s[:, None] * direction,
            tangent=np.broadcast_to(direction, (s.size, 3)).copy(),
            curvature=np.zeros((s.size, 3)),
        )

    def pieces(self) -> list[Path]:
        """One smooth piece, itself."""
        return [self]


@dataclass(frozen=True)
class ArcPath:
    """A circular arc: ``p = center + r (cos(s/r) u + sin(s/r) v)``, ``0 <= s <= r angle``.

    ``u`` (from the centre to the start) and ``v`` (the direction of travel at the start)
    are orthonormal; ``radius`` m, ``angle`` rad."""

    center: tuple[float, float, float]
    u: tuple[float, float, float]
    v: tuple[float, float, float]
    radius: float
    angle: float

    @property
    def length(self) -> float:
        """``radius * angle``, m."""
        return self.radius * self.angle

    def evaluate(self, arc_length: Any) -> PathSamples:
        """Exact derivatives of the circle; ``|d2p/ds2| = 1 / radius``."""
        s = arc_lengths(arc_length, self.length)
        phi = s / self.radius
        c, n = np.cos(phi)[:, None], np.sin(phi)[:, None]
        u, v = np.asarray(self.u), np.asarray(self.v)
        return PathSamples(
            arc_length=s,
            position=np.asarray(self.center) + self.radius * (c * u + n * v),
            tangent=-n * u + c * v,
            curvature=-(c * u + n * v) / self.radius,
        )

    def pieces(self) -> list[Path]:
        """One smooth piece, itself."""
        return [self]


@dataclass(frozen=True)
class HelixPath:
    """The helix of :class:`~upu3.motion.helix.HelixMotion` without its timing.

    ``theta = 2 pi turns s / L``, ``p = center + (R cos theta, R sin theta, rise s / L)``
    with ``L = sqrt((2 pi R turns)^2 + rise^2)`` (m), the exact arc length."""

    center: tuple[float, float, float]
    radius: float
    turns: float
    rise: float

    @property
    def length(self) -> float:
        """``L``, m."""
        return math.hypot(2.0 * math.pi * self.radius * self.turns, self.rise)

    def evaluate(self, arc_length: Any) -> PathSamples:
        """Exact derivatives: ``|dp/ds| = 1`` since ``(R k)^2 + (rise / L)^2 = 1``."""
        L = self.length
        s = arc_lengths(arc_length, L)
        k = 2.0 * math.pi * self.turns / L  # d theta / ds, rad/m
        theta = k * s
        c, n = np.cos(theta), np.sin(theta)
        R, climb = self.radius, self.rise / L
        zero = np.zeros_like(s)
        return PathSamples(
            arc_length=s,
            position=np.asarray(self.center) + np.stack([R * c, R * n, climb * s], -1),
            tangent=np.stack([-R * k * n, R * k * c, zero + climb], -1),
            curvature=np.stack([-R * k * k * c, -R * k * k * n, zero], -1),
        )

    def pieces(self) -> list[Path]:
        """One smooth piece, itself."""
        return [self]


class ChainPath:
    """Lines and arcs end to end, each starting where the one before ends.

    Parameters
    ----------
    parts : sequence of paths
        The pieces, in order (each with ``length > 0``).
    stops : sequence of ints
        The indices ``k`` of the parts before which the tangent turns (a sharp corner):
        G must be at rest there, and :meth:`pieces` splits the chain there.
    """

    def __init__(self, parts: list[Any], stops: tuple[int, ...] = ()) -> None:
        self.parts = list(parts)
        self.stops = tuple(stops)
        self.knots = np.concatenate([[0.0], np.cumsum([part.length for part in self.parts])])

    def __repr__(self) -> str:
        return f"ChainPath({len(self.parts)} parts, {len(self.stops)} stops, {self.length!r} m)"

    @property
    def length(self) -> float:
        """Sum of the parts' lengths, m."""
        return float(self.knots[-1])

    def evaluate(self, arc_length: Any) -> PathSamples:
        """Each sample from the part it falls in (at a joint, the part that starts there)."""
        s = arc_lengths(arc_length, self.length)
        index = np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0, len(self.parts) - 1)
        position, tangent, curvature = (np.empty((s.size, 3)) for _ in range(3))
        for k in np.unique(index):
            mask = index == k
            local = np.clip(s[mask] - self.knots[k], 0.0, self.parts[k].length)
            part = self.parts[k].evaluate(local)
            position[mask], tangent[mask], curvature[mask] = (
                part.position,
                part.tangent,
                part.curvature,
            )
        return PathSamples(arc_length=s, position=position, tangent=tangent, curvature=curvature)

    def pieces(self) -> list[Path]:
        """The chains between the sharp corners (each a smooth path)."""
        bounds = [0, *self.stops, len(self.parts)]
        return [ChainPath(self.parts[a:b]) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]


def segments_path(points: Any, blend_radius: float = 0.0) -> ChainPath:
    """The straight segments through ``points`` (K + 1, 3) m, each inner corner rounded by
    a circular arc of ``blend_radius`` m tangent to both segments (0: a sharp corner, where
    G stops; points in a straight line make no corner).

    Raises
    ------
    MotionError
        Two consecutive points that coincide, a negative or non-finite radius, a blend that
        does not fit on its segments (naming the point, the room it needs and has), a blend
        at a point where the path turns back.
    """
    points = np.asarray(points, dtype=float)
    if not (math.isfinite(blend_radius) and blend_radius >= 0.0):
        raise MotionError(f"blend_radius = {show(blend_radius)}: must be a finite number >= 0 m")
    steps = np.diff(points, axis=0)
    lengths = np.linalg.norm(steps, axis=1)
    for k, size in enumerate(lengths):
        if not size > 0.0:
            raise MotionError(
                f"points[{k}] = {points[k].tolist()!r} and points[{k + 1}]: the same point, "
                "a path needs segments of length > 0"
            )
    directions = steps / lengths[:, None]
    trims = np.zeros(len(points))  # how much of each segment a blend at points[k] takes, m
    turns = np.zeros(len(points))
    for k in range(1, len(points) - 1):
        cosine = float(np.clip(directions[k - 1] @ directions[k], -1.0, 1.0))
        turns[k] = math.acos(cosine)
        if blend_radius > 0.0 and turns[k] > STRAIGHT_ANGLE:
            if turns[k] > math.pi - 1e-6:
                raise MotionError(
                    f"points[{k}] = {points[k].tolist()!r}: the path turns back there; no "
                    f"blend of radius {show(blend_radius)} m fits (use blend_radius = 0)"
                )
            trims[k] = blend_radius * math.tan(turns[k] / 2.0)
    for k, size in enumerate(lengths):
        if trims[k] + trims[k + 1] > size * (1.0 + 1e-12):
            at = " and ".join(f"points[{j}]" for j in (k, k + 1) if trims[j] > 0.0)
            raise MotionError(
                f"blend_radius = {show(blend_radius)} m: the blend at {at} needs "
                f"{show(float(trims[k] + trims[k + 1]))} m of the segment from points[{k}] to "
                f"points[{k + 1}], which is {show(float(size))} m long"
            )
    parts: list[Any] = []
    stops: list[int] = []
    for k, size in enumerate(lengths):
        start = points[k] + trims[k] * directions[k]
        end = points[k + 1] - trims[k + 1] * directions[k]
        if trims[k] + trims[k + 1] < size:
            parts.append(LinePath(tuple(start), tuple(end)))
        corner = k + 1
        if corner == len(points) - 1 or turns[corner] <= STRAIGHT_ANGLE:
            continue
        if blend_radius == 0.0:
            stops.append(len(parts))
            continue
        d1, d2 = directions[k], directions[k + 1]
        normal = d2 - (d1 @ d2) * d1
        normal /= np.linalg.norm(normal)
        center = end + blend_radius * normal
        parts.append(
            ArcPath(tuple(center), tuple(-normal), tuple(d1), blend_radius, float(turns[corner]))
        )
    return ChainPath(parts, tuple(stops))
