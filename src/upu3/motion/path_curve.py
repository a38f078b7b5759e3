"""The smooth curve through points, reparameterized by arc length, and the path of a motion.

:class:`CurvePath` interpolates the points by a quintic spline in the chord-length parameter
``u`` (``scipy.interpolate.make_interp_spline``, ``k = 5``, not-a-knot ends; fewer points, a
lower degree), and measures its arc length ``s(u) = integral |dp/du| du`` by Gauss-Legendre
quadrature (8 nodes on each of 8 panels between two points: the integrand is smooth, the
sums agree to about 1e-15 relative). At an arc length ``s`` the parameter ``u`` is Newton's
root of ``s(u) = s``; then ``dp/ds = p_u / |p_u|`` and
``d2p/ds2 = (p_uu - (t . p_uu) t) / |p_u|^2`` exactly (``t`` the unit tangent).

:func:`path_from` gives the path of any trajectory kind.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import MotionError, show
from .base import Motion
from .cosine import CosineMotion
from .helix import HelixMotion
from .path import HelixPath, LinePath, Path, PathSamples, arc_lengths, segments_path
from .table import TableMotion
from .waypoints import WaypointMotion

PANELS = 8  # quadrature panels between two points
NODES, WEIGHTS = np.polynomial.legendre.leggauss(8)
SHAPES = ("segments", "spline")


class CurvePath:
    """The interpolating spline through ``points`` (K, 3) m, K >= 2, by arc length.

    Consecutive points must differ (``MotionError`` otherwise, naming them)."""

    def __init__(self, points: Any) -> None:
        from scipy.interpolate import make_interp_spline  # heavy: only when used

        points = np.array(points, dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 2:
            raise MotionError(
                f"points: expected at least 2 points (K, 3) m for a path, got shape {points.shape}"
            )
        chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
        if not np.all(chords > 0.0):
            k = int(np.flatnonzero(~(chords > 0.0))[0])
            raise MotionError(
                f"points[{k}] = {points[k].tolist()!r} and points[{k + 1}]: the same point, "
                "a path needs distinct consecutive points"
            )
        self.points = points
        self.parameter = np.concatenate([[0.0], np.cumsum(chords)])
        degree = min(5, len(points) - 1)
        self._curve = make_interp_spline(self.parameter, points, k=degree, axis=0)
        self._rate = self._curve.derivative(1)
        self._bend = self._curve.derivative(2)
        edges = np.linspace(self.parameter[:-1], self.parameter[1:], PANELS + 1, axis=1)
        self._edges = np.concatenate([edges[:, :-1].ravel(), [self.parameter[-1]]])
        panel_lengths = self._integral(self._edges[:-1], self._edges[1:])
        self._lengths = np.concatenate([[0.0], np.cumsum(panel_lengths)])

    def __repr__(self) -> str:
        return f"CurvePath({len(self.points)} points, {self.length!r} m)"

    def _speed(self, u: np.ndarray) -> np.ndarray:
        return np.linalg.norm(self._rate(u), axis=-1)

    def _integral(self, low: np.ndarray, high: np.ndarray) -> np.ndarray:
        """``integral |p_u| du`` from ``low`` to ``high`` (N,), m, Gauss-Legendre."""
        half, middle = (high - low) / 2.0, (high + low) / 2.0
        nodes = middle[:, None] + half[:, None] * NODES
        return half * (self._speed(nodes.ravel()).reshape(nodes.shape) @ WEIGHTS)

    @property
    def length(self) -> float:
        """Arc length of the curve, m."""
        return float(self._lengths[-1])

    def parameter_at(self, s: np.ndarray) -> np.ndarray:
        """The spline parameter ``u`` (m of chord) at arc lengths ``s`` (N,) m."""
        panel = np.clip(
            np.searchsorted(self._lengths, s, side="right") - 1, 0, self._edges.size - 2
        )
        low, high = self._edges[panel], self._edges[panel + 1]
        share = (s - self._lengths[panel]) / (self._lengths[panel + 1] - self._lengths[panel])
        u = low + share * (high - low)
        for _ in range(8):
            step = (self._lengths[panel] + self._integral(low, u) - s) / self._speed(u)
            u = np.clip(u - step, low, high)
            if np.all(np.abs(step) <= 1e-15 * (1.0 + self.parameter[-1])):
                break
        return u

    def evaluate(self, arc_length: Any) -> PathSamples:
        """Position, unit tangent and curvature vector at ``arc_length`` (N,) m."""
        s = arc_lengths(arc_length, self.length)
        u = self.parameter_at(s)
        rate, bend = self._rate(u), self._bend(u)
        speed = np.linalg.norm(rate, axis=-1)[:, None]
        tangent = rate / speed
        normal_part = bend - np.sum(tangent * bend, axis=-1)[:, None] * tangent
        position = self._curve(u)
        return PathSamples(
            arc_length=s, position=position, tangent=tangent, curvature=normal_part / speed**2
        )

    def pieces(self) -> list[Path]:
        """One smooth piece, itself."""
        return [self]


def path_from(trajectory: Motion, *, blend_radius: float = 0.0, shape: str = "segments") -> Path:
    """The path of a trajectory: its geometry without its timing, by arc length.

    Parameters
    ----------
    trajectory : Motion
        Eq. (4)'s cosine motion (its straight segment), waypoints, a helix, or a table
        (the curve through its positions).
    blend_radius : float
        Waypoints only, m: the radius of the circular arc that rounds each inner corner
        (default 0: sharp corners, where G stops).
    shape : str
        Waypoints only: ``"segments"`` (default, the straight segments the motion follows)
        or ``"spline"`` (the quintic spline through the points, a smooth curve).

    Returns
    -------
    Path
        With ``length`` (m), ``evaluate(arc_length)`` and ``pieces()``.

    Raises
    ------
    MotionError
        A path of one point or of zero length, two equal consecutive points, a blend that
        does not fit, an unknown shape, a trajectory kind without a path.
    """
    if shape not in SHAPES:
        raise MotionError(f"shape = {show(shape)}: must be one of {', '.join(SHAPES)}")
    if (blend_radius or shape != "segments") and not isinstance(trajectory, WaypointMotion):
        raise MotionError(
            "blend_radius and shape are options of a waypoint trajectory, not of "
            f"{type(trajectory).__name__}"
        )
    if isinstance(trajectory, CosineMotion):
        start = np.asarray(trajectory.start)
        if not np.any(trajectory.direction):
            raise MotionError(
                f"amplitude = {list(trajectory.amplitude)!r}: the motion stays at one point, "
                "a path needs a length > 0"
            )
        return LinePath(tuple(start), tuple(start + 2.0 * trajectory.direction))
    if isinstance(trajectory, WaypointMotion):
        if shape == "spline":
            return CurvePath(trajectory.points)
        return segments_path(trajectory.points, blend_radius)
    if isinstance(trajectory, HelixMotion):
        if trajectory.turns == 0.0 and trajectory.rise == 0.0:
            raise MotionError("turns = 0 and rise = 0: the helix stays at one point")
        return HelixPath(trajectory.center, trajectory.radius, trajectory.turns, trajectory.rise)
    if isinstance(trajectory, TableMotion):
        return _table_path(trajectory)
    raise MotionError(f"{type(trajectory).__name__}: no path for this kind of trajectory")


def _table_path(table: TableMotion) -> Path:
    """The curve through a table's positions, rows where G has not moved left out."""
    position = np.asarray(table.position)
    scale = float(np.max(np.abs(position))) + 1.0
    moved = np.linalg.norm(np.diff(position, axis=0), axis=1) > 1e-12 * scale
    kept = position[np.concatenate([[True], moved])]
    if len(kept) < 2:
        raise MotionError(
            f"trajectory table: G stays at {position[0].tolist()!r}, a path of one point"
        )
    return CurvePath(kept)
