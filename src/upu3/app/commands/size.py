"""``upu3 size``: what each actuator must deliver along a motion (peak and RMS force,
peak power, positive and negative work, peak slider speed and acceleration, stroke
used and its margins to the stroke limits), as an aligned table or as JSON. The
numbers are the library's (:meth:`~upu3.dynamics.result.InverseDynamicsResult.summary`)."""

from __future__ import annotations

import argparse
import json

from ...analysis.structure_motion import (
    check_structure_limits,
    given_sections,
    structural_columns,
    structure_summary,
    summary_lines,
)
from ...dynamics import METHODS, solve_motion
from ...dynamics.sizing import SIZING_TITLES, SIZING_UNITS, Sizing
from ...io.output import write_stdout
from ..arguments import UsageError
from ..inputs import (
    METHOD_HELP,
    RunInputs,
    add_condition_limit,
    add_model_options,
    add_motion_options,
)


def register(commands) -> None:
    """``upu3 size``: its options, and :func:`run` to carry it out."""
    size = commands.add_parser(
        "size",
        help="actuator sizing along a motion: peak and RMS force, power, work, speed, stroke",
        description="What each actuator A, B, C must deliver along the motion, on the "
        "samples asked for: peak |force| and RMS force (N), peak |power| (W), the work it "
        "delivers (> 0) and absorbs (< 0) (J), peak slider speed (m/s) and acceleration "
        "(m/s^2), the stroke used (smallest and largest slider position lambda32, m) and its "
        "margins to the manipulator's stroke limits ([limits] stroke, default [0, "
        "cylinder_length]; negative beyond them), m. "
        "The RMS and the work are integrals over the samples' times (Simpson's parabolas, "
        "split at their zeros): they need two samples or more.",
    )
    add_motion_options(size)
    add_model_options(size)
    size.add_argument("--method", choices=list(METHODS), default="recursive", help=METHOD_HELP)
    add_condition_limit(size)
    size.add_argument(
        "--format",
        choices=("table", "json"),
        default="table",
        help="table (default: aligned, units in the header) or json (an object keyed A, B, "
        "C, SI units)",
    )
    size.add_argument(
        "--envelope",
        action="store_true",
        help="also the operating envelope of each actuator: the corners of the staircase "
        "of the largest |f| at each |v32| or faster, the curve a drive must cover",
    )
    size.add_argument(
        "--actuator",
        metavar="FILE.toml",
        help="a rated force-speed curve ([rating] speed = [...] m/s, force = [...] N, "
        "rms_force N): say where each actuator's motion leaves it and by how much",
    )
    size.set_defaults(run=run)


def require_samples(inputs: RunInputs, least: int, why: str) -> None:
    """At least ``least`` sample times in ``inputs``, else a usage error naming the option
    and saying ``why``."""
    args = inputs.args
    if len(inputs.times) < least:
        given = f"--times {args.times}" if args.times is not None else f"--samples {args.samples}"
        raise UsageError(
            f"{given}: {len(inputs.times)} sample; {args.command} needs at least {least} ({why})"
        )


def sizing_table(sizing: Sizing) -> str:
    """A row per actuator, a column per number (6 significant digits; the margins to the
    stroke limits when known), aligned under a header that gives the units."""
    keys = sizing.keys
    header = ["actuator", *(f"{SIZING_TITLES[key]} [{SIZING_UNITS[key]}]" for key in keys)]
    rows = [
        [item.name, *(f"{getattr(item, key):.6g}" for key in keys)] for item in sizing.actuators
    ]
    widths = [max(len(row[k]) for row in (header, *rows)) for k in range(len(header))]
    lines = []
    for row in (header, *rows):
        cells = [row[0].ljust(widths[0])]
        cells += [cell.rjust(width) for cell, width in zip(row[1:], widths[1:], strict=True)]
        lines.append("  ".join(cells).rstrip())
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    inputs = RunInputs.from_args(args)
    require_samples(inputs, least=2, why="the work and RMS are integrals over time")
    with inputs.suggesting_fit():  # the forces alone: faster
        result = solve_motion(
            inputs.manipulator, inputs.motion, inputs.times, reactions=False, **inputs.options
        )
    sizing = result.summary(inputs.manipulator)
    structural: dict[str, dict[str, object]] = {}
    if given_sections(inputs.manipulator):  # [stiffness], [collision], [structure]
        columns = structural_columns(inputs.manipulator, result)
        check_structure_limits(
            inputs.manipulator, columns, result.time,
            allow_limits=bool(inputs.options["allow_limits"]),
        )  # fmt: skip
        structural = structure_summary(inputs.manipulator, columns, result.time)
    table = sizing_table(sizing) + summary_lines(structural)
    if not (args.envelope or args.actuator):
        if args.format == "json":
            write_stdout(json.dumps({**sizing.to_dict(), **structural}, indent=2) + "\n")
        else:
            write_stdout(table)
        return 0
    from .size_envelope import envelope_output  # the envelope's words, apart

    write_stdout(envelope_output(args, result, inputs.manipulator, sizing, table, extra=structural))
    return 0
