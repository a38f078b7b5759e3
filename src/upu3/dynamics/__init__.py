"""Inverse dynamics: one result contract, two methods (the recursive matrix method, eqs.
12-17, and Lagrange's equations with multipliers, eqs. 18-23), two engines (the compiled
kernel and the readable NumPy reference).

:mod:`.api` holds the public calls, :mod:`.core` the one computation they wrap, :mod:`.batch`
the kernel's glue, :mod:`.compiled` the prepared :class:`Solver`, :mod:`.kernel` the kernel;
:mod:`.recursive` and :mod:`.lagrange` are the paper's methods in NumPy.
"""

from .api import (
    ENGINES,
    FORCE_LIMIT,
    METHODS,
    MULTIPLIER_METHODS,
    Method,
    inverse_dynamics,
    inverse_dynamics_chunks,
    solve_motion,
    solve_motion_chunks,
)
from .compiled import Solver
from .result import InverseDynamicsResult, JointReactions, gather_results
from .sizing import ActuatorSizing, Sizing, size_actuators

__all__ = [
    "ENGINES",
    "FORCE_LIMIT",
    "METHODS",
    "MULTIPLIER_METHODS",
    "ActuatorSizing",
    "InverseDynamicsResult",
    "JointReactions",
    "Method",
    "Sizing",
    "Solver",
    "gather_results",
    "inverse_dynamics",
    "inverse_dynamics_chunks",
    "size_actuators",
    "solve_motion",
    "solve_motion_chunks",
]
