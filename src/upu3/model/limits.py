"""Joint limits of the manipulator: the sliders' stroke and the universal joints' angle
ranges (the ``[limits]`` section of the TOML file), and the actuators' largest force,
which ``upu3 retime`` and ``upu3 excite`` take as their default force limit (no solve
checks it: a force beyond it is a sizing result, not an impossible pose).

A :class:`Limits` is frozen and checked when built; :class:`~upu3.model.manipulator.Manipulator`
holds one as ``limits`` (the stroke's default, ``[0, l2]``, derived from the cylinder's
length) and every solve checks the joints against it
(:func:`upu3.kinematics.limits.check_joint_limits`, and the compiled kernel).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ConfigError, show
from .checks import _number

# The fields of a Limits: (attribute, unit, what it limits), in the order of the joints of
# a leg (joint_position[..., 0:3]: phi10, phi21, lambda32).
LIMIT_FIELDS = (
    ("phi10_deg", "deg", "universal-joint angle phi10"),
    ("phi21_deg", "deg", "universal-joint angle phi21"),
    ("stroke", "m", "slider position lambda32"),
)
# Angles are those of atan2 (eq. 2), less the constant beta_i for phi21: no range needs more.
ANGLE_BOUND = 360.0  # deg
# A force limit beyond this is no actuator's (the compiled kernel refuses forces beyond it).
FORCE_BOUND = 1e13  # N


class _DerivedRange(tuple):
    """The stroke's default, ``(0, l2)``, derived from the cylinder's length: derived again
    when passed back to a manipulator (``dataclasses.replace(m, cylinder_length=1.1)``
    moves it with the cylinder)."""

    __slots__ = ()


@dataclass(frozen=True)
class Limits:
    """The joint limits every solve checks, each a ``(min, max)`` pair or None.

    Parameters
    ----------
    stroke : (float, float) or None
        Range of each slider position ``lambda32`` (``result.joint_position[..., 2]``), m:
        ``0 <= min < max <= l2``. None: ``(0, l2)``, the piston's joint stays inside the
        cylinder (the manipulator derives it; a pose beyond it cannot be assembled and is
        refused as unreachable whatever the limits).
    phi10_deg : (float, float) or None
        Range of the first angle of each leg's base universal joint, ``phi10``, about its
        first (base-fixed) axis (``joint_position[..., 0]``), degrees; 0 at the central
        configuration. None: unlimited.
    phi21_deg : (float, float) or None
        Range of the second angle, ``phi21``, about the joint's second axis
        (``joint_position[..., 1]``), degrees; 0 at the central configuration. None:
        unlimited.
    force : (float, float, float) or None
        The largest force ``|f_i|`` of each actuator A, B, C, N (a single number is given
        to all three), each > 0: the default ``force_limit`` of :func:`upu3.retime` and
        :func:`upu3.exciting_trajectory`; no solve checks it. None: none.

    Notes
    -----
    In a message and in the TOML file each is named ``limits.<field>``
    (``limits.stroke = [0.1, 0.9]``). Angles lie within +-360 degrees.
    """

    stroke: tuple[float, float] | None = None
    phi10_deg: tuple[float, float] | None = None
    phi21_deg: tuple[float, float] | None = None
    force: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.force is not None:
            object.__setattr__(self, "force", per_actuator_force("limits.force", self.force))
        for name, unit, _ in LIMIT_FIELDS:
            raw = getattr(self, name)
            if raw is None:
                continue
            bound = ANGLE_BOUND if unit == "deg" else None
            pair = checked_range(f"limits.{name}", raw, unit, bound)
            if isinstance(raw, _DerivedRange):
                pair = _DerivedRange(pair)
            object.__setattr__(self, name, pair)

    @classmethod
    def of(cls, value: Limits | Mapping[str, Any] | None) -> Limits:
        """``value`` as a :class:`Limits`: one passes through, a mapping gives its fields
        (``{"stroke": [0.1, 0.9]}``, the ``[limits]`` table), None no limit."""
        if value is None:
            return cls()
        if isinstance(value, Limits):
            return value
        if isinstance(value, Mapping):
            known = [name for name, _, _ in LIMIT_FIELDS] + ["force"]
            for key in value:
                if key not in known:
                    raise ConfigError(f"unknown key 'limits.{key}'; known keys: {', '.join(known)}")
            return cls(**value)
        raise ConfigError(
            f"limits = {show(value)}: expected a upu3.Limits or a table of "
            "stroke, phi10_deg, phi21_deg, force"
        )

    def resolved(self, cylinder_length: float, length_name: str = "cylinder_length") -> Limits:
        """These limits with the stroke's default derived from ``cylinder_length`` (m), and
        the stroke checked against it: ``0 <= min < max <= l2``."""
        stroke = self.stroke
        if stroke is None or isinstance(stroke, _DerivedRange):
            stroke = _DerivedRange((0.0, float(cylinder_length)))
            return Limits(
                stroke=stroke, phi10_deg=self.phi10_deg, phi21_deg=self.phi21_deg, force=self.force
            )
        low, high = stroke
        if low < 0.0:
            raise ConfigError(
                f"limits.stroke = {show(list(stroke))}: min {low!r} m is below 0 (the piston "
                "would pass the base joint)"
            )
        if high > cylinder_length:
            raise ConfigError(
                f"limits.stroke = {show(list(stroke))}: max {high!r} m is beyond "
                f"{length_name} = {cylinder_length!r} m (the piston's joint would leave "
                "its cylinder)"
            )
        return self

    @property
    def stroke_derived(self) -> bool:
        """Whether the stroke is the default derived from the cylinder's length."""
        return isinstance(self.stroke, _DerivedRange)

    def ranges(self) -> np.ndarray:
        """The ranges in the units of ``joint_position``, rows ``phi10, phi21`` (rad) and
        ``lambda32`` (m), columns ``min, max``; an absent limit is ``(-inf, inf)``;
        shape (3, 2)."""
        rows = np.array([[-math.inf, math.inf]] * 3)
        for row, (name, unit, _) in enumerate(LIMIT_FIELDS):
            pair = getattr(self, name)
            if pair is not None:
                rows[row] = np.radians(pair) if unit == "deg" else pair
        return rows

    @property
    def angles_limited(self) -> bool:
        """Whether an angle range is given (the stroke always is, once resolved)."""
        return self.phi10_deg is not None or self.phi21_deg is not None


def checked_range(where: str, raw: Any, unit: str, bound: float | None) -> tuple[float, float]:
    """``raw`` as a ``(min, max)`` pair of finite numbers with ``min < max`` (and both
    within ``bound`` in magnitude when given)."""
    if isinstance(raw, np.ndarray):
        raw = raw.tolist()
    if isinstance(raw, str | bytes) or not isinstance(raw, list | tuple) or len(raw) != 2:
        raise ConfigError(f"{where} = {show(raw)}: expected [min, max] in {unit}")
    kind = "length" if unit == "m" else None  # in millimetres by mistake: said first
    low = _number(f"{where}[0]", raw[0], bound, kind)
    high = _number(f"{where}[1]", raw[1], bound, kind)
    if not low < high:
        raise ConfigError(f"{where} = {[low, high]!r}: min must be below max ({unit})")
    return (low, high)


def per_actuator_force(where: str, value: Any) -> tuple[float, float, float]:
    """``value`` (a number, or three for A, B, C, N) as the three actuators' force limits,
    each finite, > 0 and at most :data:`FORCE_BOUND`."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, list | tuple):
        if len(value) != 3:
            raise ConfigError(f"{where} = {show(value)}: expected a number or [A, B, C] in N")
        return tuple(_positive_force(f"{where}[{k}]", v) for k, v in enumerate(value))  # type: ignore[return-value]
    number = _positive_force(where, value)
    return (number, number, number)


def _positive_force(where: str, value: Any) -> float:
    number = _number(where, value, FORCE_BOUND, None)
    if not number > 0.0:
        raise ConfigError(f"{where} = {number!r}: must be > 0 N")
    return number
