"""The workspace: the region the platform centre G reaches under the joint limits and
away from singularities, on a grid, with its volume and a dexterity map.

A grid point is reachable when every leg reaches it (``0 <= lambda32 <= l2``), its joints
lie within the manipulator's limits (:class:`~upu3.model.limits.Limits`) and none of the
three condition numbers :func:`~upu3.kinematics.inverse_kinematics` watches (gimbal lock
of a base universal joint, the actuation matrix, the constraint couples;
:mod:`upu3.conditioning`) exceeds ``condition_limits.warning``: exactly the poses that
:func:`~upu3.inverse_dynamics` solves with the same ``condition_limits`` without a warning.

The grid spans the largest reach the geometry allows: G = A1_i - (A4_i - G) + L_i with
``|L_i| <= stroke max + l3``, so G lies in the intersection of three balls, whose
bounding boxes bound the grid; below the base only (``z > 0``, the assembly mode of the
central configuration; its mirror image above the base is cut off by the parallel
singularity of the base plane, where the legs are coplanar).

Dexterity: the kinematic Jacobian of a translational platform, ``d lambda / d G``, has the
legs' unit vectors for rows (``lambda_i = |G + A4_i - G - A1_i| - l3``): it is the
actuation matrix, and the dexterity is its condition number as the library defines it
everywhere (:func:`~upu3.conditioning.actuation_condition`, ``||E||_F ||E^-1||_F``): 3 at
an isotropic pose (orthogonal legs), infinite at a parallel singularity; the number
``--condition-limit`` bounds, ``upu3 check`` prints and a sweep's ``worst_condition`` holds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..conditioning import (
    DEFAULT_LIMITS,
    NO_LIMITS,
    ConditionLimits,
    actuation_condition,
    constraint_condition,
)
from ..errors import MotionError, show
from ..kinematics.inverse import constraint_couples, inverse_kinematics
from ..kinematics.limits import within_limits
from ..model.constants import Model, as_model
from ..model.manipulator import Manipulator  # at run time: typing.get_type_hints resolves it
from ..spatial import apply
from ..views import Rows, View, Viewed, data_frame, number

DEFAULT_RESOLUTION = 40  # cells along each axis
MAX_RESOLUTION = 400  # 6.4e7 cells: beyond this a grid is a typo, not a study
CHUNK = 16384  # grid points computed at once (bounded temporaries)


@dataclass(frozen=True, eq=False, repr=False)
class Workspace(Rows, Viewed):
    """The reachable cells of a grid over the largest reach (:func:`workspace`).

    Attributes
    ----------
    bounds : ndarray, shape (3, 2)
        ``[axis, (min, max)]`` of the grid, frame 0, m.
    resolution : int
        Cells along each axis (``resolution**3`` cells).
    axes : tuple of 3 ndarrays, each shape (resolution,)
        The cell centres along x0, y0, z0, m.
    reachable : ndarray of bool, shape (resolution, resolution, resolution)
        ``[ix, iy, iz]``: whether G reaches the cell's centre.
    condition : ndarray, shape (resolution, resolution, resolution)
        Condition number ``||E||_F ||E^-1||_F`` of the kinematic Jacobian
        ``d lambda / d G`` (:func:`~upu3.conditioning.actuation_condition`) at each
        reachable centre (>= 3; the dexterity map); NaN elsewhere.
    condition_limit : float
        The condition number beyond which a pose counts as singular.
    metric : str
        The quantity the map shows (:mod:`upu3.analysis.workspace_metric`): ``condition``
        (default), ``stiffness``, ``frequency`` or ``clearance``.
    values : ndarray, shape (resolution, resolution, resolution) or None
        That quantity at each reachable centre, NaN elsewhere; None: the condition.
    """

    bounds: np.ndarray
    resolution: int
    axes: tuple[np.ndarray, np.ndarray, np.ndarray]
    reachable: np.ndarray
    condition: np.ndarray
    condition_limit: float
    metric: str = "condition"
    values: np.ndarray | None = None

    @property
    def shown(self) -> np.ndarray:
        """The map's values: :attr:`values`, or the condition number."""
        return self.condition if self.values is None else self.values

    @property
    def spacing(self) -> np.ndarray:
        """Edge of a cell along each axis, m; shape (3,)."""
        return (self.bounds[:, 1] - self.bounds[:, 0]) / self.resolution

    @property
    def cell_volume(self) -> float:
        """m^3."""
        return float(np.prod(self.spacing))

    @property
    def reachable_count(self) -> int:
        return int(np.count_nonzero(self.reachable))

    @property
    def volume(self) -> float:
        """The reachable volume, m^3: the reachable cells' volume (converges as the
        resolution grows, error of the order of the boundary's area times a cell)."""
        return self.reachable_count * self.cell_volume

    def points(self) -> np.ndarray:
        """The reachable cell centres, (K, 3), m."""
        index = np.argwhere(self.reachable)
        return np.stack([self.axes[k][index[:, k]] for k in range(3)], -1)

    def view(self) -> View:
        """Resolution, volume, reachable cells and the dexterity's range."""
        numbers = self.summary()
        facts = [
            ("volume", f"{number(numbers['volume'])} m^3"),
            ("cells", f"{numbers['reachable_count']} of {numbers['cell_count']} reachable"),
            ("condition", f"{number(numbers['condition_min'])} .. "
             f"{number(numbers['condition_max'])} (limit {number(self.condition_limit)})"),
        ]  # fmt: skip
        return View(f"Workspace: resolution {self.resolution}", facts)

    def to_dict(self) -> dict[str, np.ndarray]:
        """The reachable cells, one entry a column of shape (K,): the centre ``x``, ``y``,
        ``z`` (m) and its ``condition`` number (1)."""
        points = self.points()
        return {
            "x": points[:, 0],
            "y": points[:, 1],
            "z": points[:, 2],
            "condition": self.condition[self.reachable],
        }

    def to_frame(self) -> Any:
        """A pandas DataFrame: one row a reachable cell, the columns of :meth:`to_dict`,
        their units in ``frame.attrs["units"]``. Needs pandas (imported here only)."""
        units = {"x": "m", "y": "m", "z": "m", "condition": "1"}
        return data_frame(self.to_dict(), units, "Workspace")

    def summary(self) -> dict[str, Any]:
        """The numbers of the workspace as plain Python (``upu3 workspace --format json``):
        ``volume`` m^3, ``bounds`` of the grid and ``reachable_bounds`` of the reachable
        centres (m, ``[[xmin, xmax], [ymin, ymax], [zmin, zmax]]``), ``resolution``,
        ``cell_count``, ``reachable_count``, ``cell_size`` (m), ``condition_limit`` and the
        dexterity's ``condition_min``, ``condition_median``, ``condition_max``."""
        points = self.points()
        values = self.condition[self.reachable]
        found = points.shape[0] > 0
        return {
            "volume": self.volume,
            "bounds": self.bounds.tolist(),
            "reachable_bounds": (
                np.stack([points.min(axis=0), points.max(axis=0)], -1).tolist() if found else None
            ),
            "resolution": self.resolution,
            "cell_count": self.resolution**3,
            "reachable_count": self.reachable_count,
            "cell_size": self.spacing.tolist(),
            "condition_limit": self.condition_limit,
            "condition_min": float(values.min()) if found else None,
            "condition_median": float(np.median(values)) if found else None,
            "condition_max": float(values.max()) if found else None,
            **self._metric_summary(),
        }

    def _metric_summary(self) -> dict[str, Any]:
        """``metric``, ``metric_min`` and where (``metric_min_at``, m) for a map of a
        quantity other than the condition number."""
        if self.values is None:
            return {}
        shown = np.where(self.reachable, self.values, np.nan)
        if not np.any(np.isfinite(shown)):
            return {"metric": self.metric, "metric_min": None, "metric_min_at": None}
        index = np.unravel_index(int(np.nanargmin(shown)), shown.shape)
        where = [float(self.axes[k][index[k]]) for k in range(3)]
        return {"metric": self.metric, "metric_min": float(shown[index]), "metric_min_at": where}


def reach_bounds(manipulator: Manipulator | Model) -> np.ndarray:
    """The box that holds every position of G the legs can reach, below the base, m;
    shape (3, 2).

    Leg i holds G within ``stroke max + l3`` of ``A1_i - (A4_i - G)``: the intersection
    of the three balls' bounding boxes, cut at the base plane (``0 <= z``).
    """
    model = as_model(manipulator)
    reach = model.joint_limits.stroke[1] + model.piston_length
    centres = model.base_joints - model.platform_joint_offsets  # (3, 3)
    low = np.max(centres - reach, axis=0)
    high = np.min(centres + reach, axis=0)
    low[2] = 0.0
    return np.stack([low, high], -1)


def check_resolution(resolution: Any) -> int:
    """``resolution`` as an int in ``[2, MAX_RESOLUTION]`` (cells along each axis)."""
    if (
        isinstance(resolution, bool)
        or not isinstance(resolution, int | np.integer)
        or not 2 <= resolution <= MAX_RESOLUTION
    ):
        raise MotionError(
            f"resolution = {show(resolution)}: must be an integer from 2 to {MAX_RESOLUTION} "
            "(cells along each axis)"
        )
    return int(resolution)


def reachable_poses(
    manipulator: Manipulator | Model,
    position: np.ndarray,
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
) -> tuple[np.ndarray, np.ndarray]:
    """Which positions of G (N, 3), m, are reachable, and the dexterity there.

    Returns
    -------
    reachable : ndarray of bool, shape (N,)
        Every leg reaches the pose, within the joint limits, and no condition number
        (gimbal, actuation, constraint) exceeds ``condition_limits.warning``.
    condition : ndarray, shape (N,)
        Condition number ``||E||_F ||E^-1||_F`` of ``d lambda / d G`` (rows: the legs'
        unit vectors; :func:`~upu3.conditioning.actuation_condition`); NaN where not
        reachable.
    """
    model = as_model(manipulator)
    condition_limit = checked_condition_limits(condition_limits).warning
    position = np.asarray(position, dtype=float).reshape(-1, 3)
    condition = np.full(position.shape[0], np.nan)
    # As inverse_kinematics: lambda32 = |A1A4| - l3 within the cylinder, first.
    legs = position[:, None, :] + model.platform_joint_offsets - model.base_joints
    sliders = np.linalg.norm(legs, axis=-1) - model.piston_length
    inside = np.all((sliders >= 0.0) & (sliders <= model.cylinder_length), axis=1)
    reachable = inside.copy()
    candidates = np.flatnonzero(inside)
    if candidates.size == 0:
        return reachable, condition
    configuration = inverse_kinematics(model, position[candidates], condition_limits=NO_LIMITS)
    leg_vector = configuration.leg_vector
    length = np.linalg.norm(leg_vector, axis=-1)
    in_cross = apply(model.base_joint_frames[None], leg_vector)
    with np.errstate(divide="ignore", invalid="ignore"):
        gimbal = length / np.hypot(in_cross[..., 0], in_cross[..., 1])
    units = leg_vector / length[..., None]
    actuation = actuation_condition(units)
    fine = (
        np.all(gimbal <= condition_limit, axis=1)
        & (actuation <= condition_limit)
        & (constraint_condition(constraint_couples(configuration)) <= condition_limit)
        & within_limits(model.joint_limits, configuration.joint_position)
    )
    reachable[candidates] = fine
    chosen = candidates[fine]
    if chosen.size:
        condition[chosen] = actuation[fine]
    return reachable, condition


def checked_condition_limits(condition_limits: ConditionLimits) -> ConditionLimits:
    """``condition_limits`` when it is a :class:`~upu3.conditioning.ConditionLimits`."""
    if not isinstance(condition_limits, ConditionLimits):
        raise MotionError(
            f"condition_limits = {show(condition_limits)}: expected a upu3.ConditionLimits "
            "(e.g. upu3.ConditionLimits(warning=1e3))"
        )
    return condition_limits


def workspace(
    manipulator: Manipulator | Model,
    resolution: int = DEFAULT_RESOLUTION,
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
    progress: Callable[[int], None] | None = None,
) -> Workspace:
    """The reachable region of G on a ``resolution``-cubed grid over the largest reach
    (:func:`reach_bounds`).

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism, its joint limits included.
    resolution : int
        Cells along each axis, 2 to :data:`MAX_RESOLUTION` (default 40); the cells'
        centres are tested.
    condition_limits : ConditionLimits
        Poses whose gimbal, actuation or constraint condition number exceeds
        ``condition_limits.warning`` (dimensionless, default 1e3) count as singular: the
        poses :func:`~upu3.inverse_dynamics` given the same ``condition_limits`` would
        warn about or refuse.
    progress : callable, optional
        Called with the number of grid points done after each piece of
        :data:`CHUNK` points (a progress bar's ``update``).

    Returns
    -------
    Workspace
    """
    model = as_model(manipulator)
    resolution = check_resolution(resolution)
    condition_limit = checked_condition_limits(condition_limits).warning
    bounds = reach_bounds(model)
    edges = [np.linspace(low, high, resolution + 1) for low, high in bounds]
    axes = tuple((edge[:-1] + edge[1:]) / 2.0 for edge in edges)
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    reachable = np.zeros(grid.shape[0], dtype=bool)
    condition = np.full(grid.shape[0], np.nan)
    for start in range(0, grid.shape[0], CHUNK):
        part = slice(start, start + CHUNK)
        reachable[part], condition[part] = reachable_poses(model, grid[part], condition_limits)
        if progress is not None:
            progress(min(CHUNK, grid.shape[0] - start))
    shape = (resolution,) * 3
    return Workspace(
        bounds=bounds,
        resolution=resolution,
        axes=axes,
        reachable=reachable.reshape(shape),
        condition=condition.reshape(shape),
        condition_limit=float(condition_limit),
    )
