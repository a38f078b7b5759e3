"""Forward dynamics: the motion of the mechanism under given actuator forces."""

from .forces import ForceTable, SimulationError
from .forward import simulate
from .result import SimulationResult

__all__ = ["ForceTable", "SimulationError", "SimulationResult", "simulate"]
