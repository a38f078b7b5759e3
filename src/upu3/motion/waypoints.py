"""Straight segments between waypoints, each with the rest-to-rest quintic law.

:class:`WaypointMotion` meets the contract of :class:`~upu3.motion.base.Motion`.
"""

from __future__ import annotations

import decimal
import fractions
import math
import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..arrays import as_times
from ..conditioning import NO_LIMITS
from ..errors import (
    MotionError,
    NearSingularWarning,
    SingularPoseError,
    UnreachablePoseError,
    show,
)
from ..kinematics.inverse import inverse_kinematics
from ..model.manipulator import Manipulator  # at run time: typing.get_type_hints resolves it
from ..model.paper import LEG_NAMES
from .base import MotionSamples, point, positive_duration
from .quintic import quintic


class WaypointMotion:
    """G along straight segments through ``points``, at rest at every point.

    Segment k goes from ``points[k]`` to ``points[k + 1]`` in ``durations[k]`` with
    ``G = P_k + s(tau) (P_{k+1} - P_k)``, ``tau = (t - t_k) / d_k`` and the quintic
    ``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` (docs/theory.md, "Other trajectories"):
    velocity and acceleration are exactly zero at every waypoint, so the forces there are
    the static ones.

    Parameters
    ----------
    points : sequence of K + 1 sequences of 3 floats
        Positions of G in frame 0 (z0 down), m; K >= 1.
    durations : sequence of K floats
        Duration of each segment, s, each finite and > 0.
    manipulator : Manipulator, optional
        When given, every waypoint is checked with the inverse kinematics: one it cannot
        reach (or a singular one) is refused, naming the point and the leg.

    Raises
    ------
    MotionError
        Naming the entry at fault: ``points[2] = [...]: out of reach: leg B ...``,
        ``durations[1] = 0: must be a finite number > 0 s``, a wrong count or shape.
    """

    def __init__(
        self,
        points: Any,
        durations: Any,
        manipulator: Manipulator | None = None,
    ) -> None:
        if isinstance(points, np.ndarray):
            points = points.tolist()
        if not isinstance(points, list | tuple) or len(points) < 2:
            raise MotionError(
                f"points = {show(points, 50)}: expected a list of at least 2 points [x, y, z] (m)"
            )
        self.points = np.array([point(f"points[{k}]", p) for k, p in enumerate(points)])
        self.points.flags.writeable = False
        if isinstance(durations, np.ndarray):
            durations = durations.tolist()
        segments = len(points) - 1
        if not isinstance(durations, list | tuple) or len(durations) != segments:
            count = len(durations) if isinstance(durations, list | tuple) else "no list"
            raise MotionError(
                f"durations = {show(durations, 50)}: expected {segments} duration(s) in s, one "
                f"per segment between the {len(points)} points (got {count})"
            )
        self.durations = np.array(
            [positive_duration(f"durations[{k}]", d) for k, d in enumerate(durations)]
        )
        self.durations.flags.writeable = False
        knots = breakpoints(self.durations)
        if not np.isfinite(knots[-1]):
            raise MotionError(f"durations = {show(durations, 50)}: their sum overflows")
        self.knots = knots  # t_k, s: when G is at points[k]
        self.knots.flags.writeable = False
        if manipulator is not None:
            check_reachable(manipulator, self.points, "points")

    def __repr__(self) -> str:
        points, durations = self.points.tolist(), self.durations.tolist()
        return f"WaypointMotion(points={points!r}, durations={durations!r})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, WaypointMotion):
            return NotImplemented
        return np.array_equal(self.points, other.points) and np.array_equal(
            self.durations, other.durations
        )

    __hash__ = None  # type: ignore[assignment]  # compared by value, as arrays

    @property
    def duration(self) -> float:
        """Sum of the segments' durations, s."""
        return float(self.knots[-1])

    def evaluate(self, times: ArrayLike) -> MotionSamples:
        """Position (m), velocity (m/s) and acceleration (m/s^2) of G, exact derivatives of
        the quintic law, at ``times`` (N,) s; before 0 and after the end G rests at the
        first and last point."""
        t = as_times(times)
        last = len(self.durations) - 1
        segment = np.clip(np.searchsorted(self.knots, t, side="right") - 1, 0, last)
        d = self.durations[segment]
        tau = (t - self.knots[segment]) / d
        rest = (self.knots[segment + 1] - t) / d  # 1 - tau, exactly 0 at the segment's end
        s, ds, dds = quintic(tau, rest)
        step = self.points[segment + 1] - self.points[segment]
        return MotionSamples(
            time=t,
            position=self.points[segment] + s[:, None] * step,
            velocity=(ds / d)[:, None] * step + 0.0,
            acceleration=(dds / d**2)[:, None] * step + 0.0,
        )

    def pace_text(self, time: float) -> str:
        """What sets the speed at ``time`` (s), for a message on a motion too fast: the
        duration of the segment then, ``trajectory.durations[k] = 1e-12 s is too short``."""
        last = len(self.durations) - 1
        k = int(np.clip(np.searchsorted(self.knots, time, side="right") - 1, 0, last))
        return (
            f"trajectory.durations[{k}] = {show(self.durations[k])} s is too short for the "
            f"segment from points[{k}] to points[{k + 1}]"
        )

    def to_dict(self) -> dict[str, Any]:
        """The ``[trajectory]`` table of this motion (JSON-able)."""
        return {
            "kind": "waypoints",
            "points": self.points.tolist(),
            "durations": self.durations.tolist(),
        }


def breakpoints(durations: np.ndarray) -> np.ndarray:
    """``t_k``, the times of the points of segments of ``durations`` (K,) s: 0 and the
    running sums, each summed exactly (as :func:`math.fsum` does) and rounded to the
    decimals the durations are written with, so that they are the numbers a user adds up
    (0.7, 0.6, 0.9 end at 2.2, not 2.1999999999999997); shape (K + 1,), s."""
    decimals = max(_decimals(float(d)) for d in durations)
    knots, exact = [0.0], fractions.Fraction(0)
    for d in durations.tolist():
        exact += fractions.Fraction(d)
        try:
            total = float(exact)
        except OverflowError:
            total = math.inf
        rounded = round(total, decimals) if math.isfinite(total) else total
        # The rounding mends the durations' own representation errors, nothing more.
        knots.append(rounded if abs(rounded - total) <= 1e-12 * total else total)
    return np.array(knots)


def _decimals(number: float) -> int:
    """The digits after the point of ``number`` written shortest (``repr``): 0.7 -> 1,
    1e-05 -> 5, 2.0 -> 0."""
    exponent = decimal.Decimal(repr(number)).as_tuple().exponent
    return max(0, -exponent) if isinstance(exponent, int) else 0


def check_reachable(manipulator: Manipulator, points: np.ndarray, name: str) -> None:
    """Refuse the first of ``points`` (K, 3) m that the inverse kinematics of
    ``manipulator`` cannot reach, or finds singular, naming ``name[k]`` and the leg."""
    centres = manipulator.base_joints - manipulator.platform_joint_offsets  # A1 - (A4 - G)
    for k, position in enumerate(points):
        far = _beyond_reach(manipulator, centres, position)
        if far:
            raise MotionError(f"{name}[{k}] = {position.tolist()!r}: out of reach: {far}")
        try:
            # Reach first (no condition limit), then the singularities: a point out of reach
            # has no joint angles whose conditioning would mean anything. A point far away
            # (1e300 m) gives an infinite leg length: out of reach, without NumPy's warning.
            with warnings.catch_warnings(), np.errstate(over="ignore", invalid="ignore"):
                warnings.simplefilter("ignore", NearSingularWarning)  # solve warns of those
                inverse_kinematics(manipulator, position[None, :], condition_limits=NO_LIMITS)
                inverse_kinematics(manipulator, position[None, :])
        except (UnreachablePoseError, SingularPoseError) as error:
            what = "out of reach" if isinstance(error, UnreachablePoseError) else "singular"
            # The message names "position[0] = [...] at sample 0: "; keep what follows.
            detail = str(error).split("sample 0: ", 1)[-1]
            raise MotionError(f"{name}[{k}] = {position.tolist()!r}: {what}: {detail}") from None


def _beyond_reach(manipulator: Manipulator, centres: np.ndarray, position: np.ndarray) -> str:
    """Why G at ``position`` (3,) m is farther from a leg's base joint than the leg can
    stretch (``|A1A4| = lambda32 + l3`` with ``lambda32 <= l2``), or '' when no leg is;
    the distance is computed scaled, so that a point as far as 1e308 m is measured too."""
    for leg, centre in enumerate(centres):
        gap = position - centre
        largest = float(np.max(np.abs(gap)))
        length = largest * float(np.linalg.norm(gap / largest)) if largest > 0.0 else 0.0
        slider = length - manipulator.piston_length  # lambda32 = |A1A4| - l3
        if slider > manipulator.cylinder_length:
            return (
                f"leg {LEG_NAMES[leg]} cannot reach it, slider position lambda32 = "
                f"{slider!r} m is above cylinder_length = {manipulator.cylinder_length!r} m "
                "(the piston would leave its cylinder)"
            )
    return ""
