"""The manipulator file: reading it (with suggestions for unknown keys) and writing it
back, both from its declaration (:mod:`upu3.model.declaration`).

A file maps onto the keyword arguments of :class:`~upu3.model.manipulator.Manipulator`;
this module knows only the layout and the types, the manipulator checks the rest.
:func:`key_reference` gives every key's type, unit, bounds, default and doc, from which
the documentation's reference of the file is generated.
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import ConfigError, show
from ..userfiles import read_text
from . import paper
from .checks import (
    DerivedFloat,
    DerivedMoments,
    _base_axis_value,
    _check_gravity,
    _check_inertia,
    _friction_value,
    _number,
    _positive,
    _shift_transverse,
)
from .declaration import (
    DECLARATION,
    OTHER_SECTIONS,
    SECTION_COMMENTS,
    SECTIONS,
    FileKey,
    key_text,
    suggest,
    suggest_key,
    toml_key,
)
from .limits import _DerivedRange, checked_range, per_actuator_force
from .structure import STRUCTURE_SECTIONS, per_leg_stiffness

if TYPE_CHECKING:
    from .manipulator import Manipulator

__all__ = [
    "OTHER_SECTIONS",
    "dump_toml",
    "key_reference",
    "parse_mapping",
    "read_toml",
    "toml_float",
    "toml_key",
]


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
    rows = []
    for key in DECLARATION:
        given = key.value_of(default)
        if key.attribute == "reference":
            value = '"joint"'
        elif given is None and key.section in STRUCTURE_SECTIONS:
            value = f"absent: not analysed (example {key.absent})"
        elif given is None:
            value = "absent: unlimited"
        else:
            value = _toml_literal(_rounded(given if key.kind != "range" else list(given)))
        if key.derived is not None:
            value = f"{key.derived} (here {value})"
        rows.append(
            {
                "section": key.section,
                "key": key.name,
                "type": key.type,
                "unit": key.unit,
                "bounds": key.bounds,
                "default": value,
                "doc": key.doc,
            }
        )
    return rows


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


def _read_value(key: FileKey, where: str, value: Any) -> Any:
    """The value of ``key`` a file gives, checked as its kind is (the messages name
    ``where``, the file and the key)."""
    kind = key.kind
    if isinstance(value, bool) and kind not in ("reference", "axes"):
        raise ConfigError(f"{where} = {_toml_text(value)}: expected a number")
    if kind == "reference":
        if value not in ("joint", "com"):
            raise ConfigError(f'{where} = {show(value)}: must be "joint" or "com"')
        return value
    if kind == "inertia":
        if not isinstance(value, list | tuple) or len(value) != 3:
            raise ConfigError(
                f"{where} = {show(value)}: expected a list of three principal moments"
            )
        return tuple(_number(f"{where}[{k}]", v) for k, v in enumerate(value))
    if kind == "axes":
        return _base_axis_value(where, value)
    if kind == "range":
        return checked_range(where, value, key.unit, key.limit)
    if kind == "stiffness":
        return per_leg_stiffness(where, value)
    if kind == "margin":
        number = _number(where, value, key.limit, key.unit_check)
        if number < 0.0:
            raise ConfigError(f"{where} = {number!r}: must be >= 0 m")
        return number
    if kind == "friction":
        return _friction_value(where, value, key.limit)
    if kind == "force":
        return per_actuator_force(where, value)
    if kind in ("length", "mass", "radius", "modulus"):
        return _positive(where, value, key.limit, key.unit_check)
    number = _number(where, value, key.limit, key.unit_check)
    if kind == "gravity":
        _check_gravity(where, number)
    return number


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
        if section not in SECTIONS and not isinstance(table, Mapping):
            raise ConfigError(
                f"{source}: {key_text(section)} = {_toml_text(table, 40)} is not in a section"
                + suggest_key(None, str(section))
            )
        if section not in SECTIONS:
            raise ConfigError(
                f"{source}: unknown section [{key_text(section)}]"
                + suggest(str(section), [*SECTIONS, *OTHER_SECTIONS])
            )
        if not isinstance(table, Mapping):
            raise ConfigError(f"{source}: [{section}] must be a table, got {show(table)}")
        layout = SECTIONS[section]
        for name, value in table.items():
            if name not in layout:
                raise ConfigError(
                    f"{source}: unknown key '{section}.{key_text(name)}'"
                    + suggest_key(section, str(name))
                )
            key = layout[name]
            value = _read_value(key, f"{source}: {key.dotted}", value)
            if key.section == "limits":
                values.setdefault("limits", {})[key.attribute] = value
            elif key.section in STRUCTURE_SECTIONS:
                values.setdefault("structure", {})[key.attribute] = value
            else:
                values[key.attribute] = value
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
    disc inertia, the stroke) as a commented-out line, so that editing the values it is
    derived from and reading the file back derives it again; an absent limit as a
    commented-out example."""
    text = (
        "# upu3 manipulator description (SI units). Every key is optional;\n"
        "# missing keys take the values of Staicu & Popa's application.\n"
    )
    structure = manipulator.structure
    for section, keys in SECTIONS.items():
        if section in STRUCTURE_SECTIONS and (
            structure is None or not structure.section_given(section)
        ):
            continue  # an analysis not asked for: the section is not written
        heading = f"[{section}]"
        if section in SECTION_COMMENTS:
            heading = f"{heading:<24} # {SECTION_COMMENTS[section]}"
        text += ("" if section == "geometry" else "\n") + heading + "\n"
        for key in keys.values():
            text += _key_line(key, key.value_of(manipulator))
    return text


def _key_line(key: FileKey, value: Any) -> str:
    """The line of ``key`` in the written file: ``name = value   # comment``; a derived
    default commented out, saying how it is derived (a file read back derives it again);
    an absent value as a commented-out example."""
    comment = "" if key.comment is None else " " * key.pad + f"# {key.comment}"
    if value is None:
        return f"# {key.name} = {key.absent}{comment}; absent: unlimited\n"
    derived = isinstance(value, DerivedFloat | DerivedMoments | _DerivedRange)
    line = f"{key.name} = {_written(value, derived)}{comment}"
    if derived:
        return f"# {line}; derived: {key.derived}; uncomment to fix it\n"
    return line + "\n"


def _written(value: Any, derived: bool) -> str:
    """``value`` as the written file gives it: a number given exactly (``repr``), one
    derived to 15 digits (:func:`toml_float`); a word quoted; lists in brackets."""
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_written(v, derived) for v in value) + "]"
    return toml_float(value) if derived else repr(float(value))
