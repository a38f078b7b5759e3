"""The manipulator file: the TOML layout, reading it (with suggestions for unknown keys)
and writing it back.

A file maps onto the keyword arguments of :class:`~upu3.model.manipulator.Manipulator`;
this module knows only the layout and the types, the manipulator checks the rest.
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
from .checks import LIMITS, _base_axis_value, _check_inertia, _number, _positive, _shift_transverse

if TYPE_CHECKING:
    from .manipulator import Manipulator

# The TOML layout: section -> key -> (attribute, kind). kind is "length", "mass",
# "angle", "inertia", "gravity", "com" or "reference".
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
}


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


def _suggest_key(section: str, key: str) -> str:
    """The hint after an unknown ``section.key``: by meaning first (a quantity named
    as the model's attribute, or a key of another section), then by spelling."""
    aliases = _key_aliases()
    if key in aliases:
        return f"; did you mean '{aliases[key]}'?"
    layout = list(_TOML_LAYOUT[section])

    def likeness(word: str) -> float:
        return difflib.SequenceMatcher(None, key, word).ratio()

    nearest_key = max(layout, key=likeness)
    nearest_alias = max(aliases, key=likeness)
    if likeness(nearest_alias) > max(likeness(nearest_key), 0.75):
        return f"; did you mean '{aliases[nearest_alias]}'?"
    return _suggest(key, layout)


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
        if section not in _TOML_LAYOUT:
            raise ConfigError(
                f"{source}: unknown section [{_name(section)}]"
                + _suggest(str(section), list(_TOML_LAYOUT))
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
            elif kind in ("length", "mass"):
                value = _positive(where, value, LIMITS[kind])
            else:
                value = _number(where, value, LIMITS.get(kind))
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


def dump_toml(manipulator: Manipulator) -> str:
    """``manipulator`` as TOML, every key written, inertia about the joints."""

    def num(x: float) -> str:
        return repr(float(x))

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
    jp = ", ".join(num(v) for v in manipulator.platform_inertia)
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
        f"cylinder_com = {num(manipulator.cylinder_com)}       "
        "# m, centre of mass from A2 along the leg\n"
        f"piston_com = {num(manipulator.piston_com)}         "
        "# m, centre of mass from A3 along the leg\n"
        "\n[inertia]                # kg m^2, principal moments in the body frames\n"
        'reference = "joint"      # "joint": about A2 and A3 (the paper); '
        '"com": about each centre of mass\n'
        f"cylinder = [{j2}]   # about x2 (leg axis), y2, z2\n"
        f"piston = [{j3}]     # about x3, y3, z3 (leg axis)\n"
        f"platform = [{jp}]   # about G: x_G, y_G, z_G (default: uniform disc)\n"
        "\n[environment]\n"
        f"gravity = {num(manipulator.gravity)}           # m/s^2, along +z0 (z0 points down)\n"
        "\n[joints]\n"
        f"base_axis = {axis}   "
        '# first axis of each base joint: "vertical" (the paper), "tangent", or 3 vectors\n'
    )
