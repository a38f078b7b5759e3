"""The manipulator file: the TOML layout, reading it (with suggestions for unknown keys)
and writing it back.

A file maps onto the keyword arguments of :class:`~upu3.model.manipulator.Manipulator`;
this module knows only the layout and the types, the manipulator checks the rest. Beside
the layout, each key's unit and one-line doc: :func:`key_reference` gives every key's
type, unit, bounds, default and doc, from which the documentation's reference of the
file is generated.
"""

from __future__ import annotations

import difflib
import os
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import ConfigError, show
from ..userfiles import read_text
from . import paper
from .checks import (
    BASE_AXIS_CHOICES,
    LIMITS,
    UNIT_LIMITS,
    _base_axis_value,
    _check_gravity,
    _check_inertia,
    _Derived,
    _DerivedMoments,
    _number,
    _positive,
    _shift_transverse,
)
from .limits import ANGLE_BOUND, checked_range

if TYPE_CHECKING:
    from .manipulator import Manipulator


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
        # The unit check comes first (a larger number is a unit slip, named as such).
        return f"> 0, at most {_g(UNIT_LIMITS[kind])}"
    if kind == "gravity":
        return f">= 0 (along +z0, down), at most {_g(LIMITS[kind])}"
    if kind == "angle":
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


def toml_key(attribute: str) -> str:
    """The ``section.key`` of the file that gives the manipulator's ``attribute``
    (``cylinder_com`` is ``mass.cylinder_com``, ``cylinder_inertia`` is ``inertia.cylinder``)."""
    for section, layout in _TOML_LAYOUT.items():
        for key, (name, _) in layout.items():
            if name == attribute:
                return f"{section}.{key}"
    return attribute


def _suggest(name: str, known: list[str]) -> str:
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.5)
    return f"; did you mean '{close[0]}'?" if close else f"; known keys: {', '.join(known)}"


def _key_aliases() -> dict[str, str]:
    """Names a user may write for a quantity -> its ``section.key``.

    Each attribute name (``cylinder_mass`` is ``mass.cylinder``, ``gravity`` is
    ``environment.gravity``) and each key that only one section has
    (``cylinder_length``); a bare ``cylinder`` is a mass or an inertia, so it is no alias.
    """
    aliases: dict[str, str] = {}
    owners: dict[str, list[str]] = {}
    for section, layout in _TOML_LAYOUT.items():
        for key, (attribute, _) in layout.items():
            owners.setdefault(key, []).append(f"{section}.{key}")
            if attribute != "reference":
                aliases[attribute] = f"{section}.{key}"
    for key, places in owners.items():
        if len(places) == 1:
            aliases.setdefault(key, places[0])
    return aliases


def _owners(key: str) -> list[str]:
    """Every ``section.key`` that a bare ``key`` names (``cylinder``: a mass and an inertia)."""
    return [f"{section}.{key}" for section, layout in _TOML_LAYOUT.items() if key in layout]


def _suggest_key(section: str | None, key: str) -> str:
    """The hint after an unknown ``section.key`` (``section`` None: a key outside any
    section): by meaning first (a section's name, a quantity named as the model's
    attribute, a key of other sections), then by spelling."""
    if key in _TOML_LAYOUT:
        return f"; [{key}] is a section of its own"
    aliases = _key_aliases()
    if key in aliases:
        return f"; did you mean '{aliases[key]}'?"
    owners = _owners(key)
    if owners:
        return "; did you mean " + " or ".join(f"'{place}'" for place in owners) + "?"
    layout = list(_TOML_LAYOUT[section]) if section else []

    def likeness(word: str) -> float:
        return difflib.SequenceMatcher(None, key, word).ratio()

    nearest_alias = max(aliases, key=likeness)
    if not layout or likeness(nearest_alias) > max(likeness(max(layout, key=likeness)), 0.75):
        if likeness(nearest_alias) >= 0.6:
            return f"; did you mean '{aliases[nearest_alias]}'?"
    if not layout:
        return f"; the sections are {', '.join(f'[{name}]' for name in _TOML_LAYOUT)}"
    return _suggest(key, layout)


def _toml_text(value: Any, width: int = 60) -> str:
    """``value`` as TOML writes it (``true``, ``"text"``, ``[1, 2]``), shortened to
    ``width`` characters, for messages."""
    text = _toml_literal(value)
    return text if len(text) <= width else text[: width - 3] + "..."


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


def _name(key: Any) -> str:
    """A TOML key for a one-line message: as written when plain, else quoted (repr)."""
    text = str(key)
    return text if text.isprintable() and len(text) <= 40 else show(text, 40)


def parse_mapping(data: Mapping[str, Any], source: str = "config") -> dict[str, Any]:
    """The keyword arguments of :class:`~upu3.model.manipulator.Manipulator` that a nested
    mapping with the TOML layout gives (every key optional; a missing key is not given).

    Unknown sections or keys raise :class:`~upu3.errors.ConfigError` naming the nearest
    known key; inertia given about the centres of mass (``reference = "com"``) is shifted
    to the joints.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: expected a table of sections, got {type(data).__name__}")
    values: dict[str, Any] = {}
    for section, table in data.items():
        if section in OTHER_SECTIONS:
            continue
        if section not in _TOML_LAYOUT and not isinstance(table, Mapping):
            raise ConfigError(
                f"{source}: {_name(section)} = {_toml_text(table, 40)} is not in a section"
                + _suggest_key(None, str(section))
            )
        if section not in _TOML_LAYOUT:
            raise ConfigError(
                f"{source}: unknown section [{_name(section)}]"
                + _suggest(str(section), [*_TOML_LAYOUT, *OTHER_SECTIONS])
            )
        if not isinstance(table, Mapping):
            raise ConfigError(f"{source}: [{section}] must be a table, got {show(table)}")
        layout = _TOML_LAYOUT[section]
        for key, value in table.items():
            if key not in layout:
                raise ConfigError(
                    f"{source}: unknown key '{section}.{_name(key)}'"
                    + _suggest_key(section, str(key))
                )
            attribute, kind = layout[key]
            where = f"{source}: {section}.{key}"
            if isinstance(value, bool) and kind not in ("reference", "axes"):
                raise ConfigError(f"{where} = {_toml_text(value)}: expected a number")
            if kind == "reference":
                if value not in ("joint", "com"):
                    raise ConfigError(f'{where} = {show(value)}: must be "joint" or "com"')
            elif kind == "inertia":
                if not isinstance(value, list) or len(value) != 3:
                    raise ConfigError(
                        f"{where} = {show(value)}: expected a list of three principal moments"
                    )
                value = tuple(_number(f"{where}[{k}]", v) for k, v in enumerate(value))
            elif kind == "axes":
                value = _base_axis_value(where, value)
            elif kind == "range":
                unit = "m" if key == "stroke" else "deg"
                bound = LIMITS["length"] if key == "stroke" else ANGLE_BOUND
                values.setdefault("limits", {})[attribute] = checked_range(
                    where, value, unit, bound
                )
                continue
            elif kind in ("length", "mass"):
                value = _positive(where, value, LIMITS[kind], kind)
            elif kind == "com":
                value = _number(where, value, LIMITS["length"], "length")
            else:
                value = _number(where, value, LIMITS.get(kind))
                if kind == "gravity":
                    _check_gravity(where, value)
            values[attribute] = value
    reference = values.pop("reference", "joint")
    if reference == "com":
        # Tensors given about each centre of mass: shift them to the joints, by the
        # given centres of mass or the default ones (the middle of each body).
        m2 = values.get("cylinder_mass", paper.CYLINDER_MASS)
        m3 = values.get("piston_mass", paper.PISTON_MASS)
        c2 = values.get("cylinder_com", values.get("cylinder_length", paper.CYLINDER_LENGTH) / 2)
        c3 = values.get("piston_com", values.get("piston_length", paper.PISTON_LENGTH) / 2)
        for name, mass, com, axis in (
            ("cylinder_inertia", m2, c2, 0),
            ("piston_inertia", m3, c3, 2),
        ):
            if name in values:
                _check_inertia(f"{source}: inertia.{name.split('_')[0]}", values[name])
                values[name] = tuple(
                    float(v) for v in _shift_transverse(values[name], axis, mass, com)
                )
    return values


def read_toml(path: str | os.PathLike[str]) -> tuple[dict[str, Any], str]:
    """The parsed TOML document of ``path`` and the path as text, for :func:`parse_mapping`."""
    text = read_text(path, "--config", "TOML", ConfigError, max_bytes=10_000_000)
    path = Path(path)  # after: Path("") would be the current folder
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: invalid TOML: {error}") from None
    return data, str(path)


def _value_line(key: str, value: str, derived: str | None, comment: str) -> str:
    """One ``key = value`` line of the file; a derived default is written commented out,
    saying how it is derived, so that a file read back derives it again."""
    if derived is None:
        return f"{key} = {value}   # {comment}\n"
    return f"# {key} = {value}   # {comment}; derived: {derived}; uncomment to fix it\n"


def toml_float(x: float) -> str:
    """``x`` as a TOML float rounded to 15 significant digits, the digits a double holds:
    a value derived by arithmetic (the platform's disc inertia) is written ``0.05``, not
    ``0.05000000000000001``, and reads back the same to that precision. (A value given is
    written exactly, ``repr``.)"""
    text = f"{float(x):.15g}"
    return text if any(c in text for c in ".en") else text + ".0"


def dump_toml(manipulator: Manipulator) -> str:
    """``manipulator`` as TOML, inertia about the joints: every value it was given, and each
    default derived from other values (the centres of mass at mid-length, the platform's
    disc inertia) as a commented-out line, so that editing the values it is derived from
    and reading the file back derives it again."""

    def num(x: float) -> str:  # a value given: exactly; one derived: to 15 digits
        return toml_float(x) if isinstance(x, _Derived) else repr(float(x))

    derived_disc = isinstance(manipulator.platform_inertia, _DerivedMoments)

    if isinstance(manipulator.base_axis, str):
        axis = f'"{manipulator.base_axis}"'
    else:
        axis = (
            "["
            + ", ".join(
                "[" + ", ".join(num(v) for v in vector) + "]" for vector in manipulator.base_axis
            )
            + "]"
        )
    j2 = ", ".join(num(v) for v in manipulator.cylinder_inertia)
    j3 = ", ".join(num(v) for v in manipulator.piston_inertia)
    jp = ", ".join(toml_float(v) if derived_disc else num(v) for v in manipulator.platform_inertia)

    def derived_com(name: str, length: str) -> str | None:
        return f"{length} / 2" if isinstance(getattr(manipulator, name), _Derived) else None

    disc = (
        "uniform disc, mass.platform * platform_radius^2 * (1/4, 1/4, 1/2)"
        if derived_disc
        else None
    )
    return (
        "# upu3 manipulator description (SI units). Every key is optional;\n"
        "# missing keys take the values of Staicu & Popa's application.\n"
        "[geometry]\n"
        f"base_radius = {num(manipulator.base_radius)}        # l0 = OA1, m\n"
        f"platform_radius = {num(manipulator.platform_radius)}    # r, m\n"
        f"height = {num(manipulator.height)}             "
        "# h, m: platform centre below the base at the central configuration\n"
        f"twist_deg = {num(manipulator.twist_deg)}         # nu, degrees\n"
        f"cylinder_length = {num(manipulator.cylinder_length)}    # l2, m\n"
        f"piston_length = {num(manipulator.piston_length)}      # l3, m\n"
        "\n[mass]                   # kg\n"
        f"cylinder = {num(manipulator.cylinder_mass)}\n"
        f"piston = {num(manipulator.piston_mass)}\n"
        f"platform = {num(manipulator.platform_mass)}\n"
        + _value_line(
            "cylinder_com",
            num(manipulator.cylinder_com),
            derived_com("cylinder_com", "cylinder_length"),
            "m, centre of mass from A2 along the leg",
        )
        + _value_line(
            "piston_com",
            num(manipulator.piston_com),
            derived_com("piston_com", "piston_length"),
            "m, centre of mass from A3 along the leg",
        )
        + "\n[inertia]                # kg m^2, principal moments in the body frames\n"
        'reference = "joint"      # "joint": about A2 and A3 (the paper); '
        '"com": about each centre of mass\n'
        f"cylinder = [{j2}]   # about x2 (leg axis), y2, z2\n"
        f"piston = [{j3}]     # about x3, y3, z3 (leg axis)\n"
        + _value_line("platform", f"[{jp}]", disc, "about G: x_G, y_G, z_G")
        + "\n[environment]\n"
        f"gravity = {num(manipulator.gravity)}           # m/s^2, along +z0 (z0 points down)\n"
        "\n[joints]\n"
        f"base_axis = {axis}   "
        '# first axis of each base joint: "vertical" (the paper), "tangent", or 3 vectors\n'
        + _limits_lines(manipulator)
    )


def _limits_lines(manipulator: Manipulator) -> str:
    """The ``[limits]`` section: the stroke (commented out when derived, ``[0, l2]``) and
    each angle range given (an absent one as a commented-out example: unlimited)."""
    limits = manipulator.limits
    low, high = limits.stroke
    text = "\n[limits]                 # checked by every solve (--allow-limits: warn instead)\n"
    text += _value_line(
        "stroke",
        f"[{toml_float(low)}, {toml_float(high)}]"
        if limits.stroke_derived
        else f"[{float(low)!r}, {float(high)!r}]",
        "[0, geometry.cylinder_length]" if limits.stroke_derived else None,
        "m, [min, max] of each slider position lambda32",
    )
    for name, what in (
        ("phi10_deg", "about the first (base) axis of each base universal joint"),
        ("phi21_deg", "about its second axis"),
    ):
        pair = getattr(limits, name)
        comment = f"deg, [min, max] of the joint angle {name[:5]} {what}, 0 at the central pose"
        if pair is None:
            text += f"# {name} = [-30.0, 30.0]   # {comment}; absent: unlimited\n"
        else:
            text += f"{name} = [{float(pair[0])!r}, {float(pair[1])!r}]   # {comment}\n"
    return text
