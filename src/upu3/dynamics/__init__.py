"""Inverse dynamics: one result contract, a registry of methods (the recursive matrix
method, eqs. 12-17, and Lagrange's equations with multipliers, eqs. 18-23)."""

from .prepared import Solver
from .registry import (
    METHODS,
    inverse_dynamics,
    inverse_dynamics_chunks,
    solve_motion,
    solve_motion_chunks,
)
from .result import InverseDynamicsResult, JointReactions
from .sizing import ActuatorSizing, Sizing, size_actuators

__all__ = [
    "METHODS",
    "ActuatorSizing",
    "InverseDynamicsResult",
    "JointReactions",
    "Sizing",
    "Solver",
    "inverse_dynamics",
    "inverse_dynamics_chunks",
    "size_actuators",
    "solve_motion",
    "solve_motion_chunks",
]
