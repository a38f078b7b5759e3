"""The actuators' friction: what each actuator delivers beyond the rigid bodies' force.

The force of actuator i is ``f_i = f_rigid_i + viscous_i * v32_i + coulomb_i * sign(v32_i)``
(``sign(0) = 0``; ``f > 0`` pushes the piston out, ``v32 > 0`` extends the leg): the
friction between cylinder and piston opposes their relative sliding, so the actuator
overcomes it on top of the force the bodies' motion needs. Viscous and Coulomb friction
as in the identification literature (Khalil and Dombre, *Modeling, Identification and
Control of Robots*, 2002, section 12.2), linear in the two coefficients. The joint
reactions are the rigid bodies' (the friction acts between the cylinder and the piston
only); the forces, powers and sizing include it.
"""

from __future__ import annotations

import numpy as np

from ..model.constants import Model

__all__ = ["actuator_friction", "with_friction"]


def actuator_friction(model: Model, slider_velocity: np.ndarray) -> np.ndarray:
    """The friction force each actuator overcomes, N; shape of ``slider_velocity``
    ``(N, 3)`` (``v32`` of legs A, B, C, m/s)."""
    v32 = np.asarray(slider_velocity, dtype=float)
    return model.viscous_friction * v32 + model.coulomb_friction * np.sign(v32)


def with_friction(model: Model, force: np.ndarray, joint_velocity: np.ndarray) -> np.ndarray:
    """``force`` (N, 3), the rigid bodies', plus the actuators' friction at the slider
    velocities ``joint_velocity[:, :, 2]``; ``force`` itself when the model has none (the
    numbers unchanged, bit for bit)."""
    if not model.has_friction:
        return force
    return force + actuator_friction(model, joint_velocity[:, :, 2])
