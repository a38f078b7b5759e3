"""The manipulator file, declared once: one :class:`FileKey` per TOML key.

Each key's section and name, the attribute it gives, its kind (how it is read), unit,
bounds, how a missing key's default is derived, its one-line doc and the comment the
written file gives it. Everything about the file is produced from :data:`DECLARATION`:
the reader and its messages (:func:`upu3.model.config.parse_mapping`, the checks of
:class:`~upu3.model.manipulator.Manipulator`), the suggestions for an unknown key
(:func:`suggest_key`), the written file (``upu3 config``,
:func:`upu3.model.config.dump_toml`) and the documentation's reference of the file
(:func:`upu3.model.config.key_reference`).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Any

from ..errors import show
from .checks import BASE_AXIS_CHOICES, LIMITS, UNIT_LIMITS
from .limits import ANGLE_BOUND, FORCE_BOUND
from .structure import MODULUS_LIMIT, STIFFNESS_LIMIT, STRUCTURE_SECTIONS

# The value each kind of key takes, as the reference writes it. "length" and "mass" are
# numbers > 0, "angle" and "gravity" numbers, "com" a distance along a leg, "inertia"
# three principal moments, "reference" the point they are about, "axes" the base axes,
# "range" a [min, max] limit, "friction" a coefficient >= 0 for every actuator or one each.
KIND_TYPES = {
    "length": "number",
    "mass": "number",
    "angle": "number",
    "gravity": "number",
    "com": "number",
    "inertia": "[number, number, number]",
    "reference": "string",
    "axes": "string or [[x, y, z], [x, y, z], [x, y, z]]",
    "range": "[min, max]",
    "stiffness": "number or [number, number, number]",
    "radius": "number",
    "margin": "number",
    "modulus": "number",
    "friction": "number or [A, B, C]",
    "force": "number or [A, B, C]",
}


def _g(number: float) -> str:
    """``1e9`` as ``1e9`` (not ``1e+09``), ``360`` as ``360``."""
    return f"{number:g}".replace("e+0", "e").replace("e+", "e")


@dataclass(frozen=True)
class FileKey:
    """One key of the manipulator file.

    Attributes
    ----------
    section, name : str
        Where the key is: ``[section] name = ...``.
    attribute : str
        The keyword of :class:`~upu3.model.manipulator.Manipulator` (of its
        :class:`~upu3.model.limits.Limits` in ``[limits]``) the key gives.
    kind : str
        How the value is read and checked, one of :data:`KIND_TYPES`.
    unit : str
        The value's unit ("" for a word).
    bounds : str
        The rule the reader holds the value to, as the reference states it.
    doc : str
        One line: what the key means.
    comment : str or None
        The comment of its line in the written file (``upu3 config``); None: no comment.
    limit : float or None
        The largest magnitude the reader accepts (of each number of a range), in ``unit``.
    unit_check : str or None
        "length" or "mass": a number beyond :data:`~upu3.model.checks.UNIT_LIMITS` is
        refused first, as a number in the wrong unit.
    derived : str or None
        How a missing key's default is derived from other keys; None: a fixed default.
    absent : str or None
        For a key that is absent by default (unlimited), the example value the written
        file shows commented out.
    pad : int
        Spaces between the value and the comment in the written file.
    """

    section: str
    name: str
    attribute: str
    kind: str
    unit: str
    bounds: str
    doc: str
    comment: str | None = None
    limit: float | None = None
    unit_check: str | None = None
    derived: str | None = None
    absent: str | None = None
    pad: int = 3

    @property
    def dotted(self) -> str:
        """``section.name``, as messages name the key."""
        return f"{self.section}.{self.name}"

    @property
    def type(self) -> str:
        """The value's type, as the reference writes it."""
        return KIND_TYPES[self.kind]

    def value_of(self, manipulator: Any) -> Any:
        """The value ``manipulator`` holds for this key (None: absent)."""
        if self.attribute == "reference":
            return "joint"  # a manipulator holds its tensors about the joints
        if self.section in STRUCTURE_SECTIONS:
            structure = manipulator.structure
            return None if structure is None else getattr(structure, self.attribute)
        owner = manipulator.limits if self.section == "limits" else manipulator
        return getattr(owner, self.attribute)


_LENGTH = f"> 0, at most {_g(UNIT_LIMITS['length'])}"  # the unit check comes first
_MASS = f"> 0, at most {_g(UNIT_LIMITS['mass'])}"
_INERTIA = (
    f"about the centre of mass: each > 0, at most {_g(LIMITS['inertia'])}, and at most the "
    "sum of the other two"
)
_ANGLE_RANGE = f"min < max, each at most {_g(ANGLE_BOUND)} in magnitude"
# A friction coefficient beyond this is no actuator's (the kernel's force limit, 1e13 N,
# reached at 1 cm/s).
FRICTION_LIMIT = 1e15
_FRICTION = f">= 0, at most {_g(FRICTION_LIMIT)}; one number for every actuator or [A, B, C]"


def _length(name: str, doc: str, comment: str, pad: int) -> FileKey:
    return FileKey(
        "geometry", name, name, "length", "m", _LENGTH, doc, comment,
        LIMITS["length"], "length", pad=pad,
    )  # fmt: skip


def _mass(name: str, doc: str) -> FileKey:
    return FileKey(
        "mass", name, f"{name}_mass", "mass", "kg", _MASS, doc, None, LIMITS["mass"], "mass"
    )


def _com(body: str, joint: str, doc: str) -> FileKey:
    return FileKey(
        "mass", f"{body}_com", f"{body}_com", "com", "m", f"0 to geometry.{body}_length", doc,
        f"m, centre of mass from {joint} along the leg", LIMITS["length"], "length",
        derived=f"{body}_length / 2",
    )  # fmt: skip


def _angle_range(name: str, doc: str, about: str) -> FileKey:
    return FileKey(
        "limits", name, name, "range", "deg", _ANGLE_RANGE, doc,
        f"deg, [min, max] of the joint angle {name[:5]} {about}, 0 at the central pose",
        ANGLE_BOUND, absent="[-30.0, 30.0]",
    )  # fmt: skip


# Every key, in the file's order.
DECLARATION: tuple[FileKey, ...] = (
    _length("base_radius",
            "l0 = OA1: radius of the circle of the base joints A1, B1, C1", "l0 = OA1, m", 8),
    _length("platform_radius",
            "r: radius of the circle of the platform joints A4, B4, C4", "r, m", 4),
    _length("height",
            "h: depth of the platform centre G below the base at the central configuration "
            "(z0 points down)",
            "h, m: platform centre below the base at the central configuration", 13),
    FileKey("geometry", "twist_deg", "twist_deg", "angle", "deg",
            f"at most {_g(LIMITS['angle'])} in magnitude",
            "nu: twist angle between G x_G and G A4, eq. (1)", "nu, degrees", LIMITS["angle"],
            pad=9),
    _length("cylinder_length", "l2: length of each cylinder", "l2, m", 4),
    _length("piston_length", "l3 = A3A4: length of each piston", "l3, m", 6),
    _mass("cylinder", "m2: mass of each cylinder"),
    _mass("piston", "m3: mass of each piston"),
    _mass("platform", "mp: mass of the platform"),
    _com("cylinder", "A2", "distance of each cylinder's centre of mass from A2 along the leg"),
    _com("piston", "A3", "distance of each piston's centre of mass from A3 along the leg"),
    FileKey("inertia", "reference", "reference", "reference", "", '"joint" or "com"',
            'the point the tensors below are about: "joint" (A2 and A3, as the paper) or '
            '"com" (each centre of mass; shifted to the joints on reading)',
            '"joint": about A2 and A3 (the paper); "com": about each centre of mass', pad=6),
    FileKey("inertia", "cylinder", "cylinder_inertia", "inertia", "kg m^2", _INERTIA,
            "principal moments of each cylinder along x2 (the leg), y2, z2",
            "about x2 (leg axis), y2, z2"),
    FileKey("inertia", "piston", "piston_inertia", "inertia", "kg m^2", _INERTIA,
            "principal moments of each piston along x3, y3, z3 (the leg)",
            "about x3, y3, z3 (leg axis)", pad=5),
    FileKey("inertia", "platform", "platform_inertia", "inertia", "kg m^2", _INERTIA,
            "principal moments of the platform about G, along x_G, y_G, z_G",
            "about G: x_G, y_G, z_G",
            derived="uniform disc, mass.platform * platform_radius^2 * (1/4, 1/4, 1/2)"),
    FileKey("environment", "gravity", "gravity", "gravity", "m/s^2",
            f">= 0 (along +z0, down), at most {_g(LIMITS['gravity'])}",
            "g: acceleration of gravity, along +z0 (down)",
            "m/s^2, along +z0 (z0 points down)", LIMITS["gravity"], pad=11),
    FileKey("joints", "base_axis", "base_axis", "axes", "",
            f"{' or '.join(map(repr, BASE_AXIS_CHOICES))}, or three non-zero vectors",
            'first (base-fixed) axis of each base universal joint: "vertical" (the paper), '
            '"tangent" (Tsai\'s 3-UPU), or one vector per leg A, B, C, frame 0',
            'first axis of each base joint: "vertical" (the paper), "tangent", or 3 vectors'),
    FileKey("limits", "stroke", "stroke", "range", "m",
            "min < max, 0 <= min, max <= geometry.cylinder_length",
            "[min, max] of each slider position lambda32, checked by every solve",
            "m, [min, max] of each slider position lambda32", LIMITS["length"],
            derived="[0, geometry.cylinder_length]"),
    _angle_range("phi10_deg", "[min, max] of each base joint's first angle phi10 (about the "
                 "base axis), 0 at the central configuration",
                 "about the first (base) axis of each base universal joint"),
    _angle_range("phi21_deg", "[min, max] of each base joint's second angle phi21, 0 at the "
                 "central configuration", "about its second axis"),
    FileKey("limits", "force", "force", "force", "N",
            f"each > 0, at most {_g(FORCE_BOUND)}; one number for every actuator or [A, B, C]",
            "largest force |f| of each actuator: the default force limit of upu3 retime and "
            "upu3 excite (not checked by a solve)",
            "N, largest |f| of each actuator, retime's and excite's default (or [A, B, C])",
            FORCE_BOUND, absent="500.0", pad=3),
    FileKey("stiffness", "actuator", "actuator_stiffness", "stiffness", "N/m",
            f"each > 0, at most {_g(STIFFNESS_LIMIT)}",
            "axial stiffness of each leg's actuator (one number, or [kA, kB, kC]); "
            "the section given: stiffness, deflection and natural frequencies are computed",
            "N/m, axial stiffness of each actuator (or [kA, kB, kC])", STIFFNESS_LIMIT,
            absent="2.0e6"),
    FileKey("collision", "cylinder_radius", "cylinder_radius", "radius", "m", _LENGTH,
            "radius of each cylinder's capsule, on the segment A1 to A1 + l2 u; the section "
            "given: the legs' clearances are computed and checked",
            "m, each cylinder a capsule from A1 to A1 + l2 u", LIMITS["length"], "length",
            absent="0.03"),
    FileKey("collision", "piston_radius", "piston_radius", "radius", "m", _LENGTH,
            "radius of each piston's capsule, from the cylinder's end A1 + l2 u to A4",
            "m, each piston a capsule from A1 + l2 u to A4", LIMITS["length"], "length",
            absent="0.015", pad=4),
    FileKey("collision", "margin", "collision_margin", "margin", "m",
            f">= 0, at most {_g(UNIT_LIMITS['length'])}",
            "the smallest clearance two legs may keep (0 when [collision] is given)",
            "m, required minimum clearance between two legs", LIMITS["length"], "length",
            absent="0.005", pad=13),
    FileKey("structure", "rod_diameter", "rod_diameter", "radius", "m", _LENGTH,
            "diameter of each solid round piston rod; the section given: the legs' Euler "
            "buckling margins are computed and checked",
            "m, the piston rod (solid round), for buckling", LIMITS["length"], "length",
            absent="0.02", pad=6),
    FileKey("structure", "youngs_modulus", "youngs_modulus", "modulus", "Pa",
            f"> 0, at most {_g(MODULUS_LIMIT)}",
            "Young's modulus of the piston rods (2.1e11, steel, when [structure] is given)",
            "Pa, of the rod (steel: 2.1e11)", MODULUS_LIMIT, absent="2.1e11"),
    FileKey("actuators", "viscous", "viscous_friction", "friction", "N s/m", _FRICTION,
            "viscous friction of each actuator: the force it must deliver is the rigid "
            "bodies' plus viscous * v32 + coulomb * sign(v32)",
            "N s/m, viscous friction: + viscous * v32 (one number, or [A, B, C])",
            FRICTION_LIMIT),
    FileKey("actuators", "coulomb", "coulomb_friction", "friction", "N", _FRICTION,
            "Coulomb (dry) friction of each actuator: + coulomb * sign(v32), sign(0) = 0",
            "N, Coulomb friction: + coulomb * sign(v32) (one number, or [A, B, C])",
            FRICTION_LIMIT, pad=4),
)  # fmt: skip

# section -> name -> key, in the file's order.
SECTIONS: dict[str, dict[str, FileKey]] = {}
for _key in DECLARATION:
    SECTIONS.setdefault(_key.section, {})[_key.name] = _key
del _key

# The comment of a section's heading in the written file (at column 25).
SECTION_COMMENTS = {
    "mass": "kg",
    "inertia": "kg m^2, principal moments in the body frames",
    "limits": "checked by every solve (--allow-limits: warn instead)",
    "stiffness": "optional: stiffness and natural frequencies",
    "collision": "optional: the legs' clearances, checked by every solve",
    "structure": "optional: the rods' buckling, checked by every solve",
}

# Sections a manipulator file may hold beside the model's, read elsewhere: [trajectory]
# (upu3.motion.trajectory) describes a motion.
OTHER_SECTIONS = ("trajectory",)


def toml_key(attribute: str) -> str:
    """The ``section.key`` of the file that gives the manipulator's ``attribute``
    (``cylinder_com`` is ``mass.cylinder_com``, ``cylinder_inertia`` is ``inertia.cylinder``)."""
    for key in DECLARATION:
        if key.attribute == attribute:
            return key.dotted
    return attribute


def key_text(key: Any) -> str:
    """A TOML key for a one-line message: as written when plain, else quoted (repr)."""
    text = str(key)
    return text if text.isprintable() and len(text) <= 40 else show(text, 40)


def suggest(name: str, known: list[str]) -> str:
    """The hint after an unknown ``name``: the nearest of ``known`` by spelling, else all."""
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
    for key in DECLARATION:
        owners.setdefault(key.name, []).append(key.dotted)
        if key.attribute != "reference":
            aliases[key.attribute] = key.dotted
    for name, places in owners.items():
        if len(places) == 1:
            aliases.setdefault(name, places[0])
    return aliases


def suggest_key(section: str | None, key: str) -> str:
    """The hint after an unknown ``section.key`` (``section`` None: a key outside any
    section): by meaning first (a section's name, a quantity named as the model's
    attribute, a key of other sections), then by spelling."""
    if key in SECTIONS:
        return f"; [{key}] is a section of its own"
    aliases = _key_aliases()
    if key in aliases:
        return f"; did you mean '{aliases[key]}'?"
    owners = [entry.dotted for entry in DECLARATION if entry.name == key]
    if owners:
        return "; did you mean " + " or ".join(f"'{place}'" for place in owners) + "?"
    layout = list(SECTIONS[section]) if section else []

    def likeness(word: str) -> float:
        return difflib.SequenceMatcher(None, key, word).ratio()

    nearest_alias = max(aliases, key=likeness)
    if not layout or likeness(nearest_alias) > max(likeness(max(layout, key=likeness)), 0.75):
        if likeness(nearest_alias) >= 0.6:
            return f"; did you mean '{aliases[nearest_alias]}'?"
    if not layout:
        return f"; the sections are {', '.join(f'[{name}]' for name in SECTIONS)}"
    return suggest(key, layout)
