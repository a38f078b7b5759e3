"""Forward dynamics: the motion of the mechanism under given actuator forces."""

from .forces import ForceTable, SimulationError
from .forward import JointLimitStop, simulate
from .result import SimulationResult

__all__ = ["ForceTable", "JointLimitStop", "SimulationError", "SimulationResult", "simulate"]
