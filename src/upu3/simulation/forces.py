"""The actuator forces a simulation is driven by: a table of forces against time."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # forward imports this module
    pass


@dataclass(frozen=True)
class ForceTable:
    """Actuator forces against time, as read by :func:`read_force_table`.

    Attributes
    ----------
    time : ndarray, shape (N,)
        Strictly increasing, s.
    force : ndarray, shape (N, 3)
        ``f_A, f_B, f_C``, N.
    position, velocity : ndarray, shape (N, 3), or None
        Position (m) and velocity (m/s) of G at each time, when the table carries
        them (columns ``x, y, z, vx, vy, vz``, as ``upu3 solve`` writes); else None.
    """

    time: np.ndarray
    force: np.ndarray
    position: np.ndarray | None = None
    velocity: np.ndarray | None = None

    @property
    def initial_state(self) -> dict[str, np.ndarray] | None:
        """``position`` and ``velocity`` of the first row (for
        :func:`~upu3.simulation.forward.simulate`), or None when the table has no state."""
        if self.position is None or self.velocity is None:
            return None
        return {"position": self.position[0], "velocity": self.velocity[0]}
