"""The structural quantities along a solved motion, and the clearance and buckling limits.

For each piece of a solve (:func:`~upu3.solve_motion_chunks`) with the manipulator's
structural sections: ``k_min`` (the smallest eigenvalue of K, N/m), ``deflection_x/y/z``
(m) and ``f1_hz`` (the lowest natural frequency) with ``[stiffness]``;
``clearance_AB/BC/CA`` (m) with ``[collision]``; ``buckling_A/B/C`` (Euler's load over the
compressive force) with ``[structure]``. A clearance below ``collision.margin`` (0 by
default: the capsules overlap) and a buckling margin below 1 are limits, refused as the
joint limits are (:class:`~upu3.errors.LimitError` naming the legs, the time and the
value; ``allow_limits``: a :class:`~upu3.errors.LimitWarning`).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from ..errors import LimitError, LimitWarning, NearSingularWarning
from ..kinematics.inverse import sample_text
from ..kinematics.velocity import solve_kinematics
from ..model.manipulator import Manipulator
from ..model.paper import LEG_NAMES
from .clearance import PAIR_NAMES, buckling_margin, leg_clearance
from .structure import structural_result

__all__ = [
    "WithStructure",
    "check_structure_limits",
    "given_sections",
    "structural_columns",
    "structure_summary",
    "summary_lines",
]


def given_sections(manipulator: Manipulator) -> tuple[str, ...]:
    """The structural sections ``manipulator`` gives, of ``stiffness``, ``collision``,
    ``structure``."""
    structure = manipulator.structure
    if structure is None:
        return ()
    return tuple(
        name for name in ("stiffness", "collision", "structure") if structure.section_given(name)
    )


def structural_columns(manipulator: Manipulator, result: Any) -> dict[str, np.ndarray]:
    """The structural columns of one solved piece ``result`` (an
    :class:`~upu3.InverseDynamicsResult`: its poses, motion and forces), for the sections
    ``manipulator`` gives; each (N,)."""
    structure = manipulator.structure
    columns: dict[str, np.ndarray] = {}
    if structure is None:
        return columns
    position, force = result.position, result.force
    if structure.stiffness_given:
        with warnings.catch_warnings():  # the solve gave the poses' warnings
            warnings.simplefilter("ignore", NearSingularWarning)
            kinematics = solve_kinematics(
                manipulator, position, result.velocity, result.acceleration, result.time
            )
        state = structural_result(manipulator, kinematics, force, result.time)
        columns["k_min"] = state.k_min
        for k, axis in enumerate("xyz"):
            columns[f"deflection_{axis}"] = state.deflection[:, k]
        columns["f1_hz"] = state.lowest_frequency
    if structure.collision_given:
        clearance = leg_clearance(manipulator, position)
        for k, pair in enumerate(PAIR_NAMES):
            columns[f"clearance_{pair}"] = clearance[:, k]
    if structure.buckling_given:
        margin = buckling_margin(manipulator, position, force)
        for k, leg in enumerate(LEG_NAMES):
            columns[f"buckling_{leg}"] = margin[:, k]
    return columns


def check_structure_limits(
    manipulator: Manipulator,
    columns: dict[str, np.ndarray],
    time: np.ndarray | None,
    *,
    allow_limits: bool = False,
) -> None:
    """Refuse the first sample whose clearance is below ``collision.margin`` or whose
    buckling margin is below 1 (:class:`~upu3.errors.LimitError`), or warn about it
    (``allow_limits``, :class:`~upu3.errors.LimitWarning`)."""
    structure = manipulator.structure
    problems: list[tuple[int, str, int]] = []  # (sample, text, samples beyond)
    if structure is not None and structure.collision_given:
        clearance = np.stack([columns[f"clearance_{pair}"] for pair in PAIR_NAMES], -1)
        below = clearance < structure.collision_margin
        if np.any(below):
            index, pair = (int(v) for v in np.argwhere(below)[0])
            name = PAIR_NAMES[pair]
            problems.append((index, (
                f"legs {name[0]} and {name[1]} at {sample_text(index, time)}: clearance "
                f"{clearance[index, pair]:.6g} m is below the collision limit "
                f"{structure.collision_margin:g} m (collision.margin; negative: the capsules "
                "overlap)"
            ), int(np.any(below, axis=1).sum())))  # fmt: skip
    if structure is not None and structure.buckling_given:
        margin = np.stack([columns[f"buckling_{leg}"] for leg in LEG_NAMES], -1)
        below = margin < 1.0
        if np.any(below):
            index, leg = (int(v) for v in np.argwhere(below)[0])
            problems.append((index, (
                f"leg {LEG_NAMES[leg]} at {sample_text(index, time)}: buckling margin "
                f"{margin[index, leg]:.6g} is below 1 (the compressive force exceeds Euler's "
                f"load of the rod, structure.rod_diameter = {structure.rod_diameter:g} m)"
            ), int(np.any(below, axis=1).sum())))  # fmt: skip
    if not problems:
        return
    index, text, count = min(problems)
    if not allow_limits:
        raise LimitError(text)
    warnings.warn(
        f"{text}; {count} sample(s) beyond the structural limits (allowed)",
        LimitWarning,
        stacklevel=2,
    )


class WithStructure:
    """A solved piece with its structural columns (``structural``): every attribute of
    the piece read through, for the writers of :mod:`upu3.io.resultfile`."""

    def __init__(self, piece: Any, structural: dict[str, np.ndarray]) -> None:
        self._piece = piece
        self.structural = structural

    def __getattr__(self, name: str) -> Any:
        return getattr(self._piece, name)

    def __len__(self) -> int:
        return len(self._piece)


def structure_summary(
    manipulator: Manipulator, columns: dict[str, np.ndarray], time: np.ndarray | None
) -> dict[str, dict[str, Any]]:
    """The extremes of a motion's structural columns (:func:`structural_columns`), for the
    sections given: ``min_stiffness`` (N/m), ``max_deflection`` (the largest ``|delta|``,
    m), ``lowest_frequency`` (Hz), ``min_clearance`` (m, with its ``pair``) and
    ``min_buckling_margin`` (with its ``leg``; None when no leg is in compression), each
    ``{"value": ..., "time": ...}`` (the time in s, or the sample's index as ``sample``
    without times)."""

    def at(index: int, value: float, **more: Any) -> dict[str, Any]:
        where = {"sample": index} if time is None else {"time": float(time[index])}
        return {"value": value, **more, **where}

    summary: dict[str, dict[str, Any]] = {}
    sections = given_sections(manipulator)
    if "stiffness" in sections:
        k_min = columns["k_min"]
        summary["min_stiffness"] = at(int(np.argmin(k_min)), float(np.min(k_min)))
        deflection = np.stack([columns[f"deflection_{axis}"] for axis in "xyz"], -1)
        size = np.linalg.norm(deflection, axis=-1)
        summary["max_deflection"] = at(int(np.argmax(size)), float(np.max(size)))
        f1 = columns["f1_hz"]
        summary["lowest_frequency"] = at(int(np.argmin(f1)), float(np.min(f1)))
    if "collision" in sections:
        clearance = np.stack([columns[f"clearance_{pair}"] for pair in PAIR_NAMES], -1)
        index, pair = np.unravel_index(int(np.argmin(clearance)), clearance.shape)
        summary["min_clearance"] = at(
            int(index), float(clearance[index, pair]), pair=PAIR_NAMES[int(pair)]
        )
    if "structure" in sections:
        margin = np.stack([columns[f"buckling_{leg}"] for leg in LEG_NAMES], -1)
        index, leg = np.unravel_index(int(np.argmin(margin)), margin.shape)
        value = float(margin[index, leg])
        summary["min_buckling_margin"] = (
            at(int(index), value, leg=LEG_NAMES[int(leg)])
            if np.isfinite(value)
            else {"value": None, "leg": None}  # every leg in tension all along
        )
    return summary


# The unit of each structural extreme, for the table.
STRUCTURE_UNITS = {
    "min_stiffness": "N/m",
    "max_deflection": "m",
    "lowest_frequency": "Hz",
    "min_clearance": "m",
    "min_buckling_margin": "",
}


def summary_lines(structural: dict[str, dict[str, object]]) -> str:
    """One line per structural extreme: ``min_clearance: 0.157 m (legs AB) at t = 3 s``."""
    lines = []
    for key, entry in structural.items():
        value = entry["value"]
        if value is None:
            lines.append(f"{key}: none (no leg in compression)")
            continue
        unit = STRUCTURE_UNITS[key]
        text = f"{key}: {value:.6g}" + (f" {unit}" if unit else "")
        if "pair" in entry:
            text += f" (legs {entry['pair']})"
        if "leg" in entry:
            text += f" (leg {entry['leg']})"
        if "time" in entry:
            text += f" at t = {entry['time']:g} s"
        lines.append(text)
    return "".join(line + "\n" for line in lines)
