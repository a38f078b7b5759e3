"""The workspace coloured by a structural quantity: ``upu3 workspace --metric``.

Over the reachable cells of a :class:`~upu3.analysis.workspace.Workspace`: ``condition``
(the dexterity map, the default), ``stiffness`` (the smallest eigenvalue of K at rest,
N/m; needs ``[stiffness]``), ``frequency`` (the lowest natural frequency at rest, Hz;
``[stiffness]``) or ``clearance`` (the smallest clearance of two legs, m;
``[collision]``). When ``[collision]`` is given, a cell whose clearance is below
``collision.margin`` is outside the workspace, whatever the metric.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np

from ..errors import ConfigError, NearSingularWarning
from ..model.manipulator import Manipulator
from .clearance import leg_clearance
from .structure import stiffness
from .workspace import CHUNK, Workspace

__all__ = ["METRICS", "METRIC_LABELS", "with_metric"]

METRICS = ("condition", "stiffness", "frequency", "clearance")
# How a figure's colour bar names each metric.
METRIC_LABELS = {
    "condition": "condition number of d lambda / d G",
    "stiffness": "smallest eigenvalue of the stiffness K [N/m]",
    "frequency": "lowest natural frequency [Hz]",
    "clearance": "smallest clearance between two legs [m]",
}


def with_metric(manipulator: Manipulator, space: Workspace, metric: str) -> Workspace:
    """``space`` with its colliding cells left out (``[collision]`` given) and, for a
    metric other than ``condition``, its ``metric`` and ``values`` at each reachable cell
    (NaN elsewhere).

    Raises
    ------
    ConfigError
        ``metric`` is not one of :data:`METRICS`, or its section is not given.
    """
    if metric not in METRICS:
        raise ConfigError(f"metric = {metric!r}: expected one of {', '.join(METRICS)}")
    structure = manipulator.structure
    needs = {"stiffness": "stiffness", "frequency": "stiffness", "clearance": "collision"}
    if metric in needs and (structure is None or not structure.section_given(needs[metric])):
        raise ConfigError(
            f"metric {metric}: needs the [{needs[metric]}] section of the manipulator file"
        )
    reachable = space.reachable.copy()
    index = np.argwhere(reachable)
    points = np.stack([space.axes[k][index[:, k]] for k in range(3)], -1)
    values = np.full(len(points), np.nan)
    if structure is not None and structure.collision_given:
        clearance = np.concatenate(
            [leg_clearance(manipulator, points[s : s + CHUNK]).min(-1)
             for s in range(0, len(points), CHUNK)] or [np.empty(0)]
        )  # fmt: skip
        keep = clearance >= structure.collision_margin
        reachable[tuple(index[~keep].T)] = False
        index, points, clearance = index[keep], points[keep], clearance[keep]
        values = clearance
    if metric in ("stiffness", "frequency"):
        values = np.empty(len(points))
        with warnings.catch_warnings():  # the workspace's own limit chose these cells
            warnings.simplefilter("ignore", NearSingularWarning)
            for s in range(0, len(points), CHUNK):
                result = stiffness(manipulator, points[s : s + CHUNK])
                chosen = result.k_min if metric == "stiffness" else result.lowest_frequency
                values[s : s + CHUNK] = chosen
    grid = np.full(space.reachable.shape, np.nan)
    if metric == "condition":
        grid = np.where(reachable, space.condition, np.nan)
    else:
        grid[tuple(index.T)] = values
    return dataclasses.replace(
        space, reachable=reachable, condition=np.where(reachable, space.condition, np.nan),
        metric=metric, values=grid,
    )  # fmt: skip
