"""Kinematics of the 3-UPU: inverse and forward kinematics (eqs. 1-4) with the Jacobians
between G and the sliders, joint velocities and accelerations from the connectivity
conditions (eqs. 5-11), virtual velocities (eq. 8), the legs' constraint couples, and the
bodies' points for drawing."""

from .bodies import MechanismPoints, mechanism_points
from .constraints import permanent_free_axis
from .forward import ASSEMBLY_MODES, KinematicJacobian, forward_kinematics, kinematic_jacobian
from .inverse import Configuration, constraint_couples, inverse_kinematics
from .velocity import Kinematics, solve_kinematics
from .virtual import VirtualVelocities, virtual_velocities

__all__ = [
    "ASSEMBLY_MODES",
    "Configuration",
    "KinematicJacobian",
    "Kinematics",
    "MechanismPoints",
    "VirtualVelocities",
    "constraint_couples",
    "forward_kinematics",
    "inverse_kinematics",
    "kinematic_jacobian",
    "mechanism_points",
    "permanent_free_axis",
    "solve_kinematics",
    "virtual_velocities",
]
