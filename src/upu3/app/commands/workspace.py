"""``upu3 workspace``: the reachable region of G under the joint limits and away from
singularities, its volume, the dexterity map and (with ``--out``) its figures."""

from __future__ import annotations

import argparse
import json
import sys

from ...analysis.workspace import DEFAULT_RESOLUTION, MAX_RESOLUTION, Workspace, workspace
from ...analysis.workspace_metric import METRICS, with_metric
from ...conditioning import CONDITION_NUMBER_DEFINITION, DEFAULT_LIMITS, ConditionLimits
from ...io.output import write_stdout
from ...io.transaction import output_folder, write_folder
from ..arguments import condition_limit_type, ranged, say
from ..inputs import add_model_options, load_manipulator

# Grid points per second, roughly, under which no progress bar is worth showing.
_QUICK_POINTS = 100_000


# --resolution: cells along each axis.
resolution_type = ranged(
    int, 2, MAX_RESOLUTION, ">= 2 (cells along each axis)", f"<= {MAX_RESOLUTION}"
)


def register(commands) -> None:
    """Add ``upu3 workspace`` to the subparsers ``commands``."""
    command = commands.add_parser(
        "workspace",
        help="the reachable region of G: volume, dexterity, slices and a 3-D view",
        description="The region the platform centre G reaches below the base, within the "
        "legs' strokes and the joint limits of [limits], with no condition number "
        "(gimbal lock, actuation, constraint) beyond --condition-limit, on a grid of "
        "RESOLUTION^3 cells over the largest reach. Prints its volume (m^3) and bounds; "
        "with --out DIR writes workspace_slices (horizontal slices coloured by the "
        "condition number of d lambda / d G, the dexterity map) and workspace_3d, PNG and "
        f"SVG, all or nothing. The {CONDITION_NUMBER_DEFINITION}.",
    )
    add_model_options(command)
    command.add_argument(
        "--resolution",
        type=resolution_type,
        default=DEFAULT_RESOLUTION,
        metavar="M",
        help=f"cells along each axis (default {DEFAULT_RESOLUTION}, at most {MAX_RESOLUTION})",
    )
    command.add_argument(
        "--condition-limit",
        type=condition_limit_type,
        default=ConditionLimits().warning,
        metavar="C",
        help="a pose whose condition number exceeds C counts as singular (default %(default)g)",
    )
    command.add_argument(
        "--metric",
        choices=METRICS,
        default="condition",
        help="what the figures colour the cells by: condition (default, the dexterity), "
        "stiffness (smallest eigenvalue of K at rest, N/m) or frequency (lowest natural "
        "frequency, Hz), both with [stiffness], or clearance (smallest between two legs, m, "
        "with [collision]); the JSON gives its minimum and where. With [collision], a "
        "colliding cell is outside the workspace",
    )
    command.add_argument("--out", metavar="DIR", help="write the figures into DIR")
    command.add_argument(
        "--format",
        choices=("text", "json"),
        default="text",
        help="text (default: the summary in lines) or json (the same figures as one object)",
    )
    command.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    command.set_defaults(run=run)


def _box(bounds) -> str:
    """``x [a, b] m, y [c, d] m, z [e, f] m`` of ``[[xmin, xmax], ...]``."""
    return ", ".join(
        f"{axis} [{low:.4g}, {high:.4g}] m" for axis, (low, high) in zip("xyz", bounds, strict=True)
    )


def _text(space: Workspace, files: list) -> str:
    summary = space.summary()
    lines = [
        f"volume: {summary['volume']:.6g} m^3 ({summary['reachable_count']} of "
        f"{summary['cell_count']} cells of {space.cell_volume:.3g} m^3)",
        f"grid: {_box(space.bounds)}, resolution {space.resolution}",
    ]
    if summary["reachable_bounds"] is not None:
        lines.append(f"reachable: {_box(summary['reachable_bounds'])}")
        lines.append(
            f"condition number of d lambda / d G: {summary['condition_min']:.3g} (best) to "
            f"{summary['condition_max']:.3g}, median {summary['condition_median']:.3g}; "
            f"poses beyond {space.condition_limit:g} left out"
        )
    if summary.get("metric_min") is not None:
        x, y, z = summary["metric_min_at"]
        lines.append(
            f"{space.metric}: smallest {summary['metric_min']:.6g} at ({x:.4g}, {y:.4g}, {z:.4g}) m"
        )
    if files:
        lines.append(f"wrote {len(files)} files to {files[0].parent}")
    return "\n".join(lines) + "\n"


def _progress_bar(total: int, quiet: bool):
    """A tqdm bar on stderr for a grid of ``total`` points: none when ``quiet``, when
    stderr is not a terminal, or for a grid computed in well under a second."""
    stream = sys.stderr
    try:
        terminal = stream is not None and stream.isatty()
    except (AttributeError, OSError, ValueError):
        terminal = False
    if quiet or not terminal or total < _QUICK_POINTS:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="point", unit_scale=True, file=stream, delay=1.0,
                desc="workspace", leave=False)  # fmt: skip


def run(args: argparse.Namespace) -> int:
    manipulator = load_manipulator(args)
    # The folder is checked before the work (empty, '-', a file, no parent folder).
    folder = None if args.out is None else output_folder(args.out)
    bar = _progress_bar(args.resolution**3, args.quiet)
    try:
        space = workspace(
            manipulator,
            args.resolution,
            condition_limits=ConditionLimits(
                warning=args.condition_limit, error=max(args.condition_limit, DEFAULT_LIMITS.error)
            ),
            progress=None if bar is None else bar.update,
        )
    finally:
        if bar is not None:
            bar.close()
    structure = manipulator.structure
    if args.metric != "condition" or (structure is not None and structure.collision_given):
        space = with_metric(manipulator, space, args.metric)
    files = []
    if folder is not None:
        from ..workspace_plots import write_figures

        name = "the paper's manipulator" if args.config is None else args.config
        files = write_folder(*folder, lambda staging: write_figures(space, staging, name))
    if args.format == "json":
        summary = space.summary()
        summary["files"] = [str(path) for path in files]
        write_stdout(json.dumps(summary, indent=2) + "\n")
    else:
        write_stdout(_text(space, files))
    if not space.reachable_count:
        say("upu3: workspace: no grid point is reachable (a finer --resolution may find some)")
    return 0
