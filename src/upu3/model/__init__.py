"""The manipulator (the numbers a designer gives), its file format, and the constant
:class:`Model` every method computes with."""

from .constants import LegConstants, Model, build_model
from .limits import Limits
from .manipulator import Manipulator
from .paper import LEG_NAMES
from .structure import Structure

__all__ = [
    "LEG_NAMES",
    "LegConstants",
    "Limits",
    "Manipulator",
    "Model",
    "Structure",
    "build_model",
]
