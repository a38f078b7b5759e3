"""Kinematics of the 3-UPU: inverse kinematics (eqs. 1-4), joint velocities and
accelerations from the connectivity conditions (eqs. 5-11), virtual velocities (eq. 8)
the legs' constraint couples, and the bodies' points for drawing."""

from .bodies import MechanismPoints, mechanism_points
from .constraints import permanent_free_axis
from .inverse import Configuration, constraint_couples, inverse_kinematics
from .velocity import Kinematics, solve_kinematics
from .virtual import VirtualVelocities, virtual_velocities

__all__ = [
    "Configuration",
    "Kinematics",
    "MechanismPoints",
    "VirtualVelocities",
    "constraint_couples",
    "inverse_kinematics",
    "mechanism_points",
    "permanent_free_axis",
    "solve_kinematics",
    "virtual_velocities",
]
