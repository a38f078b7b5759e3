"""Forward dynamics: the motion of the mechanism under given actuator forces."""

from .forces import ForceInputError, ForceTable, SimulationError
from .forward import simulate
from .joint_stops import JointLimitStop
from .result import SimulationResult

__all__ = [
    "ForceInputError",
    "ForceTable",
    "JointLimitStop",
    "SimulationError",
    "SimulationResult",
    "simulate",
]
