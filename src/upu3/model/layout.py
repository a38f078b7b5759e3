"""The manipulator file's keys: the TOML layout (section -> key -> the manipulator's
attribute and the kind of value) and, beside it, what each key means (unit, one-line doc).

:mod:`upu3.model.config` reads and writes files by the layout; :func:`key_reference`
gives every key with its type, unit, bounds (those the checks hold it to), default and
doc, from which the documentation's reference of the file is generated.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..errors import show
from .checks import BASE_AXIS_CHOICES, LIMITS
from .limits import ANGLE_BOUND

# The TOML layout: section -> key -> (attribute, kind). kind is "length", "mass",
# "angle", "inertia", "gravity", "com", "reference", "axes" or "range".
_TOML_LAYOUT: dict[str, dict[str, tuple[str, str]]] = {
    "geometry": {
        "base_radius": ("base_radius", "length"),
        "platform_radius": ("platform_radius", "length"),
        "height": ("height", "length"),
        "twist_deg": ("twist_deg", "angle"),
        "cylinder_length": ("cylinder_length", "length"),
        "piston_length": ("piston_length", "length"),
    },
    "mass": {
        "cylinder": ("cylinder_mass", "mass"),
        "piston": ("piston_mass", "mass"),
        "platform": ("platform_mass", "mass"),
        "cylinder_com": ("cylinder_com", "com"),
        "piston_com": ("piston_com", "com"),
    },
    "inertia": {
        "reference": ("reference", "reference"),
        "cylinder": ("cylinder_inertia", "inertia"),
        "piston": ("piston_inertia", "inertia"),
        "platform": ("platform_inertia", "inertia"),
    },
    "environment": {
        "gravity": ("gravity", "gravity"),
    },
    "joints": {
        "base_axis": ("base_axis", "axes"),
    },
    "limits": {  # the fields of Manipulator.limits (upu3.model.limits.Limits)
        "stroke": ("stroke", "range"),
        "phi10_deg": ("phi10_deg", "range"),
        "phi21_deg": ("phi21_deg", "range"),
    },
}


# What each key means, beside the layout (same sections and keys): section -> key ->
# (unit, one-line doc). The file's reference page (docs: reference/manipulator-file) is
# generated from the two tables, the bounds of the checks and the defaults
# (:func:`key_reference`); tests/test_docs_reference.py holds them to each other and to the reader.
_KEY_DOCS: dict[str, dict[str, tuple[str, str]]] = {
    "geometry": {
        "base_radius": ("m", "l0 = OA1: radius of the circle of the base joints A1, B1, C1"),
        "platform_radius": ("m", "r: radius of the circle of the platform joints A4, B4, C4"),
        "height": ("m", "h: depth of the platform centre G below the base at the central "
                   "configuration (z0 points down)"),
        "twist_deg": ("deg", "nu: twist angle between G x_G and G A4, eq. (1)"),
        "cylinder_length": ("m", "l2: length of each cylinder"),
        "piston_length": ("m", "l3 = A3A4: length of each piston"),
    },
    "mass": {
        "cylinder": ("kg", "m2: mass of each cylinder"),
        "piston": ("kg", "m3: mass of each piston"),
        "platform": ("kg", "mp: mass of the platform"),
        "cylinder_com": ("m", "distance of each cylinder's centre of mass from A2 along the leg"),
        "piston_com": ("m", "distance of each piston's centre of mass from A3 along the leg"),
    },
    "inertia": {
        "reference": ("", 'the point the tensors below are about: "joint" (A2 and A3, as the '
                      'paper) or "com" (each centre of mass; shifted to the joints on reading)'),
        "cylinder": ("kg m^2", "principal moments of each cylinder along x2 (the leg), y2, z2"),
        "piston": ("kg m^2", "principal moments of each piston along x3, y3, z3 (the leg)"),
        "platform": ("kg m^2", "principal moments of the platform about G, along x_G, y_G, z_G"),
    },
    "environment": {
        "gravity": ("m/s^2", "g: acceleration of gravity, along +z0 (down)"),
    },
    "joints": {
        "base_axis": ("", 'first (base-fixed) axis of each base universal joint: "vertical" (the '
                      'paper), "tangent" (Tsai\'s 3-UPU), or one vector per leg A, B, C, frame 0'),
    },
    "limits": {
        "stroke": ("m", "[min, max] of each slider position lambda32, checked by every solve"),
        "phi10_deg": ("deg", "[min, max] of each base joint's first angle phi10 (about the base "
                      "axis), 0 at the central configuration"),
        "phi21_deg": ("deg", "[min, max] of each base joint's second angle phi21, 0 at the "
                      "central configuration"),
    },
}  # fmt: skip

# The value a kind of key takes, as the reference page writes it.
_KIND_TYPES = {
    "length": "number",
    "mass": "number",
    "angle": "number",
    "gravity": "number",
    "com": "number",
    "inertia": "[number, number, number]",
    "reference": "string",
    "axes": "string or [[x, y, z], [x, y, z], [x, y, z]]",
    "range": "[min, max]",
}


def _g(number: float) -> str:
    """``1e9`` as ``1e9`` (not ``1e+09``), ``360`` as ``360``."""
    return f"{number:g}".replace("e+0", "e").replace("e+", "e")


def _bounds(section: str, key: str, kind: str) -> str:
    """The rule the checks hold a key's value to (the numbers of :data:`LIMITS`)."""
    if kind in ("length", "mass"):
        return f"> 0, at most {_g(LIMITS[kind])}"
    if kind in ("angle", "gravity"):
        return f"at most {_g(LIMITS[kind])} in magnitude"
    if kind == "com":
        length = "cylinder_length" if key.startswith("cylinder") else "piston_length"
        return f"0 to geometry.{length}"
    if kind == "inertia":
        return (
            f"about the centre of mass: each > 0, at most {_g(LIMITS['inertia'])}, and at "
            "most the sum of the other two"
        )
    if kind == "reference":
        return '"joint" or "com"'
    if kind == "axes":
        return f"{' or '.join(map(repr, BASE_AXIS_CHOICES))}, or three non-zero vectors"
    if key == "stroke":
        return "min < max, 0 <= min, max <= geometry.cylinder_length"
    return f"min < max, each at most {_g(ANGLE_BOUND)} in magnitude"


def _rounded(value: Any) -> Any:
    """Numbers to twelve significant digits (0.05, not 0.05000000000000001)."""
    if isinstance(value, float):
        return float(f"{value:.12g}")
    if isinstance(value, tuple | list):
        return [_rounded(v) for v in value]
    return value


def key_reference(default: Any) -> list[dict[str, str]]:
    """Every key of the manipulator file, in the file's order, as the documentation's
    reference lists it: ``section``, ``key``, ``type``, ``unit``, ``bounds``, ``default``
    (the value a missing key takes, or how it is derived) and ``doc``.

    ``default`` is the manipulator a file without keys gives (``Manipulator()``; passed
    in, since the manipulator is built on this module)."""
    derived = {
        "cylinder_com": "geometry.cylinder_length / 2",
        "piston_com": "geometry.piston_length / 2",
        "platform_inertia": "uniform disc: mass.platform * geometry.platform_radius^2 "
        "* (1/4, 1/4, 1/2)",
        "stroke": "[0, geometry.cylinder_length]",
    }
    rows = []
    for section, layout in _TOML_LAYOUT.items():
        for key, (attribute, kind) in layout.items():
            unit, doc = _KEY_DOCS[section][key]
            if attribute == "reference":
                value = '"joint"'
            elif section == "limits":
                given = getattr(default.limits, attribute)
                value = "absent: unlimited" if given is None else _toml_literal(list(given))
            else:
                value = _toml_literal(_rounded(getattr(default, attribute)))
            if attribute in derived:
                value = f"{derived[attribute]} (here {value})"
            rows.append(
                {
                    "section": section,
                    "key": key,
                    "type": _KIND_TYPES[kind],
                    "unit": unit,
                    "bounds": _bounds(section, key, kind),
                    "default": value,
                    "doc": doc,
                }
            )
    return rows


# Sections a manipulator file may hold beside the model's, read elsewhere: [trajectory]
# (upu3.motion.trajectory) describes a motion.
OTHER_SECTIONS = ("trajectory",)


def _toml_literal(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_literal(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{...}"
    return show(value)
