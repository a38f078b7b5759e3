"""Tables of results: named columns with units, CSV and JSON text, summaries, safe writing.

No plotting here: the core and the tables never import matplotlib.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from typing import IO, TYPE_CHECKING, Any

import numpy as np
from scipy.integrate import simpson

from .dynamics import InverseDynamicsResult
from .errors import MotionError
from .model import LEG_NAMES, show
from .output import open_output
from .userfiles import open_text

if TYPE_CHECKING:  # forward imports this module
    from .forward import SimulationResult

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


def result_table(result: InverseDynamicsResult) -> Table:
    """Every computed quantity of an inverse-dynamics result as a :class:`Table`.

    A result computed with ``reactions=False`` has no holding-moment or joint-reaction
    columns (``M_yaw``, ``M_hold_*``, ``F1*_L`` ... ``C_L``); see :data:`COLUMN_DOC`.
    """
    n = len(result)
    columns: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}

    def add(name: str, values: np.ndarray, unit: str) -> None:
        columns[name] = np.asarray(values, dtype=float)
        units[name] = unit

    time = result.time if result.time is not None else np.full(n, np.nan)
    add("t", time, "s")
    for k, axis in enumerate("xyz"):
        add(axis, result.position[:, k], "m")
    for k, axis in enumerate("xyz"):
        add(f"v{axis}", result.velocity[:, k], "m/s")
    for k, axis in enumerate("xyz"):
        add(f"a{axis}", result.acceleration[:, k], "m/s^2")
    for leg, name in enumerate(LEG_NAMES):
        for symbol, field, joint, unit in _JOINT_COLUMNS:
            add(f"{symbol}_{name}", getattr(result, field)[:, leg, joint], unit)
    for leg, name in enumerate(LEG_NAMES):
        add(f"f_{name}", result.force[:, leg], "N")
    for leg, name in enumerate(LEG_NAMES):
        add(f"P_{name}", result.power[:, leg], "W")
    reactions = result.reactions
    if reactions is not None:
        add("M_yaw", reactions.holding_moment[:, 2], "N m")
        for k, axis in enumerate("xyz"):
            add(f"M_hold_{axis}", reactions.holding_moment[:, k], "N m")
        for leg, name in enumerate(LEG_NAMES):
            for prefix, field, unit in _REACTION_COLUMNS:
                for k, axis in enumerate("xyz"):
                    add(f"{prefix}{axis}_{name}", getattr(reactions, field)[:, leg, k], unit)
            add(f"C_{name}", reactions.couple[:, leg], "N m")
    if result.multipliers is not None:
        for s in range(result.multipliers.shape[1]):
            add(f"mu_{s + 1}", result.multipliers[:, s], "N")
    return Table(columns, units)


def simulation_table(result: SimulationResult) -> Table:
    """A :class:`~upu3.forward.SimulationResult` as a table: ``t,x,y,z``, the slider
    positions and velocities, the yaw and its rate, the velocity of G, the forces."""
    columns: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}

    def add(name: str, values: np.ndarray, unit: str) -> None:
        columns[name] = np.asarray(values, dtype=float)
        units[name] = unit

    add("t", result.time, "s")
    for k, axis in enumerate("xyz"):
        add(axis, result.position[:, k], "m")
    for leg, name in enumerate(LEG_NAMES):
        add(f"lambda32_{name}", result.slider_position[:, leg], "m")
    for leg, name in enumerate(LEG_NAMES):
        add(f"v32_{name}", result.slider_velocity[:, leg], "m/s")
    add("yaw", result.yaw, "rad")
    add("yaw_rate", result.yaw_rate, "rad/s")
    for k, axis in enumerate("xyz"):
        add(f"v{axis}", result.velocity[:, k], "m/s")
    for leg, name in enumerate(LEG_NAMES):
        add(f"f_{name}", result.force[:, leg], "N")
    return Table(columns, units)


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
    return ActuatorSummary(
        peak_force=np.max(np.abs(result.force), axis=0),
        peak_power=np.max(np.abs(result.power), axis=0),
        work=simpson(result.power, x=result.time, axis=0),
        peak_yaw_moment=float(np.max(np.abs(result.yaw_moment))),
    )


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
        :func:`~upu3.forward.simulate`), or None when the table has no state."""
        if self.position is None or self.velocity is None:
            return None
        return {"position": self.position[0], "velocity": self.velocity[0]}


FORCE_COLUMNS = ("t", "f_A", "f_B", "f_C")
STATE_COLUMNS = ("x", "y", "z", "vx", "vy", "vz")


def parse_force_table(text: str, source: str = "forces") -> ForceTable:
    """Parse CSV text with a header holding at least ``t,f_A,f_B,f_C`` (other columns are
    ignored; ``x,y,z,vx,vy,vz``, when all present, are kept as the state); every value
    finite, at least two rows, times strictly increasing. Cells may be quoted (CSV).

    Raises :class:`~upu3.errors.MotionError` naming the line, the column and the value.
    """
    return _parse_rows(io.StringIO(text, newline=""), source)


def _parse_rows(stream: IO[str], source: str) -> ForceTable:
    """Read a force table from a text stream row by row, keeping only the needed columns."""
    reader = csv.reader(stream)
    rows = _rows(reader, source)
    header_line, header = next(rows, (0, None))
    if header is None:
        raise MotionError(f"{source}: empty, expected a header {','.join(FORCE_COLUMNS)}")
    header = [name.strip() for name in header]
    missing = [name for name in FORCE_COLUMNS if name not in header]
    if missing:
        raise MotionError(
            f"{source}: line {header_line}: missing column(s) {', '.join(missing)} "
            f"(header {show(','.join(header))})"
        )
    names = list(FORCE_COLUMNS)
    if all(name in header for name in STATE_COLUMNS):
        names += STATE_COLUMNS
    duplicated = sorted({name for name in header if header.count(name) > 1} & set(names))
    if duplicated:
        raise MotionError(f"{source}: line {header_line}: column {duplicated[0]} appears twice")
    index = [header.index(name) for name in names]
    data = []
    lines = []
    for number, cells in rows:
        if len(cells) != len(header):
            raise MotionError(
                f"{source}: line {number}: {len(cells)} values for {len(header)} columns"
            )
        row = []
        for name, k in zip(names, index, strict=True):
            cell = cells[k].strip()
            try:
                value = float(cell)
            except ValueError:
                raise MotionError(
                    f"{source}: line {number}, column {name}: {show(cell)} is not a number"
                ) from None
            if not math.isfinite(value):
                raise MotionError(
                    f"{source}: line {number}, column {name}: {show(cell)} is not finite"
                )
            row.append(value)
        data.append(row)
        lines.append(number)
    if len(data) < 2:
        raise MotionError(f"{source}: {len(data)} data row(s), expected at least 2")
    table = np.array(data)
    steps = np.diff(table[:, 0])
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0])
        raise MotionError(
            f"{source}: line {lines[k + 1]}, column t: {show(table[k + 1, 0])} s does not "
            f"increase on {show(table[k, 0])} s"
        )
    state = table.shape[1] > len(FORCE_COLUMNS)
    return ForceTable(
        time=table[:, 0],
        force=table[:, 1:4],
        position=table[:, 4:7] if state else None,
        velocity=table[:, 7:10] if state else None,
    )


def _rows(reader: Any, source: str) -> Iterator[tuple[int, list[str]]]:
    """``(line number, cells)`` of every non-blank CSV row; CSV and encoding errors as
    :class:`~upu3.errors.MotionError`."""
    while True:
        try:
            cells = next(reader)
        except StopIteration:
            return
        except csv.Error as error:
            raise MotionError(f"{source}: line {reader.line_num}: not CSV ({error})") from None
        except UnicodeDecodeError as error:
            raise MotionError(f"{source}: not UTF-8 text ({error.reason})") from None
        if any(cell.strip() for cell in cells):
            yield reader.line_num, cells


def read_force_table(path: str | os.PathLike[str]) -> ForceTable:
    """Read a CSV file of actuator forces (see :func:`parse_force_table`); ``"-"`` reads
    standard input. The file is streamed: only the needed columns are kept, so a
    table of any length ``upu3 solve`` writes is accepted."""
    if str(path) == "-":
        binary = getattr(sys.stdin, "buffer", None)
        stream = (
            io.TextIOWrapper(binary, encoding="utf-8-sig", newline="")
            if binary is not None
            else sys.stdin
        )
        try:
            return _parse_rows(stream, "stdin")
        finally:
            if binary is not None:
                stream.detach()  # leave sys.stdin usable
    with open_text(path, "--forces", "CSV", MotionError) as stream:
        return _parse_rows(stream, str(path))


def atomic_output(path: str | os.PathLike[str], mode: str = "w") -> Any:
    """Write ``path`` safely: :func:`upu3.output.open_output` (a temporary file renamed
    on success for a regular file or a new path; a symbolic link followed; a device or a
    FIFO written directly; ``"-"`` standard output).

    A failure or interruption leaves a regular file as it was and no temporary file
    behind.
    """
    return open_output(path, mode)
