"""What an actuator must deliver along a motion: peak force and power, and work."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics.result import InverseDynamicsResult

if TYPE_CHECKING:  # forward imports this module
    pass


@dataclass(frozen=True)
class ActuatorSummary:
    """Peak force (N), peak power (W) and work (J) of each actuator (arrays of shape (3,)),
    and the peak |M_yaw| needed to hold the platform (N m)."""

    peak_force: np.ndarray
    peak_power: np.ndarray
    work: np.ndarray
    peak_yaw_moment: float


def summarize(result: InverseDynamicsResult) -> ActuatorSummary:
    """Largest |f| and |P| over the samples, and the work ``int P dt`` (Simpson's rule).

    The work needs the samples' times (a result from a motion).
    """
    if result.time is None or len(result) < 2:
        raise ValueError("summarize needs a result sampled at two or more times")
    from scipy.integrate import simpson  # SciPy's integrators only when summarizing

    return ActuatorSummary(
        peak_force=np.max(np.abs(result.force), axis=0),
        peak_power=np.max(np.abs(result.power), axis=0),
        work=simpson(result.power, x=result.time, axis=0),
        peak_yaw_moment=float(np.max(np.abs(result.yaw_moment))),
    )
