"""The manipulator: a constant description of geometry, masses, inertia and gravity.

A :class:`Manipulator` is immutable. It holds the numbers a designer gives
(SI units) and derives from them, never by typing them in, the constant
angles ``delta`` and ``beta`` and the initial slider position ``l1`` of the
paper's eq. (1), the joint points and the constant rotation matrices of
eqs. (2)-(3).

Frames follow ``MODEL.md``: fixed frame ``O x0 y0 z0`` at the centre of the
base with ``z0`` pointing down, towards the platform; legs A, B, C at
azimuths ``alpha = (0, 2pi/3, -2pi/3)``.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from . import paper
from .errors import ConfigError
from .userfiles import read_text

LEG_NAMES = ("A", "B", "C")
LEG_AZIMUTHS = (0.0, 2.0 * math.pi / 3.0, -2.0 * math.pi / 3.0)  # alpha_i, eq. (1)


def rot_x(angle: np.ndarray | float) -> np.ndarray:
    """Passive rotation about x, ``rot(x, a)`` of eq. (3); shape ``angle.shape + (3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack(
        [
            np.stack([one, zero, zero], -1),
            np.stack([zero, c, s], -1),
            np.stack([zero, -s, c], -1),
        ],
        -2,
    )


def rot_y(angle: np.ndarray | float) -> np.ndarray:
    """Passive rotation about y, ``rot(y, a)`` of eq. (3); shape ``angle.shape + (3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack(
        [
            np.stack([c, zero, -s], -1),
            np.stack([zero, one, zero], -1),
            np.stack([s, zero, c], -1),
        ],
        -2,
    )


def rot_z(angle: np.ndarray | float) -> np.ndarray:
    """Passive rotation about z, ``rot(z, a)`` of eq. (3); shape ``angle.shape + (3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack(
        [
            np.stack([c, s, zero], -1),
            np.stack([-s, c, zero], -1),
            np.stack([zero, zero, one], -1),
        ],
        -2,
    )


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


# Magnitudes beyond these are typos, not machines (SI units); they are refused, not clipped.
LIMITS = {"length": 1e4, "mass": 1e9, "inertia": 1e12, "gravity": 1e4, "angle": 360.0}


def plain(value: Any) -> Any:
    """``value`` with NumPy scalars and arrays turned into Python numbers and lists (and
    upu3's derived defaults into plain floats and tuples), for messages and documents."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, float):
        return float(value)
    if isinstance(value, list | tuple):
        items = [plain(v) for v in value]
        return items if isinstance(value, list) else tuple(items)
    if isinstance(value, Mapping):
        return {k: plain(v) for k, v in value.items()}
    return value


def show(value: Any, width: int = 60) -> str:
    """``repr(value)`` of plain numbers (5.0, never np.float64(5.0)), shortened to
    ``width`` characters for one-line messages."""
    text = repr(plain(value))
    return text if len(text) <= width else text[: width - 3] + "..."


def _name(key: Any) -> str:
    """A TOML key for a one-line message: as written when plain, else quoted (repr)."""
    text = str(key)
    return text if text.isprintable() and len(text) <= 40 else show(text, 40)


def _number(where: str, value: Any, limit: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ConfigError(f"{where} = {show(value)}: expected a number")
    try:
        number = float(value)
    except OverflowError:
        raise ConfigError(f"{where} = {show(value)}: too large to be a number") from None
    if not math.isfinite(number):
        raise ConfigError(f"{where} = {number!r}: must be finite")
    if limit is not None and abs(number) > limit:
        raise ConfigError(f"{where} = {number!r}: must be at most {limit:g} in magnitude")
    return number


def _positive(where: str, value: Any, limit: float | None = None) -> float:
    value = _number(where, value, limit)
    if value <= 0.0:
        raise ConfigError(f"{where} = {value!r}: must be > 0")
    return value


def _check_inertia(where: str, moments: tuple[float, float, float]) -> None:
    a, b, c = moments
    if max(moments) > LIMITS["inertia"]:
        raise ConfigError(f"{where} = {list(moments)!r}: must be at most {LIMITS['inertia']:g}")
    if min(moments) <= 0.0:
        raise ConfigError(f"{where} = {list(moments)!r}: every principal moment must be > 0")
    # Triangle inequality of principal moments about the centre of mass
    # (each moment is at most the sum of the other two).
    tol = 1e-12 * (a + b + c)
    if a > b + c + tol or b > a + c + tol or c > a + b + tol:
        raise ConfigError(
            f"{where} = {list(moments)!r}: principal moments about the centre of mass "
            "must obey the triangle inequality (each <= sum of the other two)"
        )


class _Derived(float):
    """A default derived from other parameters (``cylinder_com = l2 / 2``, ...).

    It is a float like any other, but :class:`Manipulator` derives it again whenever it
    is passed back, so that ``dataclasses.replace(m, cylinder_length=1.1)`` moves the
    centre of mass with the cylinder, as the constructor and the TOML reader do.
    """

    __slots__ = ()


class _DerivedMoments(tuple):
    """Principal moments derived from other parameters (the uniform disc of the platform);
    derived again when passed back, as :class:`_Derived`."""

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


@dataclass(frozen=True)
class Manipulator:
    """A 3-UPU parallel manipulator, in SI units.

    Parameters
    ----------
    base_radius : float
        ``l0 = OA1``, radius of the circle of base joints, m.
    platform_radius : float
        ``r``, radius of the circle of platform joints, m.
    height : float
        ``h``, depth of the platform centre G below the base at the central
        configuration, m (``z0`` points down).
    twist_deg : float
        ``nu``, twist angle between ``G x_G`` and ``G A4``, degrees.
    cylinder_length, piston_length : float
        ``l2`` and ``l3``, m.
    cylinder_mass, piston_mass, platform_mass : float
        ``m2``, ``m3``, ``mp``, kg.
    cylinder_com, piston_com : float or None
        Distance of each centre of mass from its joint (A2 for the cylinder,
        A3 for the piston) along the leg, m; ``None``: the middle of the body,
        ``l2 / 2`` and ``l3 / 2``.
    cylinder_inertia : tuple of 3 floats
        Principal moments of the cylinder about A2, in frame 2 (first entry
        about the leg axis ``x2``), kg m^2.
    piston_inertia : tuple of 3 floats
        Principal moments of the piston about A3, in frame 3 (last entry
        about the leg axis ``z3``), kg m^2.
    gravity : float
        ``g``, m/s^2, acting along ``+z0``.
    platform_inertia : tuple of 3 floats or None
        Principal moments of the platform about G, along ``x_G, y_G, z_G`` (parallel
        to frame 0 at the central configuration), kg m^2; ``None``: a uniform disc of
        radius r, ``(mp r^2/4, mp r^2/4, mp r^2/2)``. Only the rotation about z0, which
        vertical base axes leave free, brings it into play (forward dynamics).

        A default (``None``) is derived from the other parameters however the
        manipulator is built (constructor, TOML, ``dataclasses.replace``): replacing
        ``cylinder_length`` moves a default ``cylinder_com`` with it, replacing
        ``platform_radius`` or ``platform_mass`` changes a default disc inertia, while a
        value that was given is kept. The attribute always holds the effective number.
    base_axis : str or three 3-vectors
        First (base-fixed) axis of each base universal joint: ``"vertical"``
        (the paper, eqs. 2-3: ``z1 = -z0``), ``"tangent"`` (Tsai's translational
        3-UPU: ``(-sin alpha_i, cos alpha_i, 0)``) or one vector per leg, frame 0.
        The second axis is normal to it and to the leg; the platform joints
        follow the translational conditions (platform-fixed axis parallel to
        the base-fixed one, the two middle axes parallel).

    Notes
    -----
    A derived default read off one manipulator stays a default when passed to another
    (``Manipulator(cylinder_com=m.cylinder_com, ...)`` derives it again); pass
    ``float(m.cylinder_com)`` to fix the number. :meth:`to_toml` and :meth:`to_dict`
    write the effective numbers, so a file read back gives them as given values.

    Inertia tensors are stored about the joint points, as the paper's
    eqs. (12) and (22) use them. :meth:`from_toml` also accepts them about
    each centre of mass (``reference = "com"``) and shifts them.
    """

    base_radius: float = paper.BASE_RADIUS
    platform_radius: float = paper.PLATFORM_RADIUS
    height: float = paper.HEIGHT
    twist_deg: float = paper.TWIST_DEG
    cylinder_length: float = paper.CYLINDER_LENGTH
    piston_length: float = paper.PISTON_LENGTH
    cylinder_mass: float = paper.CYLINDER_MASS
    piston_mass: float = paper.PISTON_MASS
    platform_mass: float = paper.PLATFORM_MASS
    cylinder_com: float | None = None
    piston_com: float | None = None
    cylinder_inertia: tuple[float, float, float] = paper.CYLINDER_INERTIA
    piston_inertia: tuple[float, float, float] = paper.PISTON_INERTIA
    gravity: float = paper.GRAVITY
    base_axis: str | tuple[tuple[float, float, float], ...] = "vertical"
    platform_inertia: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "base_axis", _base_axis_value("base_axis", self.base_axis))
        for name, kind in (
            ("base_radius", "length"),
            ("platform_radius", "length"),
            ("height", "length"),
            ("cylinder_length", "length"),
            ("piston_length", "length"),
            ("cylinder_mass", "mass"),
            ("piston_mass", "mass"),
            ("platform_mass", "mass"),
        ):
            object.__setattr__(self, name, _positive(name, getattr(self, name), LIMITS[kind]))
        for name, kind in (("twist_deg", "angle"), ("gravity", "gravity")):
            object.__setattr__(self, name, _number(name, getattr(self, name), LIMITS[kind]))
        for name, length in (
            ("cylinder_com", self.cylinder_length),
            ("piston_com", self.piston_length),
        ):
            value = getattr(self, name)
            if value is None or isinstance(value, _Derived):
                value = _Derived(length / 2.0)  # the middle of the body
            else:
                value = _number(name, value, LIMITS["length"])
            object.__setattr__(self, name, value)
        if not 0.0 <= self.cylinder_com <= self.cylinder_length:
            raise ConfigError(
                f"cylinder_com = {self.cylinder_com!r}: must lie on the cylinder, "
                f"0 <= cylinder_com <= cylinder_length = {self.cylinder_length!r} m"
            )
        if not 0.0 <= self.piston_com <= self.piston_length:
            raise ConfigError(
                f"piston_com = {self.piston_com!r}: must lie on the piston, "
                f"0 <= piston_com <= piston_length = {self.piston_length!r} m"
            )
        for name in ("cylinder_inertia", "piston_inertia"):
            raw = getattr(self, name)
            if isinstance(raw, str | bytes) or np.ndim(raw) != 1 or len(raw) != 3:
                raise ConfigError(f"{name} = {show(raw)}: expected three principal moments")
            moments = tuple(_number(f"{name}[{k}]", v) for k, v in enumerate(raw))
            object.__setattr__(self, name, moments)
        raw = self.platform_inertia
        if raw is None or isinstance(raw, _DerivedMoments):
            disc = self.platform_mass * self.platform_radius**2  # uniform disc of radius r
            moments = _DerivedMoments((disc / 4.0, disc / 4.0, disc / 2.0))
        else:
            if isinstance(raw, str | bytes) or np.ndim(raw) != 1 or len(raw) != 3:
                raise ConfigError(
                    f"platform_inertia = {show(raw)}: expected three principal moments"
                )
            moments = tuple(_number(f"platform_inertia[{k}]", v) for k, v in enumerate(raw))
        object.__setattr__(self, "platform_inertia", moments)
        _check_inertia("platform_inertia (about G)", moments)
        # The moments must be physical about each centre of mass.
        _check_inertia("cylinder_inertia (about its centre of mass)", self.cylinder_inertia_com)
        _check_inertia("piston_inertia (about its centre of mass)", self.piston_inertia_com)
        legs = self.central_leg_vectors / self.central_leg_length
        along = np.abs(np.einsum("ij,ij->i", legs, self.base_axis_vectors))
        if np.any(along >= 1.0 - 1e-12):
            leg = LEG_NAMES[int(np.argmax(along))]
            raise ConfigError(
                f"base_radius = {self.base_radius!r}, platform_radius = {self.platform_radius!r}, "
                f"twist_deg = {self.twist_deg!r}, base_axis = {self.base_axis!r}: leg {leg} lies "
                "along the first axis of its base joint at the central configuration "
                "(singular universal joint)"
            )
        condition = np.linalg.cond(legs)
        if not condition < 1e8:
            raise ConfigError(
                f"height = {self.height!r}, twist_deg = {self.twist_deg!r}: the legs' directions "
                f"are (nearly) coplanar at the central configuration (condition number "
                f"{condition:.3g}): a parallel singularity, the actuators cannot move the platform"
            )
        slider = self.initial_slider
        if not 0.0 < slider < self.cylinder_length:
            raise ConfigError(
                f"height = {self.height!r}: the central configuration needs a slider position "
                f"l1 = h/sin(beta) - l3 = {slider!r} m, outside (0, cylinder_length = "
                f"{self.cylinder_length!r} m); the mechanism cannot be assembled there"
            )

    # ----------------------------------------------------------------- builders
    @classmethod
    def paper(cls) -> Manipulator:
        """The manipulator of the paper's application (:mod:`upu3.paper`)."""
        return cls()

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str = "config") -> Manipulator:
        """Build from a nested mapping with the TOML layout of :meth:`to_toml`.

        Every key is optional; missing keys take the paper's values. Unknown
        sections or keys raise :class:`~upu3.errors.ConfigError` naming the
        nearest known key.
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
            c2 = values.get(
                "cylinder_com", values.get("cylinder_length", paper.CYLINDER_LENGTH) / 2
            )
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
        try:
            return cls(**values)
        except ConfigError as error:
            raise ConfigError(f"{source}: {error}") from None

    @classmethod
    def from_toml(cls, path: str | Path) -> Manipulator:
        """Load a manipulator from a TOML file (layout of :meth:`to_toml`)."""
        path = Path(path)
        text = read_text(path, "--config", "TOML", ConfigError, max_bytes=10_000_000)
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as error:
            raise ConfigError(f"{path}: invalid TOML: {error}") from None
        return cls.from_mapping(data, source=str(path))

    def to_toml(self) -> str:
        """The manipulator as TOML, every key written, inertia about the joints."""

        def num(x: float) -> str:
            return repr(float(x))

        if isinstance(self.base_axis, str):
            axis = f'"{self.base_axis}"'
        else:
            axis = (
                "["
                + ", ".join(
                    "[" + ", ".join(num(v) for v in vector) + "]" for vector in self.base_axis
                )
                + "]"
            )
        j2 = ", ".join(num(v) for v in self.cylinder_inertia)
        j3 = ", ".join(num(v) for v in self.piston_inertia)
        jp = ", ".join(num(v) for v in self.platform_inertia)
        return (
            "# upu3 manipulator description (SI units). Every key is optional;\n"
            "# missing keys take the values of Staicu & Popa's application.\n"
            "[geometry]\n"
            f"base_radius = {num(self.base_radius)}        # l0 = OA1, m\n"
            f"platform_radius = {num(self.platform_radius)}    # r, m\n"
            f"height = {num(self.height)}             "
            "# h, m: platform centre below the base at the central configuration\n"
            f"twist_deg = {num(self.twist_deg)}         # nu, degrees\n"
            f"cylinder_length = {num(self.cylinder_length)}    # l2, m\n"
            f"piston_length = {num(self.piston_length)}      # l3, m\n"
            "\n[mass]                   # kg\n"
            f"cylinder = {num(self.cylinder_mass)}\n"
            f"piston = {num(self.piston_mass)}\n"
            f"platform = {num(self.platform_mass)}\n"
            f"cylinder_com = {num(self.cylinder_com)}       "
            "# m, centre of mass from A2 along the leg\n"
            f"piston_com = {num(self.piston_com)}         "
            "# m, centre of mass from A3 along the leg\n"
            "\n[inertia]                # kg m^2, principal moments in the body frames\n"
            'reference = "joint"      # "joint": about A2 and A3 (the paper); '
            '"com": about each centre of mass\n'
            f"cylinder = [{j2}]   # about x2 (leg axis), y2, z2\n"
            f"piston = [{j3}]     # about x3, y3, z3 (leg axis)\n"
            f"platform = [{jp}]   # about G: x_G, y_G, z_G (default: uniform disc)\n"
            "\n[environment]\n"
            f"gravity = {num(self.gravity)}           # m/s^2, along +z0 (z0 points down)\n"
            "\n[joints]\n"
            f"base_axis = {axis}   "
            '# first axis of each base joint: "vertical" (the paper), "tangent", or 3 vectors\n'
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain dictionary of the defining parameters (SI units), the derived defaults
        as their effective numbers."""
        return plain(asdict(self))

    # ------------------------------------------------------- derived constants
    @cached_property
    def twist(self) -> float:
        """``nu`` in radians."""
        return math.radians(self.twist_deg)

    @cached_property
    def horizontal_leg_length(self) -> float:
        """Horizontal projection of each leg at the central configuration, m."""
        r, nu, l0 = self.platform_radius, self.twist, self.base_radius
        return math.hypot(l0 - r * math.cos(nu), r * math.sin(nu))

    @cached_property
    def delta(self) -> float:
        """``delta`` of eq. (1): ``(l0 - r cos nu) tan(delta) = r sin nu``, rad."""
        r, nu, l0 = self.platform_radius, self.twist, self.base_radius
        return math.atan2(r * math.sin(nu), l0 - r * math.cos(nu))

    @cached_property
    def beta(self) -> float:
        """``beta`` of eq. (1): ``r sin(nu) tan(beta) = h sin(delta)``, rad.

        Written as ``tan(beta) = h / horizontal_leg_length``, the same relation
        (``r sin nu / sin delta`` is the horizontal leg length) that also holds
        for ``nu = 0``.
        """
        return math.atan2(self.height, self.horizontal_leg_length)

    @cached_property
    def central_leg_length(self) -> float:
        """``A1A4 = h / sin(beta)`` at the central configuration, m."""
        return self.height / math.sin(self.beta)

    @cached_property
    def initial_slider(self) -> float:
        """``l1 = h / sin(beta) - l3``, slider position at the central configuration, m."""
        return self.central_leg_length - self.piston_length

    @cached_property
    def central_position(self) -> np.ndarray:
        """Position of G at the central configuration, ``(0, 0, h)``, m; shape (3,)."""
        return np.array([0.0, 0.0, self.height])

    @cached_property
    def azimuths(self) -> np.ndarray:
        """Leg azimuths ``alpha_i`` (A, B, C), rad; shape (3,)."""
        return np.array(LEG_AZIMUTHS)

    @cached_property
    def base_joints(self) -> np.ndarray:
        """Base joint centres ``A1_i = l0 (cos alpha_i, sin alpha_i, 0)``, frame 0, m; (3, 3)."""
        a = self.azimuths
        return self.base_radius * np.stack([np.cos(a), np.sin(a), np.zeros(3)], -1)

    @cached_property
    def platform_joint_offsets(self) -> np.ndarray:
        """``A4_i - G = r (cos(alpha_i + nu), sin(alpha_i + nu), 0)``, frame 0, m; (3, 3)."""
        a = self.azimuths + self.twist
        return self.platform_radius * np.stack([np.cos(a), np.sin(a), np.zeros(3)], -1)

    @cached_property
    def central_leg_vectors(self) -> np.ndarray:
        """``A4 - A1`` of each leg at the central configuration, frame 0, m; (3, 3)."""
        return self.central_position + self.platform_joint_offsets - self.base_joints

    @cached_property
    def base_axis_vectors(self) -> np.ndarray:
        """Unit first axis ``z1`` of each base joint in frame 0; shape (3, 3)."""
        if self.base_axis == "vertical":
            return np.tile([0.0, 0.0, -1.0], (3, 1))  # eqs. (2)-(3): z1 = -z0
        if self.base_axis == "tangent":
            a = self.azimuths
            return np.stack([-np.sin(a), np.cos(a), np.zeros(3)], -1)
        axes = np.array(self.base_axis, dtype=float)
        return axes / np.linalg.norm(axes, axis=1, keepdims=True)

    @cached_property
    def base_joint_frames(self) -> np.ndarray:
        """Constant part of ``p10`` of eq. (2), ``p10^i = rot(z, phi10^i) @ base_joint_frames[i]``.

        Rows: ``x1`` along the leg's central direction projected normal to the
        base axis, ``y1 = z1 x x1``, ``z1`` the base axis; so that ``phi10 = 0``
        at the central configuration. For vertical axes this is the paper's
        ``a_delta theta_3 a_alpha^i`` (eqs. 2-3). Shape (3, 3, 3).
        """
        frames = []
        for axis, leg in zip(self.base_axis_vectors, self.central_leg_vectors, strict=True):
            normal = leg - axis * (axis @ leg)
            x1 = normal / np.linalg.norm(normal)
            frames.append(np.stack([x1, np.cross(axis, x1), axis]))
        return np.stack(frames)

    @cached_property
    def cylinder_offsets(self) -> np.ndarray:
        """``beta_i``: the angle of each leg from the plane normal to its base axis at the
        central configuration, so that ``phi21 = 0`` there, rad; shape (3,).

        For vertical axes every ``beta_i`` is the ``beta`` of eq. (1).
        """
        legs = self.central_leg_vectors
        along = np.einsum("ij,ij->i", legs, self.base_axis_vectors)
        normal = np.linalg.norm(legs - along[:, None] * self.base_axis_vectors, axis=1)
        return np.arctan2(-along, normal)

    @cached_property
    def cylinder_frame_offsets(self) -> np.ndarray:
        """Constant part of ``p21`` of eq. (2), ``a_beta theta_1^T``, per leg; shape (3, 3, 3).

        ``p21^i = rot(z, phi21^i) @ cylinder_frame_offsets[i]``.
        """
        theta1 = rot_x(math.pi / 2.0)  # eq. (3)
        return rot_z(self.cylinder_offsets) @ theta1.T

    @cached_property
    def gravity_vector(self) -> np.ndarray:
        """``g (0, 0, 1)`` in frame 0 (z0 points down), m/s^2; shape (3,)."""
        return np.array([0.0, 0.0, self.gravity])

    @cached_property
    def cylinder_inertia_com(self) -> tuple[float, float, float]:
        """Principal moments of the cylinder about its centre of mass, kg m^2."""
        moments = np.array(self.cylinder_inertia, dtype=float)
        for k in (1, 2):
            moments[k] -= self.cylinder_mass * self.cylinder_com**2
        return tuple(float(v) for v in moments)

    @cached_property
    def piston_inertia_com(self) -> tuple[float, float, float]:
        """Principal moments of the piston about its centre of mass, kg m^2."""
        moments = np.array(self.piston_inertia, dtype=float)
        for k in (0, 1):
            moments[k] -= self.piston_mass * self.piston_com**2
        return tuple(float(v) for v in moments)
