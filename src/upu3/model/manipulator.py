"""The manipulator: a constant description of geometry, masses, inertia and gravity.

A :class:`Manipulator` is immutable. It holds the numbers a designer gives
(SI units) and checks them; from them, never by typing them in, its constant
:class:`~upu3.model.constants.Model` derives the angles ``delta`` and ``beta``
and the initial slider position ``l1`` of the paper's eq. (1), the joint
points and the constant rotation matrices of eqs. (2)-(3).

Frames follow the project's conventions (docs/theory.md, "Frames and geometry"): fixed frame
``O x0 y0 z0`` at the centre of the base with ``z0`` pointing down, towards the platform;
legs A, B, C at azimuths ``alpha = (0, 2pi/3, -2pi/3)``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from contextvars import ContextVar
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Generic, TypeVar, overload

import numpy as np

from ..conditioning import DEFAULT_LIMITS, actuation_condition
from ..errors import ConfigError, plain, show
from . import paper
from .checks import (
    LIMITS,
    DerivedFloat,
    DerivedMoments,
    _base_axis_value,
    _check_gravity,
    _check_leg_inertia,
    _check_platform_inertia,
    _friction_value,
    _number,
    _positive,
)
from .config import dump_toml, parse_mapping, read_toml
from .constants import Model, build_model
from .declaration import DECLARATION, toml_key
from .limits import Limits
from .paper import LEG_NAMES
from .structure import Structure

# How a message names a parameter: by its attribute for the constructor, by its TOML key
# (``mass.cylinder_com``) while :meth:`Manipulator.from_mapping` builds from a file.
_NAMES: ContextVar[Callable[[str], str]] = ContextVar("_NAMES", default=str)


class _FromModel:
    """A constant of the manipulator's :class:`~upu3.model.constants.Model`, read through
    the manipulator (``m.beta`` is ``m.model.beta``)."""

    def __init__(self, doc: str) -> None:
        self.__doc__ = doc

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, instance: Any, owner: type | None = None) -> Any:
        if instance is None:
            return self
        return getattr(instance._model, self.name)


Given = TypeVar("Given")
Held = TypeVar("Held")


_TYPING_ONLY = "Normalised describes a field to type checkers; it is never a run-time field"


class Normalised(Generic[Given, Held]):
    """For type checkers: a field given to the constructor as ``Given`` and held, once
    normalised in ``__post_init__``, as ``Held`` (the descriptor protocol, as a
    dataclass field: its ``__init__`` takes what ``__set__`` takes, the attribute reads
    as what ``__get__`` gives). Only annotations use it; at run time the field is plain."""

    @overload
    def __get__(self, instance: None, owner: type) -> Normalised[Given, Held]: ...
    @overload
    def __get__(self, instance: object, owner: type) -> Held: ...
    def __get__(self, instance: object, owner: type) -> Any:
        raise TypeError(_TYPING_ONLY)  # never reached: the run-time field is plain

    def __set__(self, instance: object, value: Given) -> None:
        raise TypeError(_TYPING_ONLY)


# The fields given as one type and held, once checked, as another (for type checkers; at
# run time the fields are plain): a centre of mass None (the middle of the body) is held
# as that distance, m; principal moments given as any three numbers (a list) or None (a
# uniform disc) are held as a tuple of three floats, kg m^2; a friction coefficient as one
# float, or a tuple of three (one per actuator) when given as three numbers.
if TYPE_CHECKING:
    _Length = Normalised[float | None, float]
    _Moments = Normalised[Sequence[float], tuple[float, float, float]]
    _DefaultMoments = Normalised[Sequence[float] | None, tuple[float, float, float]]
    _Friction = Normalised[float | Sequence[float], float | tuple[float, float, float]]
else:
    _Length = float | None
    _Moments = tuple[float, float, float]
    _DefaultMoments = tuple[float, float, float] | None
    _Friction = float | tuple[float, float, float]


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
    limits : Limits or mapping or None
        The joint limits every solve checks (the ``[limits]`` section).
    structure : Structure or mapping or None
        The actuators' stiffness, the legs' capsules and the rods' section (the
        ``[stiffness]``, ``[collision]`` and ``[structure]`` sections); None: no
        structural analysis.
    viscous_friction, coulomb_friction : float or tuple of 3 floats
        Friction of the actuators, N s/m and N, >= 0: one number for every actuator or
        one per actuator A, B, C. The force actuator i must deliver is the rigid bodies'
        plus ``viscous_i * v32_i + coulomb_i * sign(v32_i)`` (``sign(0) = 0``); 0: none.

    Notes
    -----
    A derived default read off one manipulator stays a default when passed to another
    (``Manipulator(cylinder_com=m.cylinder_com, ...)`` derives it again); pass
    ``float(m.cylinder_com)`` to fix the number. :meth:`to_toml` writes a derived
    default as a commented-out line saying how it is derived, so that a file edited and
    read back derives it again; :meth:`to_dict` gives the effective numbers.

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
    cylinder_com: _Length = None
    piston_com: _Length = None
    cylinder_inertia: _Moments = paper.CYLINDER_INERTIA
    piston_inertia: _Moments = paper.PISTON_INERTIA
    gravity: float = paper.GRAVITY
    base_axis: str | tuple[tuple[float, float, float], ...] = "vertical"
    platform_inertia: _DefaultMoments = None
    if TYPE_CHECKING:  # given as a mapping or None, always a Limits (a Structure) after
        limits: Normalised[Limits | Mapping[str, Any] | None, Limits] = Normalised()
        structure: Normalised[Structure | Mapping[str, Any] | None, Structure | None] = Normalised()
    else:
        limits: Limits | Mapping[str, Any] | None = None
        structure: Structure | Mapping[str, Any] | None = None
    viscous_friction: _Friction = 0.0
    coulomb_friction: _Friction = 0.0

    def __post_init__(self) -> None:
        key = _NAMES.get()  # attribute -> the name the user wrote (a TOML key from a file)
        object.__setattr__(self, "base_axis", _base_axis_value(key("base_axis"), self.base_axis))
        # The lengths and masses (> 0), then the angle and gravity, as the file declares them.
        for kinds, check in ((("length", "mass"), _positive), (("angle", "gravity"), _number)):
            for entry in DECLARATION:
                if entry.kind in kinds:
                    name = entry.attribute
                    value = check(key(name), getattr(self, name), entry.limit, entry.unit_check)
                    object.__setattr__(self, name, value)
        _check_gravity(key("gravity"), self.gravity)
        for entry in DECLARATION:
            if entry.kind == "friction":
                value = _friction_value(key(entry.attribute), getattr(self, entry.attribute),
                                        entry.limit)  # fmt: skip
                object.__setattr__(self, entry.attribute, value)
        for name, length, body in (
            ("cylinder_com", "cylinder_length", "cylinder"),
            ("piston_com", "piston_length", "piston"),
        ):
            value = getattr(self, name)
            if value is None or isinstance(value, DerivedFloat):
                value = DerivedFloat(getattr(self, length) / 2.0)  # the middle of the body
            else:
                value = _number(key(name), value, LIMITS["length"], "length")
            object.__setattr__(self, name, value)
            if not 0.0 <= value <= getattr(self, length):
                raise ConfigError(
                    f"{key(name)} = {value!r}: must lie on the {body}, "
                    f"0 <= {key(name)} <= {key(length)} = {getattr(self, length)!r} m"
                )
        for name in ("cylinder_inertia", "piston_inertia"):
            raw = getattr(self, name)
            if isinstance(raw, str | bytes) or np.ndim(raw) != 1 or len(raw) != 3:
                raise ConfigError(f"{key(name)} = {show(raw)}: expected three principal moments")
            moments = tuple(_number(f"{key(name)}[{k}]", v) for k, v in enumerate(raw))
            object.__setattr__(self, name, moments)
        raw = self.platform_inertia
        if raw is None or isinstance(raw, DerivedMoments):
            disc = self.platform_mass * self.platform_radius**2  # uniform disc of radius r
            moments = DerivedMoments((disc / 4.0, disc / 4.0, disc / 2.0))
        else:
            if isinstance(raw, str | bytes) or np.ndim(raw) != 1 or len(raw) != 3:
                raise ConfigError(
                    f"{key('platform_inertia')} = {show(raw)}: expected three principal moments"
                )
            moments = tuple(
                _number(f"{key('platform_inertia')}[{k}]", v) for k, v in enumerate(raw)
            )
        object.__setattr__(self, "platform_inertia", moments)
        _check_platform_inertia(self, key)
        limits = Limits.of(self.limits).resolved(self.cylinder_length, key("cylinder_length"))
        object.__setattr__(self, "limits", limits)
        object.__setattr__(self, "structure", Structure.of(self.structure))
        model = build_model(self)
        object.__setattr__(self, "_model", model)
        # The moments must be physical about each centre of mass.
        _check_leg_inertia(self, "cylinder", model.cylinder_inertia_com, key)
        _check_leg_inertia(self, "piston", model.piston_inertia_com, key)
        legs = model.central_leg_vectors / model.central_leg_length
        along = np.abs(np.einsum("ij,ij->i", legs, model.base_axis_vectors))
        if np.any(along >= 1.0 - 1e-12):
            leg = LEG_NAMES[int(np.argmax(along))]
            raise ConfigError(
                f"{key('base_radius')} = {self.base_radius!r}, "
                f"{key('platform_radius')} = {self.platform_radius!r}, "
                f"{key('twist_deg')} = {self.twist_deg!r}, "
                f"{key('base_axis')} = {show(self.base_axis)}: leg {leg} "
                "lies along the first axis of its base joint at the central configuration "
                "(singular universal joint)"
            )
        condition = float(actuation_condition(legs[None])[0])
        if not condition <= DEFAULT_LIMITS.error:
            raise ConfigError(
                f"{key('height')} = {self.height!r}, {key('twist_deg')} = {self.twist_deg!r}: "
                "the legs' directions "
                f"are (nearly) coplanar at the central configuration (condition number "
                f"{condition:.3g}, limit {DEFAULT_LIMITS.error:.3g}): a parallel singularity, "
                "the actuators cannot move the platform"
            )
        slider = model.initial_slider
        if not 0.0 < slider < self.cylinder_length:
            raise ConfigError(
                f"{key('height')} = {self.height!r}: the central configuration needs a slider "
                f"position l1 = h/sin(beta) - l3 = {slider!r} m, outside (0, "
                f"{key('cylinder_length')} = {self.cylinder_length!r} m); the mechanism cannot "
                "be assembled there"
            )

    # ----------------------------------------------------------------- builders
    @classmethod
    def paper(cls) -> Manipulator:
        """The manipulator of the paper's application (:mod:`upu3.model.paper`)."""
        return cls()

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str = "config") -> Manipulator:
        """Build from a nested mapping with the TOML layout of :meth:`to_toml`.

        Every key is optional; missing keys take the paper's values. Unknown
        sections or keys raise :class:`~upu3.errors.ConfigError` naming the
        nearest known key.
        """
        values = parse_mapping(data, source)
        names = _NAMES.set(toml_key)  # messages name the file's keys
        try:
            return cls(**values)
        except ConfigError as error:
            raise ConfigError(f"{source}: {error}") from None
        finally:
            _NAMES.reset(names)

    @classmethod
    def from_toml(cls, path: str | Path) -> Manipulator:
        """Load a manipulator from a TOML file (layout of :meth:`to_toml`)."""
        return cls.from_mapping(*read_toml(path))

    def to_toml(self) -> str:
        """The manipulator as TOML, inertia about the joints: every given value, and each
        derived default commented out (:func:`~upu3.model.config.dump_toml`)."""
        return dump_toml(self)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """The manipulator in the nested form of its file and of :meth:`from_mapping`:
        ``{"geometry": {"base_radius": 0.6, ...}, "mass": {...}, ...}``, SI units (angles
        in degrees where the key says ``_deg``), plain Python numbers.

        Every key of every section (inertia about the joints), the derived defaults as
        their effective numbers; an absent joint limit is left out.
        ``Manipulator.from_mapping(m.to_dict()) == m``.
        """
        document: dict[str, dict[str, Any]] = {}
        for key in DECLARATION:
            value = key.value_of(self)
            if value is not None:
                document.setdefault(key.section, {})[key.name] = plain(value)
        return document

    # ------------------------------------------------------- derived constants
    @property
    def model(self) -> Model:
        """The constant :class:`~upu3.model.constants.Model` of this manipulator (built
        once, with the manipulator): what every method computes with."""
        return self._model

    twist = _FromModel("``nu`` in radians.")
    horizontal_leg_length = _FromModel(
        "Horizontal projection of each leg at the central configuration, m."
    )
    delta = _FromModel("``delta`` of eq. (1): ``(l0 - r cos nu) tan(delta) = r sin nu``, rad.")
    beta = _FromModel("``beta`` of eq. (1): ``r sin(nu) tan(beta) = h sin(delta)``, rad.")
    central_leg_length = _FromModel("``A1A4 = h / sin(beta)`` at the central configuration, m.")
    initial_slider = _FromModel(
        "``l1 = h / sin(beta) - l3``, slider position at the central configuration, m."
    )
    central_position = _FromModel("G at the central configuration, ``(0, 0, h)``, m; (3,).")
    base_joints = _FromModel("Base joint centres ``A1_i``, frame 0, m; shape (3, 3).")
    platform_joint_offsets = _FromModel("``A4_i - G``, frame 0, m; shape (3, 3).")
    central_leg_vectors = _FromModel("``A4 - A1`` at the central configuration, m; (3, 3).")
    base_axis_vectors = _FromModel("Unit first axis ``z1`` of each base joint, frame 0; (3, 3).")
    base_joint_frames = _FromModel("Constant part of ``p10`` of eq. (2); shape (3, 3, 3).")
    cylinder_offsets = _FromModel("``beta_i`` of each leg, rad; shape (3,).")
    cylinder_frame_offsets = _FromModel("Constant part of ``p21`` of eq. (2); (3, 3, 3).")
    gravity_vector = _FromModel("``g (0, 0, 1)`` in frame 0, m/s^2; shape (3,).")
    cylinder_inertia_com = _FromModel("Cylinder's principal moments about its centre, kg m^2.")
    piston_inertia_com = _FromModel("Piston's principal moments about its centre, kg m^2.")
    lagrange_constants = _FromModel("The constants of each leg's Lagrange equations.")
