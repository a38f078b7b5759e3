"""The structural description of the manipulator: the ``[stiffness]``, ``[collision]`` and
``[structure]`` sections of the file.

Each section is optional; an absent one means that analysis is not made (no stiffness, no
clearance, no buckling margin), and nothing else changes. A :class:`Structure` is frozen
and checked when built; :class:`~upu3.model.manipulator.Manipulator` holds one as
``structure`` (None when the file gives none of the three sections).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ..errors import ConfigError, show
from .checks import LIMITS, _number, _positive

# The sections this module reads, and the key each must have when it is given.
STRUCTURE_SECTIONS = ("stiffness", "collision", "structure")
STEEL_YOUNGS_MODULUS = 2.1e11  # Pa, the default of structure.youngs_modulus
# attribute -> the file's key, for messages
_KEYS = {
    "actuator_stiffness": "stiffness.actuator",
    "cylinder_radius": "collision.cylinder_radius",
    "piston_radius": "collision.piston_radius",
    "collision_margin": "collision.margin",
    "rod_diameter": "structure.rod_diameter",
    "youngs_modulus": "structure.youngs_modulus",
}
STIFFNESS_LIMIT = 1e15  # N/m: beyond it a number is not an actuator's
MODULUS_LIMIT = 1e13  # Pa: diamond is about 1.2e12


def per_leg_stiffness(where: str, value: Any) -> tuple[float, float, float]:
    """``value`` (a number, or three, N/m) as the three legs' axial stiffnesses, each > 0."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, list | tuple):
        if len(value) != 3:
            raise ConfigError(f"{where} = {show(value)}: expected a number or [kA, kB, kC] in N/m")
        return tuple(  # type: ignore[return-value]
            _positive(f"{where}[{k}]", v, STIFFNESS_LIMIT) for k, v in enumerate(value)
        )
    number = _positive(where, value, STIFFNESS_LIMIT)
    return (number, number, number)


@dataclass(frozen=True)
class Structure:
    """Stiffness of the actuators, sizes of the legs' capsules, and the piston rod's section.

    Parameters
    ----------
    actuator_stiffness : (float, float, float) or None
        Axial stiffness of each leg's actuator A, B, C, N/m (a single number is given to
        all three); None: no stiffness or natural frequency is computed.
    cylinder_radius, piston_radius : float or None
        Radius of each cylinder's capsule (on the segment ``A1`` to ``A1 + l2 u``) and of
        each piston's (from the cylinder's end to ``A4``), m; None (both): no clearance.
    collision_margin : float
        The smallest clearance between two legs a motion may keep, m (default 0).
    rod_diameter : float or None
        Diameter of the solid round piston rod, m, for Euler buckling; None: no margin.
    youngs_modulus : float
        Young's modulus of the rod, Pa (default 2.1e11, steel).
    """

    actuator_stiffness: tuple[float, float, float] | None = None
    cylinder_radius: float | None = None
    piston_radius: float | None = None
    collision_margin: float | None = None
    rod_diameter: float | None = None
    youngs_modulus: float | None = None

    def __post_init__(self) -> None:
        if self.actuator_stiffness is not None:
            stiffness = per_leg_stiffness(_KEYS["actuator_stiffness"], self.actuator_stiffness)
            object.__setattr__(self, "actuator_stiffness", stiffness)
        for name in ("cylinder_radius", "piston_radius", "rod_diameter"):
            value = getattr(self, name)
            if value is not None:
                value = _positive(_KEYS[name], value, LIMITS["length"], "length")
                object.__setattr__(self, name, value)
        radii = (self.cylinder_radius is None, self.piston_radius is None)
        if radii[0] != radii[1] or (self.collision_margin is not None and all(radii)):
            missing = "cylinder_radius" if radii[0] else "piston_radius"
            raise ConfigError(
                f"{_KEYS[missing]} is missing: [collision] needs cylinder_radius and "
                "piston_radius (m)"
            )
        if not all(radii):
            margin = 0.0 if self.collision_margin is None else self.collision_margin
            margin = _number(_KEYS["collision_margin"], margin, LIMITS["length"], "length")
            if margin < 0.0:
                raise ConfigError(f"{_KEYS['collision_margin']} = {margin!r}: must be >= 0 m")
            object.__setattr__(self, "collision_margin", margin)
        if self.youngs_modulus is not None and self.rod_diameter is None:
            raise ConfigError(
                f"{_KEYS['rod_diameter']} is missing: [structure] needs the rod's diameter (m)"
            )
        if self.rod_diameter is not None:
            modulus = STEEL_YOUNGS_MODULUS if self.youngs_modulus is None else self.youngs_modulus
            modulus = _positive(_KEYS["youngs_modulus"], modulus, MODULUS_LIMIT)
            object.__setattr__(self, "youngs_modulus", modulus)

    @classmethod
    def of(cls, value: Structure | Mapping[str, Any] | None) -> Structure | None:
        """``value`` as a :class:`Structure`: one passes through, a mapping gives its fields
        (``{"actuator_stiffness": 2e6}``), None (or an empty mapping) gives None."""
        if value is None or isinstance(value, Structure):
            return value if value is None or value.given else None
        if isinstance(value, Mapping):
            known = [field.name for field in fields(cls)]
            for key in value:
                if key not in known:
                    raise ConfigError(
                        f"unknown structure field '{key}'; known fields: {', '.join(known)}"
                    )
            structure = cls(**value)
            return structure if structure.given else None
        raise ConfigError(
            f"structure = {show(value)}: expected a upu3.Structure or a mapping of "
            + ", ".join(field.name for field in fields(cls))
        )

    @property
    def given(self) -> bool:
        """Whether any section is given."""
        return self.stiffness_given or self.collision_given or self.buckling_given

    @property
    def stiffness_given(self) -> bool:
        """Whether ``[stiffness]`` is given (stiffness, deflection, natural frequencies)."""
        return self.actuator_stiffness is not None

    @property
    def collision_given(self) -> bool:
        """Whether ``[collision]`` is given (the legs' clearances)."""
        return self.cylinder_radius is not None

    @property
    def buckling_given(self) -> bool:
        """Whether ``[structure]`` is given (the rods' buckling margins)."""
        return self.rod_diameter is not None

    def section_given(self, section: str) -> bool:
        """Whether the file's ``section`` (one of :data:`STRUCTURE_SECTIONS`) is given."""
        return {
            "stiffness": self.stiffness_given,
            "collision": self.collision_given,
            "structure": self.buckling_given,
        }[section]
