"""The columns of an inverse-dynamics result, as ``upu3 solve`` writes them: their names,
units and how each is read from a result (:data:`RESULT_COLUMNS`).

One table for every reader: the CSV and JSON writers (:mod:`upu3.io.tables`) and a
result's own :meth:`~upu3.dynamics.result.InverseDynamicsResult.to_frame` (which imports
this module: the results here are typed ``Any`` to keep the import one way).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.paper import LEG_NAMES

# Joint columns of each leg: (name, index into the joint arrays, unit).
JOINT_COLUMNS = (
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
REACTION_COLUMNS = (
    ("F1", "base_force", "N"),
    ("M1", "base_moment", "N m"),
    ("F32", "slider_force", "N"),
    ("M32", "slider_moment", "N m"),
    ("F4", "platform_force", "N"),
    ("M4", "platform_moment", "N m"),
)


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


@dataclass(frozen=True)
class ResultColumn:
    """One column of :func:`result_table`: its name, unit, what it needs computed
    (``"reactions"``, ``"multipliers"`` or nothing) and how it is read from a result."""

    name: str
    unit: str
    needs: str | None
    values: Callable[[Any], np.ndarray]


def _result_columns() -> tuple[ResultColumn, ...]:
    """Every column of an inverse-dynamics result, in the order of the CSV header."""
    columns: list[ResultColumn] = []

    def add(name: str, unit: str, values: Callable, needs: str | None = None) -> None:
        columns.append(ResultColumn(name, unit, needs, values))

    def time(result: Any) -> np.ndarray:
        return result.time if result.time is not None else np.full(len(result), np.nan)

    add("t", "s", time)
    for template, field, unit in (("{}", "position", "m"), ("v{}", "velocity", "m/s")) + (
        ("a{}", "acceleration", "m/s^2"),
    ):
        for k, axis in enumerate("xyz"):
            add(template.format(axis), unit, lambda r, f=field, k=k: getattr(r, f)[:, k])
    for leg, name in enumerate(LEG_NAMES):
        for symbol, field, joint, unit in JOINT_COLUMNS:
            add(f"{symbol}_{name}", unit, lambda r, f=field, i=leg, j=joint: getattr(r, f)[:, i, j])
    for leg, name in enumerate(LEG_NAMES):
        add(f"f_{name}", "N", lambda r, i=leg: r.force[:, i])
    for leg, name in enumerate(LEG_NAMES):
        add(f"P_{name}", "W", lambda r, i=leg: r.power[:, i])
    add("M_yaw", "N m", lambda r: r.reactions.holding_moment[:, 2], "reactions")
    for k, axis in enumerate("xyz"):
        add(f"M_hold_{axis}", "N m", lambda r, k=k: r.reactions.holding_moment[:, k], "reactions")
    for leg, name in enumerate(LEG_NAMES):
        for prefix, field, unit in REACTION_COLUMNS:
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


def present_columns(result: Any) -> list[ResultColumn]:
    """The columns ``result`` has, in the CSV header's order: every column, less the
    reactions' without reactions and the multipliers' without multipliers."""
    have = {None, *(("reactions",) if result.reactions is not None else ())}
    have |= {"multipliers"} if result.multipliers is not None else set()
    return [column for column in RESULT_COLUMNS if column.needs in have]
