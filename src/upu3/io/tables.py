"""Tables of results: named columns with units, as CSV and JSON text.

No plotting here: the core and the tables never import matplotlib.
"""

from __future__ import annotations

import csv
import difflib
import io
import json
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..dynamics.result import InverseDynamicsResult
from ..errors import Upu3Error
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
present when the manipulator file gives their section:
k_min        smallest eigenvalue of the platform's stiffness K, N/m ([stiffness])
deflection_x, deflection_y, deflection_z   of G under the forces, m ([stiffness])
f1_hz        lowest natural frequency, Hz ([stiffness])
clearance_AB, clearance_BC, clearance_CA   between two legs' capsules, m ([collision])
buckling_A, buckling_B, buckling_C   Euler's load over the compressive force, inf in
             tension ([structure])
"""

# The structural columns: (name, unit, the manipulator file's section that gives them).
STRUCTURE_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("k_min", "N/m", "stiffness"),
    ("deflection_x", "m", "stiffness"),
    ("deflection_y", "m", "stiffness"),
    ("deflection_z", "m", "stiffness"),
    ("f1_hz", "Hz", "stiffness"),
    *((f"clearance_{pair}", "m", "collision") for pair in ("AB", "BC", "CA")),
    *((f"buckling_{leg}", "1", "structure") for leg in LEG_NAMES),
)


def csv_writer(stream: io.TextIOBase) -> Any:
    """A :func:`csv.writer` for every CSV upu3 writes: comma separated, ``\\n`` line ends,
    fields quoted only when they hold a comma, a quote or a line break."""
    return csv.writer(stream, lineterminator="\n")


def csv_rows(columns: Sequence[np.ndarray]) -> str:
    """CSV lines of equal-length columns (each shape (N,)), floats at full precision.

    Each field is ``repr(float(value))`` (the shortest text that reads back to the same
    float), as :func:`csv_writer` would write it: such a field never needs quotes. The
    fastest way in Python: ``float.__repr__`` mapped over each column's ``tolist()``,
    then one join per row (about 1 us a value).
    """
    texts = [map(float.__repr__, np.asarray(column, dtype=float).tolist()) for column in columns]
    return "".join(line + "\n" for line in map(",".join, zip(*texts, strict=True)))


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
        csv_writer(out).writerow(self.columns)
        out.write(csv_rows(list(self.columns.values())))
        return out.getvalue()

    def to_json(self, meta: dict[str, Any] | None = None) -> str:
        """JSON text: ``{"meta": ..., "units": {...}, "columns": {name: [values]}}``; a
        value that is not finite (the buckling margin of a leg in tension) is ``null``."""
        document = {
            "meta": meta or {},
            "units": self.units,
            "columns": {
                k: [float(v) if np.isfinite(v) else None for v in col]
                for k, col in self.columns.items()
            },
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


class ColumnError(Upu3Error):
    """A column asked for by name is not among a result's columns."""


@dataclass(frozen=True)
class ResultColumn:
    """One column of :func:`result_table`: its name, unit, what it needs computed
    (``"reactions"``, ``"multipliers"`` or nothing) and how it is read from a result."""

    name: str
    unit: str
    needs: str | None
    values: Callable[[InverseDynamicsResult], np.ndarray]


def _result_columns() -> tuple[ResultColumn, ...]:
    """Every column of an inverse-dynamics result, in the order of the CSV header."""
    columns: list[ResultColumn] = []

    def add(name: str, unit: str, values: Callable, needs: str | None = None) -> None:
        columns.append(ResultColumn(name, unit, needs, values))

    def time(result: InverseDynamicsResult) -> np.ndarray:
        return result.time if result.time is not None else np.full(len(result), np.nan)

    add("t", "s", time)
    for template, field, unit in (("{}", "position", "m"), ("v{}", "velocity", "m/s")) + (
        ("a{}", "acceleration", "m/s^2"),
    ):
        for k, axis in enumerate("xyz"):
            add(template.format(axis), unit, lambda r, f=field, k=k: getattr(r, f)[:, k])
    for leg, name in enumerate(LEG_NAMES):
        for symbol, field, joint, unit in _JOINT_COLUMNS:
            add(f"{symbol}_{name}", unit, lambda r, f=field, i=leg, j=joint: getattr(r, f)[:, i, j])
    for leg, name in enumerate(LEG_NAMES):
        add(f"f_{name}", "N", lambda r, i=leg: r.force[:, i])
    for leg, name in enumerate(LEG_NAMES):
        add(f"P_{name}", "W", lambda r, i=leg: r.power[:, i])
    add("M_yaw", "N m", lambda r: r.reactions.holding_moment[:, 2], "reactions")
    for k, axis in enumerate("xyz"):
        add(f"M_hold_{axis}", "N m", lambda r, k=k: r.reactions.holding_moment[:, k], "reactions")
    for leg, name in enumerate(LEG_NAMES):
        for prefix, field, unit in _REACTION_COLUMNS:
            for k, axis in enumerate("xyz"):
                add(
                    f"{prefix}{axis}_{name}",
                    unit,
                    lambda r, f=field, i=leg, k=k: getattr(r.reactions, f)[:, i, k],
                    "reactions",
                )
        add(f"C_{name}", "N m", lambda r, i=leg: r.reactions.couple[:, i], "reactions")
    for s in range(MULTIPLIERS):
        add(f"mu_{s + 1}", "N", lambda r, s=s: r.multipliers[:, s], "multipliers")
    for name, unit, section in STRUCTURE_COLUMNS:  # read off a piece WithStructure
        add(name, unit, lambda r, name=name: r.structural[name], section)
    return tuple(columns)


MULTIPLIERS = 9  # Lagrange multipliers of eq. (19): the platform's force on each leg's A4
RESULT_COLUMNS = _result_columns()
_STRUCTURE_SECTIONS = {section for _, _, section in STRUCTURE_COLUMNS}
_BY_NAME = {column.name: column for column in RESULT_COLUMNS}


def result_columns(
    names: Sequence[str] | None = None,
    multipliers: bool = False,
    reactions: bool = True,
    option: str = "columns",
    sections: Collection[str] = (),
) -> list[ResultColumn]:
    """The columns of :func:`result_table`, in the order of ``names`` (default all).

    Parameters
    ----------
    names : sequence of str, optional
        Column names as in the CSV header, each once; default every column of a result
        with these outputs, in the header's order.
    multipliers : bool
        Whether the results have Lagrange multipliers (``mu_*``; method ``"lagrange"``).
    reactions : bool
        Whether they have the joint reactions (only for the default, all columns).
    option : str
        How messages name ``names`` (``"--columns"`` on the command line).
    sections : collection of str
        The structural sections the manipulator gives (``"stiffness"``, ``"collision"``,
        ``"structure"``): their columns (:data:`STRUCTURE_COLUMNS`) are among the results'.

    Raises
    ------
    ColumnError
        A name is unknown (the message gives the nearest known ones), given twice, or a
        multiplier without ``multipliers``.
    """
    if names is None:
        return [
            c
            for c in RESULT_COLUMNS
            if c.needs is None
            or (c.needs == "reactions" and reactions)
            or (c.needs == "multipliers" and multipliers)
            or c.needs in sections
        ]
    if not names:
        raise ColumnError(f"{option}: no column named (give NAME,... as in the CSV header)")
    chosen = []
    for name in names:
        column = _BY_NAME.get(name)
        if column is None:
            nearest = [known for known in _BY_NAME if known.lower() == name.lower()]
            nearest = nearest or difflib.get_close_matches(name, list(_BY_NAME), n=4, cutoff=0.5)
            raise ColumnError(
                f"{option} {name!r}: no such column; "
                + (f"nearest: {', '.join(nearest)}" if nearest else f"known: {', '.join(_BY_NAME)}")
            )
        if column.needs == "multipliers" and not multipliers:
            raise ColumnError(
                f"{option} {name!r}: the Lagrange multipliers come with method 'lagrange' only"
            )
        if column.needs in _STRUCTURE_SECTIONS and column.needs not in sections:
            raise ColumnError(
                f"{option} {name!r}: needs the [{column.needs}] section of the manipulator file"
            )
        if column in chosen:
            raise ColumnError(f"{option} {name!r}: given twice")
        chosen.append(column)
    return chosen


def needs_reactions(columns: Sequence[ResultColumn]) -> bool:
    """Whether any of ``columns`` needs the joint reactions computed."""
    return any(column.needs == "reactions" for column in columns)


def result_table(
    result: InverseDynamicsResult, columns: Sequence[ResultColumn] | None = None
) -> Table:
    """Computed quantities of an inverse-dynamics result as a :class:`Table`: ``columns``
    (from :func:`result_columns`), by default every one the result has.

    A result computed with ``reactions=False`` has no holding-moment or joint-reaction
    columns (``M_yaw``, ``M_hold_*``, ``F1*_L`` ... ``C_L``); see :data:`COLUMN_DOC`.
    """
    if columns is None:
        columns = result_columns(
            multipliers=result.multipliers is not None, reactions=result.reactions is not None
        )
    out = _Columns()
    for column in columns:
        out.add(column.name, column.values(result), column.unit)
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
