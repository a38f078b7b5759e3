"""What a sweep found: the best designs as text, and the Pareto front of its objectives
(by default largest peak force and worst condition number) over the reachable designs as a
figure (PNG and SVG).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.sweep import SweepSpec
from ..analysis.sweep_designs import DEFAULT_OBJECTIVES, LARGER_IS_BETTER, pareto_designs

if TYPE_CHECKING:
    import pandas

# The columns of the summary's table besides the swept keys, with their units.
SHOWN = (
    ("peak_force", "N"),
    ("rms_force", "N"),
    ("peak_power", "W"),
    ("worst_condition", ""),
    ("peak_holding_moment", "N m"),
)


# Axis labels of the figure for the usual objectives (any other: its name and unit).
LABELS = {
    "peak_force": "largest peak actuator force [N]",
    "worst_condition": "worst condition number of the actuation matrix",
    "min_stiffness": "smallest stiffness eigenvalue over the motion [N/m]",
    "lowest_frequency": "lowest natural frequency over the motion [Hz]",
    "min_clearance": "smallest clearance between legs [m]",
    "min_buckling_margin": "smallest buckling margin P_cr / f",
}

Objectives = tuple[tuple[str, bool], ...]


def _default(objectives: Objectives | None) -> Objectives:
    """The objectives as (name, larger is better) pairs, by default
    :data:`~upu3.analysis.sweep_designs.DEFAULT_OBJECTIVES`."""
    if objectives is None:
        return tuple((name, name in LARGER_IS_BETTER) for name in DEFAULT_OBJECTIVES)
    return tuple(objectives)


def _front(frame: pandas.DataFrame, objectives: Objectives) -> np.ndarray:
    """The Pareto front of the reachable designs on ``objectives`` (indices into the frame,
    by the first objective from best to worst)."""
    reachable = frame["reachable"].to_numpy(dtype=bool)
    rows = {
        name: np.where(reachable, frame[name].to_numpy(dtype=float, na_value=np.nan), np.nan)
        for name, _ in objectives
    }
    names = [name for name, _ in objectives]
    return pareto_designs(rows, names, larger=[up for _, up in objectives])


def _table(frame: pandas.DataFrame, indices: np.ndarray, spec: SweepSpec, shown=SHOWN) -> list[str]:
    """Rows of the frame as aligned columns: design, swept keys, ``shown``."""
    names = ["design", *spec.keys, *(f"{name} [{unit}]" if unit else name for name, unit in shown)]
    widths = [max(10, len(name)) for name in names]
    lines = [" ".join(f"{name:>{width}}" for name, width in zip(names, widths, strict=True))]
    keys = ["design", *spec.keys, *(name for name, _ in shown)]
    for index in indices:
        row = frame.iloc[int(index)]
        cells = []
        for key, width in zip(keys, widths, strict=True):
            value = row[key]
            if key == "design":
                cells.append(f"{int(value):>{width}d}")
            elif isinstance(value, float):
                cells.append(f"{value:>{width}.6g}")
            else:
                cells.append(f"{value!s:>{width}}")
        lines.append(" ".join(cells))
    return lines


def summary_text(
    frame: pandas.DataFrame,
    spec: SweepSpec,
    best: int = 10,
    *,
    objectives: Objectives | None = None,
) -> str:
    """The count of reachable designs, the ``best`` of them by largest peak force, and the
    Pareto front of ``objectives`` ((metric, larger is better) pairs; by default largest
    peak force and worst condition number, both better smaller), whose columns the front's
    table shows beside :data:`SHOWN`."""
    objectives = _default(objectives)
    reachable = frame["reachable"].to_numpy(dtype=bool)
    lines = [f"{int(reachable.sum())} of {len(frame)} designs carry the trajectory"]
    if "limit_samples" in frame:
        beyond = int(
            np.count_nonzero(frame["limit_samples"].to_numpy(dtype=float, na_value=np.nan) > 0)
        )
        if beyond:
            lines[0] += f", {beyond} of them beyond their joint limits (allowed)"
    if not reachable.any():
        if len(frame):
            first = frame.iloc[int(np.flatnonzero(~reachable)[0])]
            lines.append(f"design {int(first['design'])}: {first['error']}")
        return "\n".join(lines) + "\n"
    force = np.where(reachable, frame["peak_force"].to_numpy(dtype=float), np.nan)
    order = np.argsort(np.where(np.isnan(force), np.inf, force), kind="stable")
    chosen = order[: min(best, int(reachable.sum()))]
    lines.append(f"the {len(chosen)} with the smallest peak actuator force:")
    lines += _table(frame, chosen, spec)
    front = _front(frame, objectives)
    words = ", ".join(f"{name} {'max' if up else 'min'}" for name, up in objectives)
    lines.append(f"Pareto front of ({words}): {len(front)} design(s)")
    shown_names = {name for name, _ in SHOWN}
    shown = SHOWN + tuple(
        (name, spec.metrics.get(name, "")) for name, _ in objectives if name not in shown_names
    )
    lines += _table(frame, front, spec, shown)
    return "\n".join(lines) + "\n"


def pareto_figure(
    frame: pandas.DataFrame, stem: Path, *, objectives: Objectives | None = None
) -> list[Path]:
    """Draw every reachable design and the Pareto front of ``objectives`` (as in
    :func:`summary_text`) into ``stem.png`` and ``stem.svg``, in the plane of the first two
    objectives (a front of three or more is marked, not joined); return the paths."""
    from . import plotting

    objectives = _default(objectives)
    plt = plotting.plt
    reachable = frame["reachable"].to_numpy(dtype=bool)
    (first, _), (second, _) = objectives[:2]
    x = np.where(reachable, frame[first].to_numpy(dtype=float, na_value=np.nan), np.nan)
    y = frame[second].to_numpy(dtype=float, na_value=np.nan)
    front = _front(frame, objectives)
    figure, axes = plt.subplots(figsize=(6.4, 4.4), layout="constrained")
    axes.scatter(
        x[reachable], y[reachable], s=4, color="0.65", label="reachable designs",
        rasterized=True,
    )  # fmt: skip
    label = f"Pareto front ({len(front)} designs)"
    if len(objectives) > 2:
        label = f"Pareto front of {len(objectives)} objectives ({len(front)} designs)"
    axes.plot(
        x[front], y[front], "o-" if len(objectives) == 2 else "o", color="#d1495b",
        markersize=4, linewidth=1.6, label=label,
    )  # fmt: skip
    axes.set_xlabel(_label(first, frame))
    axes.set_ylabel(_label(second, frame))
    axes.set_title(f"{int(reachable.sum())} reachable of {len(frame)} designs", fontsize=11)
    axes.grid(True, color="0.85", linewidth=0.7)
    # A fixed place below the axes: "best" searches the cloud (seconds over 1e5 points),
    # and no place inside it is free of designs.
    figure.legend(loc="outside lower center", ncols=2, frameon=False)
    return plotting.save_figure(figure, stem)


def _label(name: str, frame: pandas.DataFrame) -> str:
    """An axis label: :data:`LABELS`' words, else the name with its unit (the rows'
    ``attrs["units"]`` when read from the file, else the sweep's table of metrics)."""
    if name in LABELS:
        return LABELS[name]
    from ..analysis.sweep import METRICS

    unit = frame.attrs.get("units", {}).get(name, METRICS.get(name, ""))
    return f"{name} [{unit}]" if unit and unit != "1" else name
