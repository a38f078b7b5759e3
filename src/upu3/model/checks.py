"""Validation of the numbers a designer gives: magnitudes, signs, inertia, base axes.

Every check raises :class:`~upu3.errors.ConfigError` naming the parameter, its value and
the rule it broke. Magnitudes beyond :data:`LIMITS` are typos, not machines.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import ConfigError, show
from . import paper
from .paper import LEG_NAMES

BASE_AXIS_CHOICES = ("vertical", "tangent")


def _base_axis_value(where: str, value: Any) -> str | tuple[tuple[float, float, float], ...]:
    """Validate ``base_axis``: "vertical", "tangent" or three 3-vectors (any length > 0)."""
    if isinstance(value, str):
        if value not in BASE_AXIS_CHOICES:
            choices = ", ".join(map(repr, BASE_AXIS_CHOICES))
            raise ConfigError(
                f"{where} = {show(value)}: must be one of {choices} or a list of three vectors"
            )
        return value
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise ConfigError(
            f'{where} = {show(value)}: expected "vertical", "tangent" or a list of three '
            "vectors [x, y, z], one per leg A, B, C"
        )
    axes = []
    for leg, vector in zip(LEG_NAMES, value, strict=True):
        if not isinstance(vector, list | tuple) or len(vector) != 3:
            raise ConfigError(f"{where} (leg {leg}) = {show(vector)}: expected a vector [x, y, z]")
        numbers = tuple(_number(f"{where} (leg {leg})", v) for v in vector)
        if math.hypot(*numbers) <= 1e-12:
            raise ConfigError(f"{where} (leg {leg}) = {list(numbers)!r}: must not be zero")
        axes.append(numbers)
    return tuple(axes)


def _check_gravity(where: str, gravity: float) -> None:
    """Refuse a negative gravity: it is a magnitude, along +z0 (down)."""
    if gravity < 0.0:
        raise ConfigError(
            f"{where} = {gravity!r}: must be >= 0; gravity is a magnitude, acting along +z0, "
            f"which points down (from the base to the platform): give {-gravity!r}"
        )


# Magnitudes beyond these are typos, not machines (SI units); they are refused, not clipped.
LIMITS = {"length": 1e4, "mass": 1e9, "inertia": 1e12, "gravity": 1e4, "angle": 360.0}
# A length or a mass beyond these is a number in the wrong unit (millimetres, grams), not a
# machine's; it is refused before any other bound, saying so (:func:`_unit_message`).
UNIT_LIMITS = {"length": 100.0, "mass": 1e5}
# kind -> (SI unit, its name, the smaller units a number beyond UNIT_LIMITS may be in).
_UNITS = {
    "length": ("m", "metres", ((1e3, "millimetres"), (1e6, "micrometres"))),
    "mass": ("kg", "kilograms", ((1e3, "grams"), (1e6, "milligrams"))),
}


def _unit_message(where: str, number: float, kind: str) -> str:
    """Why a length over 100 m or a mass over 1e5 kg (:data:`UNIT_LIMITS`) is refused: a
    number given in millimetres or grams by mistake, named as such."""
    limit = UNIT_LIMITS[kind]
    symbol, name, smaller = _UNITS[kind]
    text = f"{where} = {number!r}: over {limit:g} {symbol}; values are in {name}"
    for factor, smaller_name in smaller:
        if abs(number) / factor <= limit:
            text += (
                f", and {number:.12g} looks like {smaller_name} "
                f"({float(f'{number / factor:.12g}'):g} {symbol})"
            )
            break
    return text


def _number(where: str, value: Any, limit: float | None = None, unit: str | None = None) -> float:
    """``value`` as a finite float, at most ``limit`` in magnitude; ``unit`` ("length" or
    "mass"): first not beyond :data:`UNIT_LIMITS` (:func:`_unit_message`)."""
    if isinstance(value, np.ndarray) and value.ndim == 0:  # np.array(5.0): one number
        value = value[()]
    if isinstance(value, bool | np.bool_) or not isinstance(
        value, int | float | np.integer | np.floating
    ):
        raise ConfigError(f"{where} = {show(value)}: expected a number")
    try:
        number = float(value)
    except OverflowError:
        raise ConfigError(f"{where} = {show(value)}: too large to be a number") from None
    if not math.isfinite(number):
        raise ConfigError(f"{where} = {number!r}: must be finite")
    if unit is not None and abs(number) > UNIT_LIMITS[unit]:
        raise ConfigError(_unit_message(where, number, unit))
    if limit is not None and abs(number) > limit:
        raise ConfigError(f"{where} = {number!r}: must be at most {limit:g} in magnitude")
    return number


def _positive(where: str, value: Any, limit: float | None = None, unit: str | None = None) -> float:
    value = _number(where, value, limit, unit)
    if value <= 0.0:
        raise ConfigError(f"{where} = {value!r}: must be > 0")
    return value


def _inertia_problem(moments: tuple[float, float, float]) -> str | None:
    """The rule principal moments about a centre of mass break, or None."""
    a, b, c = moments
    if max(moments) > LIMITS["inertia"]:
        return f"must be at most {LIMITS['inertia']:g}"
    if min(moments) <= 0.0:
        return "every principal moment must be > 0"
    # Triangle inequality of principal moments about the centre of mass
    # (each moment is at most the sum of the other two).
    tol = 1e-12 * (a + b + c)
    if a > b + c + tol or b > a + c + tol or c > a + b + tol:
        return (
            "principal moments about the centre of mass must obey the triangle "
            "inequality (each <= sum of the other two)"
        )
    return None


def _check_inertia(where: str, moments: tuple[float, float, float]) -> None:
    problem = _inertia_problem(moments)
    if problem:
        raise ConfigError(f"{where} = {list(moments)!r}: {problem}")


def _short(values: Any) -> list[float]:
    """Numbers to twelve significant digits, for a message (-0.035, not -0.035000000000000003)."""
    return [float(f"{float(v):.12g}") for v in values]


def _check_leg_inertia(
    manipulator: Any, body: str, about_com: tuple[float, float, float], key: Any
) -> None:
    """Refuse the tensor of the ``body`` ("cylinder" or "piston"), given about its joint,
    when its moments about the centre of mass are unphysical; the message says which
    inputs make them so and what to give instead. ``key`` names an attribute as the user
    wrote it (a TOML key when reading a file)."""
    problem = _inertia_problem(about_com)
    if problem is None:
        return
    inertia, length, com, mass = (f"{body}_{k}" for k in ("inertia", "length", "com", "mass"))
    joint = "A2" if body == "cylinder" else "A3"
    given = getattr(manipulator, inertia)
    default = paper.CYLINDER_INERTIA if body == "cylinder" else paper.PISTON_INERTIA
    origin = " (the paper's default)" if tuple(given) == default else ""
    centre = getattr(manipulator, com)
    derived = f" (derived: {key(length)} / 2)" if isinstance(centre, DerivedFloat) else ""
    in_file = key(inertia) != inertia
    advice = (
        f"give [inertia] {body} for this {body} (about {joint}, or about its centre of mass "
        'with reference = "com")'
        if in_file
        else f"give {inertia} for this {body}, about {joint}"
    )
    raise ConfigError(
        f"{key(inertia)} = {_short(given)!r} kg m^2 about {joint}{origin}: with "
        f"{key(length)} = {getattr(manipulator, length)!r} m, {key(com)} = {float(centre)!r} m"
        f"{derived} and {key(mass)} = {getattr(manipulator, mass)!r} kg its moments about the "
        f"centre of mass would be {_short(about_com)!r} kg m^2, but {problem}; {advice}"
    )


def _check_platform_inertia(manipulator: Any, key: Any) -> None:
    """Refuse unphysical principal moments of the platform about G, naming them as the
    user wrote them, or the inputs of the derived disc."""
    moments = manipulator.platform_inertia
    problem = _inertia_problem(moments)
    if problem is None:
        return
    name = key("platform_inertia")
    if isinstance(moments, DerivedMoments):
        raise ConfigError(
            f"{name} (about G) = {_short(moments)!r} kg m^2, derived as a uniform disc of "
            f"{key('platform_mass')} = {manipulator.platform_mass!r} kg and "
            f"{key('platform_radius')} = {manipulator.platform_radius!r} m: {problem}; give "
            + ("[inertia] platform" if name != "platform_inertia" else "platform_inertia")
        )
    raise ConfigError(f"{name} (about G) = {list(moments)!r}: {problem}")


class DerivedFloat(float):
    """A default derived from other parameters (``cylinder_com = l2 / 2``, ...).

    It is a float like any other, but :class:`Manipulator` derives it again whenever it
    is passed back, so that ``dataclasses.replace(m, cylinder_length=1.1)`` moves the
    centre of mass with the cylinder, as the constructor and the TOML reader do.
    """

    __slots__ = ()


class DerivedMoments(tuple):
    """Principal moments derived from other parameters (the uniform disc of the platform);
    derived again when passed back, as :class:`DerivedFloat`."""

    __slots__ = ()


def _shift_transverse(moments: np.ndarray, axis: int, mass: float, distance: float) -> np.ndarray:
    """Parallel-axis shift along the body axis ``axis`` by ``distance`` (m), from the
    centre of mass to a point on the axis (positive ``mass * distance**2`` on the
    two transverse moments)."""
    shifted = np.array(moments, dtype=float)
    for k in range(3):
        if k != axis:
            shifted[k] += mass * distance**2
    return shifted


def _friction_value(where: str, value: Any, limit: float | None = None) -> float | tuple:
    """A friction coefficient: one number >= 0 for every actuator, or three, one per
    actuator A, B, C (a list, a tuple or an array of three)."""
    if isinstance(value, np.ndarray) and value.ndim == 1:
        value = value.tolist()
    if isinstance(value, list | tuple):
        if len(value) != 3:
            raise ConfigError(
                f"{where} = {show(value)}: expected one number or three, one per actuator A, B, C"
            )
        return tuple(
            _friction_value(f"{where}[{leg}]", v, limit)
            for leg, v in zip(LEG_NAMES, value, strict=True)
        )
    number = _number(where, value, limit)
    if number < 0.0:
        raise ConfigError(
            f"{where} = {number!r}: must be >= 0; friction opposes the slider's motion "
            "(the model adds it with the sign of v32)"
        )
    return number


def friction_per_actuator(value: float | tuple) -> np.ndarray:
    """A checked friction coefficient (:func:`_friction_value`) as one per actuator; (3,)."""
    return np.broadcast_to(np.asarray(value, dtype=float), (3,)).copy()
