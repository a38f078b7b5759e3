"""A helix about a vertical axis (a circle when it does not rise), with the quintic law.

:class:`HelixMotion` meets the contract of :class:`~upu3.motion.base.Motion`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..arrays import as_times
from ..errors import MotionError, show
from .base import MotionSamples, point, positive_duration, real_number
from .quintic import quintic


@dataclass(frozen=True)
class HelixMotion:
    """G on a helix about the vertical through ``center``, rest to rest.

    ``theta = 2 pi turns s(t / T)``, ``G = center + (R cos theta, R sin theta,
    rise s(t / T))`` with the quintic ``s`` (docs/theory.md, "Other trajectories"): G starts at
    ``center + (R, 0, 0)`` at rest and stops at rest after ``turns`` turns, having moved
    by ``rise`` along z0 (z0 points down: ``rise > 0`` goes down). A circle is
    ``rise = 0``.

    Parameters
    ----------
    center : sequence of 3 floats
        Centre of the helix at ``t = 0`` in frame 0, m.
    radius : float
        ``R``, m, finite and > 0.
    turns : float
        Number of turns, finite; theta grows from x0 towards y0 (negative: the other
        way).
    rise : float
        Displacement along z0 over the motion, m, finite.
    duration : float
        ``T``, s, finite and > 0.
    """

    center: tuple[float, float, float]
    radius: float
    turns: float
    rise: float
    duration: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", point("center", self.center))
        radius = real_number("radius", self.radius)
        if radius <= 0.0:
            raise MotionError(
                f"radius = {show(self.radius)}: must be > 0 m (for a straight line, use "
                'kind = "waypoints")'
            )
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "turns", real_number("turns", self.turns))
        object.__setattr__(self, "rise", real_number("rise", self.rise))
        object.__setattr__(self, "duration", positive_duration("duration", self.duration))
        # The largest acceleration, about R (2 pi turns)^2 (15/8)^2 / T^2 about the axis
        # and 10 sqrt(3) / 3 rise / T^2 along it (the quintic's largest curvature, 5.77),
        # must be finite; the entry that makes it overflow is named.
        spin = 2.0 * math.pi * abs(self.turns) * 1.875
        T = self.duration
        for name, size, what in (
            ("turns", self.radius * spin * spin, "the accelerations about the axis"),
            ("rise", abs(self.rise) * 6.0, "the accelerations along the axis"),
        ):
            if not math.isfinite(size):
                self._overflow(name, what)
            if not math.isfinite(size / T / T):
                self._overflow("duration", what)

    def _overflow(self, name: str, what: str) -> None:
        """Refuse the entry ``name`` whose size makes ``what`` overflow."""
        if name == "duration":
            raise MotionError(f"duration = {show(self.duration)} s: too short, {what} overflow")
        raise MotionError(
            f"{name} = {show(getattr(self, name))}: too large, {what} overflow over duration = "
            f"{show(self.duration)} s"
        )

    def evaluate(self, times: ArrayLike) -> MotionSamples:
        """Position (m), velocity (m/s) and acceleration (m/s^2) of G, exact derivatives,
        at ``times`` (N,) s; before 0 and after ``T`` G rests at the ends."""
        t = as_times(times)
        T = self.duration
        s, ds, dds = quintic(t / T, (T - t) / T)
        sweep = 2.0 * math.pi * self.turns  # rad per unit of s
        theta = sweep * s
        rate = sweep * ds / T  # d theta / dt, rad/s
        curvature = sweep * dds / (T * T)  # d2 theta / dt2, rad/s^2 (T * T: inf, not an error)
        c, n = np.cos(theta), np.sin(theta)
        R = self.radius
        position = np.asarray(self.center) + np.stack([R * c, R * n, self.rise * s], -1)
        velocity = np.stack([-R * n * rate, R * c * rate, self.rise * ds / T], -1)
        acceleration = np.stack(
            [
                -R * c * rate**2 - R * n * curvature,
                -R * n * rate**2 + R * c * curvature,
                self.rise * dds / (T * T),
            ],
            -1,
        )
        return MotionSamples(
            time=t, position=position, velocity=velocity + 0.0, acceleration=acceleration + 0.0
        )

    def pace_text(self, time: float) -> str:
        """What sets the speed (at any ``time``, s), for a message on a motion too fast."""
        return (
            f"trajectory.duration = {show(self.duration)} s is too short for "
            f"trajectory.turns = {show(self.turns)} of radius {show(self.radius)} m and "
            f"trajectory.rise = {show(self.rise)} m"
        )

    def to_dict(self) -> dict[str, Any]:
        """The ``[trajectory]`` table of this motion (JSON-able)."""
        return {
            "kind": "helix",
            "center": list(self.center),
            "radius": self.radius,
            "turns": self.turns,
            "rise": self.rise,
            "duration": self.duration,
        }
