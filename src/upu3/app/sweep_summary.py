"""What a sweep found: the best designs as text, and the Pareto front of (largest peak
force, worst condition number) over the reachable designs as a figure (PNG and SVG).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.sweep import SweepSpec
from ..analysis.sweep_designs import pareto_front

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


def _table(frame: pandas.DataFrame, indices: np.ndarray, spec: SweepSpec) -> list[str]:
    """Rows of the frame as aligned columns: design, swept keys, :data:`SHOWN`."""
    names = ["design", *spec.keys, *(f"{name} [{unit}]" if unit else name for name, unit in SHOWN)]
    widths = [max(10, len(name)) for name in names]
    lines = [" ".join(f"{name:>{width}}" for name, width in zip(names, widths, strict=True))]
    keys = ["design", *spec.keys, *(name for name, _ in SHOWN)]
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


def summary_text(frame: pandas.DataFrame, spec: SweepSpec, best: int = 10) -> str:
    """The count of reachable designs, the ``best`` of them by largest peak force, and the
    Pareto front of (largest peak force, worst condition number)."""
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
    front = pareto_front(force, frame["worst_condition"].to_numpy(dtype=float))
    lines.append(f"Pareto front of (peak force, worst condition number): {len(front)} design(s)")
    lines += _table(frame, front, spec)
    return "\n".join(lines) + "\n"


def pareto_figure(frame: pandas.DataFrame, stem: Path) -> list[Path]:
    """Draw every reachable design and the Pareto front into ``stem.png`` and
    ``stem.svg``; return the paths."""
    from . import plotting

    plt = plotting.plt
    reachable = frame["reachable"].to_numpy(dtype=bool)
    force = np.where(reachable, frame["peak_force"].to_numpy(dtype=float), np.nan)
    condition = frame["worst_condition"].to_numpy(dtype=float)
    front = pareto_front(force, condition)
    figure, axes = plt.subplots(figsize=(6.4, 4.4), layout="constrained")
    axes.scatter(
        force[reachable], condition[reachable], s=4, color="0.65", label="reachable designs",
        rasterized=True,
    )  # fmt: skip
    axes.plot(
        force[front], condition[front], "o-", color="#d1495b", markersize=4, linewidth=1.6,
        label=f"Pareto front ({len(front)} designs)",
    )  # fmt: skip
    axes.set_xlabel("largest peak actuator force [N]")
    axes.set_ylabel("worst condition number of the actuation matrix")
    axes.set_title(f"{int(reachable.sum())} reachable of {len(frame)} designs", fontsize=11)
    axes.grid(True, color="0.85", linewidth=0.7)
    axes.legend(loc="best", frameon=True, framealpha=0.9)
    return plotting.save_figure(figure, stem)
