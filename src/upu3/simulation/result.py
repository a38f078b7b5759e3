"""The result of a simulation: the motion at the output times."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .forces import simulation_times as simulation_times  # re-exported: the command's

if TYPE_CHECKING:
    pass


@dataclass(frozen=True)
class SimulationResult:
    """A simulated motion at N output times.

    Attributes
    ----------
    time : ndarray, shape (N,)
        s.
    position, velocity : ndarray, shape (N, 3)
        Of G in frame 0; m, m/s.
    rotation, rotation_rate : ndarray, shape (N,)
        Rotation of the platform about :attr:`free_axis` from its central
        orientation, and its rate (zero when the joints hold the orientation);
        rad, rad/s.
    slider_position, slider_velocity : ndarray, shape (N, 3)
        ``lambda32`` and ``v32`` of legs A, B, C; m, m/s.
    force : ndarray, shape (N, 3)
        The applied actuator forces, N.
    free_axis : ndarray, shape (3,) or None
        Unit axis through G (frame 0, towards +z0) of the platform's free
        rotation, a degree of freedom of the simulation; +z0 for vertical base
        axes, the common axis for parallel tilted ones; None when the joints
        hold the orientation.
    applied_moment : ndarray, shape (N,)
        The moment applied to the platform about :attr:`free_axis`, N m.
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    rotation: np.ndarray
    rotation_rate: np.ndarray
    slider_position: np.ndarray
    slider_velocity: np.ndarray
    force: np.ndarray
    free_axis: np.ndarray | None
    applied_moment: np.ndarray

    @property
    def yaw(self) -> np.ndarray:
        """:attr:`rotation`: about +z0 for vertical base axes, about :attr:`free_axis` in
        general; rad, shape (N,)."""
        return self.rotation

    @property
    def yaw_rate(self) -> np.ndarray:
        """:attr:`rotation_rate`, rad/s; shape (N,)."""
        return self.rotation_rate

    @property
    def yaw_free(self) -> bool:
        """Whether the platform's rotation (about :attr:`free_axis`) was a degree of freedom."""
        return self.free_axis is not None
