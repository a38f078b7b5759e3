"""The methods as readable NumPy code: the reference the compiled kernel is held against.

Each takes ``(model, position, velocity, acceleration, time, reactions, condition_limits)`` on
checked (N, 3) arrays and fills an :class:`InverseDynamicsResult`
(each :class:`~upu3.dynamics.core.Method` of :data:`~upu3.dynamics.core.METHODS` holds
one). The compiled path runs them only for a pose the kernel leaves to them
(``R_FALLBACK`` of :mod:`.kernel.checks`), never to word an error.
"""

from __future__ import annotations

import numpy as np

from ..conditioning import ConditionLimits
from ..kinematics.velocity import solve_kinematics
from ..model.constants import Model
from .friction import with_friction
from .lagrange import lagrange_inverse_dynamics
from .recursive import recursive_inverse_dynamics
from .result import InverseDynamicsResult


def recursive_reference(
    model: Model,
    position: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    time: np.ndarray | None,
    reactions: bool,
    condition_limits: ConditionLimits,
) -> InverseDynamicsResult:
    """The recursive method (:mod:`.recursive`) on NumPy arrays: the reference."""
    kinematics = solve_kinematics(model, position, velocity, acceleration, time, condition_limits)
    result = recursive_inverse_dynamics(model, kinematics, time, reactions)
    return InverseDynamicsResult(
        method="recursive",
        time=time,
        position=kinematics.configuration.platform_position,
        velocity=kinematics.platform_velocity,
        acceleration=kinematics.platform_acceleration,
        joint_position=kinematics.configuration.joint_position,
        joint_velocity=kinematics.joint_velocity,
        joint_acceleration=kinematics.joint_acceleration,
        force=with_friction(model, result.force, kinematics.joint_velocity),
        reactions=result.reactions,
    )


def lagrange_reference(
    model: Model,
    position: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    time: np.ndarray | None,
    reactions: bool,
    condition_limits: ConditionLimits,
) -> InverseDynamicsResult:
    """Lagrange's method (:mod:`.lagrange`) on NumPy arrays: the reference."""
    result = lagrange_inverse_dynamics(
        model, position, velocity, acceleration, time, reactions, condition_limits
    )
    return InverseDynamicsResult(
        method="lagrange",
        time=time,
        position=position,
        velocity=velocity,
        acceleration=acceleration,
        joint_position=result.joint_position,
        joint_velocity=result.joint_velocity,
        joint_acceleration=result.joint_acceleration,
        force=with_friction(model, result.force, result.joint_velocity),
        reactions=result.reactions,
        multipliers=result.multipliers,
    )
