"""``upu3 sweep SPEC.toml``: a design sweep on Dask, its rows in ``DIR/designs.parquet``,
the best designs on stdout and the Pareto front in ``DIR/pareto.png`` and ``.svg``."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ...errors import Upu3Error
from ...io.output import write_stdout
from ..arguments import UsageError, ranged, say

DEFAULT_OUT = "sweep"

_positive_int = ranged(int, 1, 1 << 30, ">= 1", f"<= {1 << 30}")
_timeout = ranged(float, math.ulp(0.0), 86400.0, "a number of s > 0", "<= 86400 s (a day)")


def _scheduler_address(text: str) -> str:
    """``--scheduler``'s value, checked (a usage error names the schemes accepted)."""
    from ...analysis.sweep_run import check_scheduler_address

    try:
        return check_scheduler_address(text)
    except Upu3Error as error:
        raise argparse.ArgumentTypeError(str(error).removeprefix("--scheduler ")) from None


def register(commands) -> None:
    """Add ``sweep`` to the subcommands."""
    sweep = commands.add_parser(
        "sweep",
        help="many designs along one trajectory, on Dask: sizing, reachability, Pareto front",
        description="Solve every design of SPEC.toml ([sweep]: model, trajectory, samples, "
        "[sweep.grid] lists, [sweep.random] count, seed and [min, max] ranges of model keys "
        "such as geometry.base_radius) and write one row a design to DIR/designs.parquet "
        "(SI units), the best designs to stdout and the Pareto front of --objectives "
        "(default: largest peak force, worst condition number) to DIR/pareto.png and "
        "DIR/pareto.svg. Needs the "
        "upu3[sweep] extra.",
    )
    sweep.add_argument("spec", metavar="SPEC.toml", help="the sweep specification")
    sweep.add_argument(
        "--out", metavar="DIR", default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})"
    )
    where = sweep.add_mutually_exclusive_group()
    where.add_argument(
        "--scheduler",
        type=_scheduler_address,
        metavar="ADDRESS",
        help="a running Dask scheduler, tcp://host:port (default: a local cluster)",
    )
    where.add_argument(
        "--workers",
        type=_positive_int,
        metavar="N",
        help="worker processes of the local cluster (default: one per core)",
    )
    sweep.add_argument(
        "--connect-timeout",
        type=_timeout,
        metavar="S",
        help="seconds to wait for the --scheduler before giving up (default 10)",
    )
    sweep.add_argument(
        "--chunk", type=_positive_int, metavar="D", help="designs per task (default: automatic)"
    )
    again = sweep.add_mutually_exclusive_group()
    again.add_argument(
        "--resume",
        action="store_true",
        help="reuse the rows already in DIR/designs.parquet, compute only the others",
    )
    again.add_argument(
        "--overwrite",
        action="store_true",
        help="replace DIR/designs.parquet (without --resume or --overwrite, a folder "
        "holding one is refused)",
    )
    sweep.add_argument(
        "--objectives",
        metavar="M[:min|max],...",
        help="the metrics of the Pareto front (printed and drawn), two or more of the "
        "rows' columns, each better smaller (min) or larger (max): default "
        "peak_force,worst_condition; the structural metrics (min_stiffness, "
        "lowest_frequency, min_clearance, min_buckling_margin) are better larger unless "
        "given :min; the figure shows the first two",
    )
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    sweep.add_argument(
        "--allow-limits",
        action="store_true",
        help="a design beyond the joint limits of the model's [limits] (slider stroke, "
        "universal-joint angles) is a row with its metrics and the count of its samples "
        "beyond them (limit_samples) instead of an error",
    )
    sweep.set_defaults(run=run)


def duration_text(seconds: float) -> str:
    """A duration in words: ``"40 s"``, ``"3 min 20 s"``, ``"5 h 12 min"``, ``"145 days"``,
    ``"3.2e+04 years"``."""
    if seconds < 60:
        return f"{seconds:.2g} s" if seconds < 10 else f"{seconds:.0f} s"
    if seconds < 3600:
        return f"{int(seconds // 60)} min {int(seconds % 60)} s"
    if seconds < 2 * 86400:
        return f"{int(seconds // 3600)} h {int(seconds % 3600 // 60)} min"
    if seconds < 2 * 365.25 * 86400:
        return f"{seconds / 86400:.0f} days"
    return f"{seconds / (365.25 * 86400):.3g} years"


def _say_estimate(designs: int, seconds: float, workers: int) -> None:
    """The size of the run, said once its first chunk is back: a count with a few zeros
    too many shows at once (Ctrl-C stops it, keeping the rows done)."""
    say(
        f"upu3: sweep: {designs:,} designs to compute, about {duration_text(seconds)} on "
        f"{workers} worker{'s' if workers != 1 else ''} at the first chunk's pace (Ctrl-C "
        "stops, keeping the rows done; --resume continues)"
    )


def run(args: argparse.Namespace) -> int:
    from ...analysis.sweep import read_sweep_spec
    from ...analysis.sweep_run import (
        DEFAULT_CONNECT_TIMEOUT,
        FIGURE,
        FILE,
        require_extra,
        run_sweep,
    )
    from ..sweep_summary import pareto_figure, summary_text

    if args.connect_timeout is not None and args.scheduler is None:
        raise UsageError(
            "--connect-timeout: only with --scheduler (the local cluster is started here)"
        )
    spec = read_sweep_spec(args.spec)
    objectives = None
    if args.objectives is not None:
        from ...analysis.sweep_designs import parse_objectives

        try:
            objectives = parse_objectives(args.objectives, list(spec.metrics))
        except Upu3Error as error:
            raise UsageError(str(error)) from None
    require_extra()
    frame = run_sweep(
        spec,
        out=args.out,
        scheduler=args.scheduler,
        workers=args.workers,
        resume=args.resume,
        chunk=args.chunk,
        progress=not args.no_progress,
        allow_limits=args.allow_limits,
        overwrite=args.overwrite,
        connect_timeout=args.connect_timeout or DEFAULT_CONNECT_TIMEOUT,
        on_estimate=_say_estimate,
    )
    out = Path(args.out)
    figures = pareto_figure(frame, out / FIGURE, objectives=objectives)
    write_stdout(
        summary_text(frame, spec, objectives=objectives)
        + f"wrote {out / FILE} and {', '.join(str(path) for path in figures)}\n"
    )
    return 0
