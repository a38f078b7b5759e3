"""Joint limits met by a simulated motion: where it first reaches a limit of the
manipulator's ``[limits]`` (a slider's stroke, a universal joint's angle), found between
the integrator's steps, and the stop it makes (:class:`JointLimitStop`)."""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import LimitWarning, show_time
from ..kinematics.inverse import platform_offsets, universal_joint_angles
from ..model.constants import Model
from ..model.limits import LIMIT_FIELDS
from ..model.paper import LEG_NAMES
from .forces import SimulationError


class JointLimitStop(SimulationError):
    """A joint of the simulated motion reached a limit of the manipulator's ``[limits]``
    (a slider's stroke, a universal joint's angle): the simulation ends there.
    :attr:`time` is the instant it reaches the limit, :attr:`partial` the motion up to it."""


# Points of each integrator step, besides its end, at which the joints are compared with
# their limits (a joint that crosses a limit and comes back within one step is caught
# there); the crossing is then found by bisection of the dense output, to this tolerance.
LIMIT_PROBES = 8
CROSSING_TOLERANCE = 1e-12  # s


class LimitCrossing:
    """Where the simulated motion first reaches a joint limit: per integrator step, the
    joints ``phi10, phi21, lambda32`` (as inverse kinematics gives them, eqs. 1-3) of the
    states of the step's dense output, against ``Model.joint_limits``."""

    def __init__(
        self, model: Model, k: int, axis: np.ndarray | None, y0: np.ndarray, start: float
    ) -> None:
        self.model, self.k, self.axis = model, k, axis
        self.ranges = model.joint_limits.ranges()  # (3 joints, 2): rad, rad, m
        self.angles = model.joint_limits.angles_limited
        self.y0 = y0
        inside = self._margin(y0[None, :])
        self.inside = bool(inside[0] >= 0.0)  # a start beyond the limits: nothing to stop

    def _joints(self, states: np.ndarray) -> np.ndarray:
        """``[sample, leg, (phi10, phi21, lambda32)]`` of states (N, 2 k)."""
        q = states[:, : self.k]
        yaw = q[:, 3] if self.k == 4 else None
        position = q[:, :3]
        offset = platform_offsets(self.model, position.shape[0], yaw, self.axis)
        legs = position[:, None, :] + offset - self.model.base_joints
        sliders = np.linalg.norm(legs, axis=-1) - self.model.piston_length  # eq. (1)
        if self.angles:
            angles = universal_joint_angles(self.model, position, yaw, self.axis)
        else:
            angles = np.zeros(sliders.shape + (2,))
        return np.concatenate([angles, sliders[..., None]], -1)

    def _margins(self, states: np.ndarray) -> np.ndarray:
        """Distance of each joint inside its range (negative beyond); (N, 3 legs, 3)."""
        joints = self._joints(states)
        return np.minimum(joints - self.ranges[:, 0], self.ranges[:, 1] - joints)

    def _margin(self, states: np.ndarray) -> np.ndarray:
        return self._margins(states).reshape(states.shape[0], 9).min(axis=1)

    def find(self, t_old: float, t: float, interpolant) -> tuple[float, str] | None:
        """The first time in ``(t_old, t]`` at which a joint reaches its limit, and the
        words naming leg, joint, value and limit; None when none does."""
        if not self.inside:
            return None
        probes = np.linspace(t_old, t, LIMIT_PROBES + 1)[1:]
        states = np.array([interpolant(tp) for tp in probes])
        margin = self._margin(states)
        if np.all(margin >= 0.0):
            return None
        first = int(np.argmax(margin < 0.0))
        low = probes[first - 1] if first > 0 else t_old
        high = probes[first]
        while high - low > CROSSING_TOLERANCE * max(1.0, abs(high)):
            middle = 0.5 * (low + high)
            if self._margin(interpolant(middle)[None, :])[0] < 0.0:
                high = middle
            else:
                low = middle
        margins = self._margins(interpolant(high)[None, :])[0]
        leg, joint = divmod(int(np.argmin(margins)), 3)
        self.inside = False  # one stop (or, allowed, one warning) per simulation
        return high, self._words(leg, joint, interpolant(high)[None, :])

    def _words(self, leg: int, joint: int, state: np.ndarray) -> str:
        name, unit, what = LIMIT_FIELDS[joint]
        low, high = getattr(self.model.joint_limits, name)
        value = float(self._joints(state)[0, leg, joint])
        shown = np.degrees(value) if unit == "deg" else value
        side, bound = ("min", low) if abs(shown - low) < abs(shown - high) else ("max", high)
        kind = "stroke limit" if name == "stroke" else "limit"
        return (
            f"leg {LEG_NAMES[leg]} {what} = {float(f'{shown:.10g}')!r} {unit} reaches the "
            f"{kind} {side} = {float(bound)!r} {unit} (limits.{name} = "
            f"[{float(low)!r}, {float(high)!r}])"
        )

    def beyond_at_start(self) -> str | None:
        """The words naming the joint beyond its limit at the start, or None."""
        if self.inside:
            return None
        margins = self._margins(self.y0[None, :])[0]
        leg, joint = divmod(int(np.argmin(margins)), 3)
        return self._words(leg, joint, self.y0[None, :]).replace(" reaches the ", " is beyond the ")

    def warn(self, stop: tuple[float, str]) -> None:
        """With ``allow_limits``: say once where the motion passes a limit."""
        when, text = stop
        warnings.warn(
            LimitWarning(f"at t = {show_time(when)} s {text}; allowed, the simulation goes on"),
            stacklevel=4,
        )
