"""Figures of the workspace (matplotlib): horizontal slices coloured by the dexterity
(the condition number ``||E||_F ||E^-1||_F`` of ``E = d lambda / d G``) and a 3-D view
of the reachable region. Imported by the command line only."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from ..analysis.workspace import Workspace
from ..analysis.workspace_metric import METRIC_LABELS
from .plotting import plt, save_figure

SLICES = 6  # horizontal slices drawn
VIEW_POINTS = 6000  # boundary cells drawn in the 3-D view, at most
ISOTROPIC = 3.0  # the condition number ||E||_F ||E^-1||_F of orthogonal legs, the least


def _slice_levels(space: Workspace) -> list[int]:
    """Indices along z of :data:`SLICES` levels spread over the reachable depths."""
    depths = np.flatnonzero(np.any(space.reachable, axis=(0, 1)))
    if depths.size == 0:
        return list(np.linspace(0, space.resolution - 1, SLICES).round().astype(int))
    picks = np.linspace(depths[0], depths[-1], SLICES + 2)[1:-1]
    return sorted({int(round(k)) for k in picks})


def slices_figure(space: Workspace, title: str) -> Figure:
    """Horizontal slices of the reachable region (z0 down), each cell coloured by the
    condition number of the kinematic Jacobian (the dexterity map); blank: unreachable."""
    levels = _slice_levels(space)
    columns = 3
    rows = -(-len(levels) // columns)
    # The slices share their axes: x0 labelled under the bottom row, y0 left of the first
    # column only, so no label reaches into the panel beside it.
    figure, grid = plt.subplots(
        rows,
        columns,
        figsize=(10.0, 3.3 * rows + 0.6),
        layout="constrained",
        squeeze=False,
        sharex=True,
        sharey=True,
    )
    values = space.shown[space.reachable]
    low = float(values.min()) if values.size else 1.0
    high = max(float(values.max()) if values.size else 10.0, low * 1.01)
    condition = space.values is None
    norm = LogNorm(vmin=low, vmax=high) if condition else Normalize(vmin=low, vmax=high)
    x, y, z = space.axes
    extent = (x[0] - space.spacing[0] / 2, x[-1] + space.spacing[0] / 2,
              y[0] - space.spacing[1] / 2, y[-1] + space.spacing[1] / 2)  # fmt: skip
    image = None
    for panel, axes in enumerate(grid.flat):
        if panel >= len(levels):
            axes.set_visible(False)
            continue
        k = levels[panel]
        layer = np.where(space.reachable[:, :, k], space.shown[:, :, k], np.nan)
        image = axes.imshow(
            layer.T, origin="lower", extent=extent, norm=norm,
            cmap="viridis_r" if condition else "viridis",
            interpolation="nearest",
        )  # fmt: skip
        axes.set_title(f"z = {z[k]:.3f} m below the base", fontsize=9)
        axes.set_aspect("equal")
        axes.grid(True, color="0.85", linewidth=0.5)
        # Shared axes: tick labels and axis labels on the outer panels only (a panel whose
        # neighbour below is hidden keeps its x labels).
        below = panel + columns
        if below >= len(levels):
            axes.set_xlabel("x0 [m]")
            axes.xaxis.set_tick_params(labelbottom=True)
        else:
            axes.xaxis.set_tick_params(labelbottom=False)
        if panel % columns == 0:
            axes.set_ylabel("y0 [m]")
        else:
            axes.yaxis.set_tick_params(labelleft=False)
    if image is not None:
        bar = figure.colorbar(image, ax=grid, shrink=0.8)
        if condition:
            bar.set_label(f"condition number of d lambda / d G ({ISOTROPIC:g}: isotropic)")
            plain_log_ticks(bar.ax.yaxis)
        else:
            bar.set_label(METRIC_LABELS[space.metric])
    figure.suptitle(title, fontsize=11)
    return figure


def plain_log_ticks(axis) -> None:
    """Plain numbers (``3``, ``20``, ``0.5``) on a logarithmic ``axis``, major and minor
    ticks alike, never ``3x10^0``: at most about eight labelled, 1-2-5 steps when the
    range spans decades."""
    axis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0), numticks=12))
    low, high = sorted(axis.get_view_interval())
    if high / low < 10.0:  # less than a decade: every integer mantissa labelled
        axis.set_major_locator(LogLocator(base=10.0, subs=tuple(range(1, 10)), numticks=12))
    axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    axis.set_minor_formatter(NullFormatter())


def boundary_cells(space: Workspace) -> np.ndarray:
    """The reachable cells with an unreachable neighbour (or on the grid's edge): the
    region's surface, (K, 3) indices."""
    padded = np.pad(space.reachable, 1, constant_values=False)
    inner = padded[1:-1, 1:-1, 1:-1].copy()
    for axis in range(3):
        for step in (-1, 1):
            inner &= np.roll(padded, step, axis=axis)[1:-1, 1:-1, 1:-1]
    return np.argwhere(space.reachable & ~inner)


def view_figure(space: Workspace, title: str) -> Figure:
    """A 3-D view of the reachable region's surface cells, coloured by depth (z0 drawn
    downwards, as it points)."""
    cells = boundary_cells(space)
    if cells.shape[0] > VIEW_POINTS:  # an even thinning, the same from run to run
        cells = cells[np.linspace(0, cells.shape[0] - 1, VIEW_POINTS).round().astype(int)]
    points = np.stack([space.axes[k][cells[:, k]] for k in range(3)], -1).reshape(-1, 3)
    figure = plt.figure(figsize=(7.0, 6.0), layout="constrained")
    axes = figure.add_subplot(projection="3d")
    colour = points[:, 2] if space.values is None else space.values[tuple(cells.T)]
    shown = axes.scatter(
        points[:, 0], points[:, 1], -points[:, 2], c=colour, cmap="viridis", s=2,
        depthshade=False,
    )  # fmt: skip
    axes.set_xlabel("x0 [m]")
    axes.set_ylabel("y0 [m]")
    axes.set_zlabel("-z0 [m] (up)")
    span = space.bounds[:, 1] - space.bounds[:, 0]
    axes.set_box_aspect(tuple(span))
    bar = figure.colorbar(shown, ax=axes, shrink=0.6)
    bar.set_label(
        "depth z0 below the base [m]" if space.values is None else METRIC_LABELS[space.metric]
    )
    axes.set_title(title, fontsize=11)
    return figure


def write_figures(space: Workspace, folder: Path, name: str) -> list[Path]:
    """``workspace_slices`` and ``workspace_3d``, PNG and SVG, into ``folder``."""
    volume = f"{space.volume:.4g} m^3"
    written = save_figure(
        slices_figure(space, f"Workspace of {name} ({volume}): horizontal slices, dexterity"),
        folder / "workspace_slices",
    )
    written += save_figure(
        view_figure(space, f"Workspace of {name} ({volume}):\nsurface of the reachable region"),
        folder / "workspace_3d",
    )
    return written
