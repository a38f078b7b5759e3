"""The result of a simulation: the motion at the output times."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.paper import LEG_NAMES
from ..views import (
    Rows,
    View,
    Viewed,
    data_frame,
    leg_table,
    peak,
    samples_selected,
    select_fields,
    span,
)

# The columns of a simulation (upu3 simulate's CSV): (name, attribute, index or None, unit);
# an index k takes column k of an (N, 3) attribute.
SIMULATION_COLUMNS = (
    ("t", "time", None, "s"),
    *((axis, "position", k, "m") for k, axis in enumerate("xyz")),
    *((f"lambda32_{leg}", "slider_position", k, "m") for k, leg in enumerate(LEG_NAMES)),
    *((f"v32_{leg}", "slider_velocity", k, "m/s") for k, leg in enumerate(LEG_NAMES)),
    ("yaw", "rotation", None, "rad"),
    ("yaw_rate", "rotation_rate", None, "rad/s"),
    *((f"v{axis}", "velocity", k, "m/s") for k, axis in enumerate("xyz")),
    *((f"f_{leg}", "force", k, "N") for k, leg in enumerate(LEG_NAMES)),
)


@dataclass(frozen=True, repr=False)
class SimulationResult(Rows, Viewed):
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

    Notes
    -----
    ``result[10:20]`` and ``result[mask]`` are the simulation at those times;
    :meth:`to_dict` and :meth:`to_frame` give the columns ``upu3 simulate`` writes.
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

    def __len__(self) -> int:
        return self.time.shape[0]

    def view(self) -> View:
        """N, time span, the free rotation, peak |f| and the stroke used per leg."""
        quantities = [("peak |f| N", peak(self.force))]
        if len(self):
            quantities += [
                ("min lambda32 m", self.slider_position.min(axis=0)),
                ("max lambda32 m", self.slider_position.max(axis=0)),
            ]
        header, rows = leg_table(quantities, LEG_NAMES)
        free = "none (the joints hold the orientation)"
        if self.free_axis is not None:
            free = f"about {np.round(self.free_axis, 6).tolist()}"
        facts = [("time", span(self.time)), ("free rotation", free)]
        return View(f"SimulationResult: {len(self)} samples", facts, header, rows)

    def to_dict(self) -> dict[str, np.ndarray]:
        """The columns ``upu3 simulate`` writes, by name, each an array of shape (N,), SI
        units (:meth:`units`)."""
        columns = {}
        for name, attribute, index, _ in SIMULATION_COLUMNS:
            values = np.asarray(getattr(self, attribute), dtype=float)
            columns[name] = values if index is None else values[:, index]
        return columns

    def units(self) -> dict[str, str]:
        """The unit of each column of :meth:`to_dict`."""
        return {name: unit for name, _, _, unit in SIMULATION_COLUMNS}

    def to_frame(self) -> Any:
        """A pandas DataFrame: one row a time, the columns of :meth:`to_dict`, their units
        in ``frame.attrs["units"]``. Needs pandas (imported here only)."""
        return data_frame(self.to_dict(), self.units(), "SimulationResult")

    def __getitem__(self, key: Any) -> SimulationResult:
        """The simulation at the times ``key`` selects: a slice, a boolean mask of shape
        (N,), integer indices or one integer."""
        n = len(self)
        return SimulationResult(**select_fields(self, samples_selected(key, n), n))
