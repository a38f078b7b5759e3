"""Forward dynamics: the motion of the mechanism under given actuator forces."""

from .forces import ForceTable
from .forward import SimulationError, SimulationResult, simulate

__all__ = ["ForceTable", "SimulationError", "SimulationResult", "simulate"]
