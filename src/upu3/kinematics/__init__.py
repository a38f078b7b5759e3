"""Kinematics of the 3-UPU: inverse and forward kinematics (eqs. 1-4) with the Jacobians
between G and the sliders, joint velocities and accelerations from the connectivity
conditions (eqs. 5-11), virtual velocities (eq. 8) and the legs' constraint couples."""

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
    "VirtualVelocities",
    "constraint_couples",
    "forward_kinematics",
    "inverse_kinematics",
    "kinematic_jacobian",
    "permanent_free_axis",
    "solve_kinematics",
    "virtual_velocities",
]
