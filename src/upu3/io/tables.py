"""Tables of results: named columns with units, as CSV and JSON text.

No plotting here: the core and the tables never import matplotlib.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..dynamics.result import InverseDynamicsResult
from ..model.paper import LEG_NAMES

if TYPE_CHECKING:  # forward imports this module
    from ..simulation.result import SimulationResult

# Joint columns of each leg: (name, index into the joint arrays, unit).
_JOINT_COLUMNS = (
    ("phi10", "joint_position", 0, "rad"),
    ("phi21", "joint_position", 1, "rad"),
    ("lambda32", "joint_position", 2, "m"),
    ("omega10", "joint_velocity", 0, "rad/s"),
    ("omega21", "joint_velocity", 1, "rad/s"),
    ("v32", "joint_velocity", 2, "m/s"),
    ("eps10", "joint_acceleration", 0, "rad/s^2"),
    ("eps21", "joint_acceleration", 1, "rad/s^2"),
    ("gamma32", "joint_acceleration", 2, "m/s^2"),
)

# Joint reactions of each leg: (column prefix, field of JointReactions, unit).
_REACTION_COLUMNS = (
    ("F1", "base_force", "N"),
    ("M1", "base_moment", "N m"),
    ("F32", "slider_force", "N"),
    ("M32", "slider_moment", "N m"),
    ("F4", "platform_force", "N"),
    ("M4", "platform_moment", "N m"),
)

COLUMN_DOC = """\
t            time, s
x, y, z      position of the platform centre G in frame 0 (z0 points down), m
vx, vy, vz   velocity of G, m/s
ax, ay, az   acceleration of G, m/s^2
per leg L in A, B, C:
  phi10_L    rotation of the cross about z1 (first axis of the base joint), rad
  phi21_L    rotation of the cylinder about z2 (second axis), rad
  lambda32_L slider position A2A3 along the cylinder, m
  omega10_L, omega21_L, v32_L      their rates, rad/s, rad/s, m/s
  eps10_L, eps21_L, gamma32_L      their accelerations, rad/s^2, rad/s^2, m/s^2
f_A, f_B, f_C  actuator force on the piston along the leg, N (> 0 pushes out)
P_A, P_B, P_C  actuator power f v32, W
M_yaw, M_hold_*, and the joint reactions below are absent from a result computed with
reactions=False (upu3.solve_motion(..., reactions=False)):
M_yaw        moment about +z0 that something beyond the actuators and the legs' joints
             must apply to the platform to keep its orientation, N m (0 when the
             joints hold it, e.g. tangent base axes)
M_hold_x, M_hold_y, M_hold_z   the whole such moment about G, N m
joint reactions of leg L, frame 0 components x, y, z:
  F1*_L, M1*_L   force and moment of the base on the leg at A1, N, N m
  F32*_L, M32*_L force of the cylinder on the piston and its moment about A3, N, N m
                 (the component of F32 along the leg is f_L)
  F4*_L, M4*_L   force and moment of the platform on the leg at A4, N, N m
  C_L            the leg's constraint couple, M4 = C_L (z1 x z2), N m (least-norm
                 share where the couples are statically indeterminate: vertical axes)
mu_1..mu_9   Lagrange multipliers of eq. (19), N (method lagrange only): the force
             of the platform on leg A, B, C at A4, frame 0 components x, y, z
"""


def csv_writer(stream: io.TextIOBase) -> Any:
    """A :func:`csv.writer` for every CSV upu3 writes: comma separated, ``\\n`` line ends,
    fields quoted only when they hold a comma, a quote or a line break."""
    return csv.writer(stream, lineterminator="\n")


@dataclass(frozen=True)
class Table:
    """Named columns of equal length, each with a unit.

    Attributes
    ----------
    columns : dict of str to ndarray, shape (N,)
    units : dict of str to str
    """

    columns: dict[str, np.ndarray]
    units: dict[str, str]

    def __len__(self) -> int:
        return len(next(iter(self.columns.values())))

    def to_csv(self) -> str:
        """CSV text with a header row; floats at full precision (``repr``)."""
        out = io.StringIO()
        writer = csv_writer(out)
        writer.writerow(self.columns)
        data = np.column_stack([np.asarray(v, dtype=float) for v in self.columns.values()])
        writer.writerows([repr(float(v)) for v in row] for row in data)
        return out.getvalue()

    def to_json(self, meta: dict[str, Any] | None = None) -> str:
        """JSON text: ``{"meta": ..., "units": {...}, "columns": {name: [values]}}``."""
        document = {
            "meta": meta or {},
            "units": self.units,
            "columns": {k: [float(v) for v in col] for k, col in self.columns.items()},
        }
        return json.dumps(document, indent=1, allow_nan=False) + "\n"


class _Columns:
    """The columns of a :class:`Table` being gathered, in order, each with its unit."""

    def __init__(self) -> None:
        self.columns: dict[str, np.ndarray] = {}
        self.units: dict[str, str] = {}

    def add(self, name: str, values: np.ndarray, unit: str) -> None:
        self.columns[name] = np.asarray(values, dtype=float)
        self.units[name] = unit

    def add_xyz(self, template: str, vectors: np.ndarray, unit: str) -> None:
        """``template.format(axis)`` for x, y, z: the columns of ``vectors`` (N, 3)."""
        for k, axis in enumerate("xyz"):
            self.add(template.format(axis), vectors[:, k], unit)

    def add_legs(self, template: str, values: np.ndarray, unit: str) -> None:
        """``template.format(leg)`` for A, B, C: the columns of ``values`` (N, 3)."""
        for leg, name in enumerate(LEG_NAMES):
            self.add(template.format(name), values[:, leg], unit)

    def table(self) -> Table:
        return Table(self.columns, self.units)


def result_table(result: InverseDynamicsResult) -> Table:
    """Every computed quantity of an inverse-dynamics result as a :class:`Table`.

    A result computed with ``reactions=False`` has no holding-moment or joint-reaction
    columns (``M_yaw``, ``M_hold_*``, ``F1*_L`` ... ``C_L``); see :data:`COLUMN_DOC`.
    """
    n = len(result)
    out = _Columns()
    out.add("t", result.time if result.time is not None else np.full(n, np.nan), "s")
    out.add_xyz("{}", result.position, "m")
    out.add_xyz("v{}", result.velocity, "m/s")
    out.add_xyz("a{}", result.acceleration, "m/s^2")
    for leg, name in enumerate(LEG_NAMES):
        for symbol, field, joint, unit in _JOINT_COLUMNS:
            out.add(f"{symbol}_{name}", getattr(result, field)[:, leg, joint], unit)
    out.add_legs("f_{}", result.force, "N")
    out.add_legs("P_{}", result.power, "W")
    reactions = result.reactions
    if reactions is not None:
        out.add("M_yaw", reactions.holding_moment[:, 2], "N m")
        out.add_xyz("M_hold_{}", reactions.holding_moment, "N m")
        for leg, name in enumerate(LEG_NAMES):
            for prefix, field, unit in _REACTION_COLUMNS:
                out.add_xyz(f"{prefix}{{}}_{name}", getattr(reactions, field)[:, leg], unit)
            out.add(f"C_{name}", reactions.couple[:, leg], "N m")
    if result.multipliers is not None:
        for s in range(result.multipliers.shape[1]):
            out.add(f"mu_{s + 1}", result.multipliers[:, s], "N")
    return out.table()


def simulation_table(result: SimulationResult) -> Table:
    """A :class:`~upu3.simulation.result.SimulationResult` as a table: ``t,x,y,z``, the
    slider positions and velocities, the rotation and its rate, the velocity of G, the
    forces."""
    out = _Columns()
    out.add("t", result.time, "s")
    out.add_xyz("{}", result.position, "m")
    out.add_legs("lambda32_{}", result.slider_position, "m")
    out.add_legs("v32_{}", result.slider_velocity, "m/s")
    out.add("yaw", result.yaw, "rad")
    out.add("yaw_rate", result.yaw_rate, "rad/s")
    out.add_xyz("v{}", result.velocity, "m/s")
    out.add_legs("f_{}", result.force, "N")
    return out.table()
