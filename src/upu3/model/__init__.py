"""The manipulator (the numbers a designer gives), its file format, and the constant
:class:`Model` every method computes with."""

from .constants import LegConstants, Model, build_model
from .limits import Limits
from .manipulator import Manipulator
from .paper import LEG_NAMES

__all__ = ["LEG_NAMES", "LegConstants", "Limits", "Manipulator", "Model", "build_model"]
