"""``upu3 plot``: the figures ``reproduce`` draws, for the user's own motion and
manipulator: actuator forces, powers, slider position, velocity and acceleration, and
the universal joints' angles, each as PNG and SVG, all written or none."""

from __future__ import annotations

import argparse
import difflib
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ...dynamics import METHODS, solve_motion
from ...dynamics.result import InverseDynamicsResult
from ...io.output import standard_output, write_stdout
from ...io.transaction import output_folder, write_folder
from ..arguments import UsageError, column_names, plain_option
from ..inputs import (
    METHOD_HELP,
    RunInputs,
    add_condition_limit,
    add_model_options,
    add_motion_options,
)
from .size import require_samples

if TYPE_CHECKING:  # matplotlib loads with plotting, when a figure is drawn
    from matplotlib.figure import Figure

# Each quantity: the file's stem and what its figure shows.
QUANTITIES = {
    "force": "actuator forces f_A, f_B, f_C",
    "power": "actuator powers P = f v32",
    "slider": "slider position lambda32, velocity v32, acceleration gamma32",
    "angles": "universal-joint angles phi10, phi21",
    "envelope": "each actuator's force-speed points |f| against |v32| and their envelope",
}
# Drawn unless --quantities says otherwise: all but the envelope (asked for by name).
DEFAULT_QUANTITIES = ("force", "power", "slider", "angles")


def register(commands) -> None:
    """``upu3 plot``: its options, and :func:`run` to carry it out."""
    plot = commands.add_parser(
        "plot",
        help="figures of a motion: forces, powers, sliders, joint angles (PNG and SVG)",
        description="Draw the figures of one motion of the manipulator into a folder, each "
        "as NAME.png and NAME.svg (byte for byte the same from run to run): "
        + "; ".join(f"{name}: {what}" for name, what in QUANTITIES.items())
        + ". Every file is written, or none (a folder that exists keeps its other files).",
    )
    add_motion_options(plot)
    add_model_options(plot)
    plot.add_argument("--method", choices=list(METHODS), default="recursive", help=METHOD_HELP)
    add_condition_limit(plot)
    plot.add_argument(
        "--quantities",
        metavar="NAME,...",
        default=",".join(DEFAULT_QUANTITIES),
        help=f"the figures to draw, of {', '.join(QUANTITIES)} (default "
        f"{','.join(DEFAULT_QUANTITIES)})",
    )
    plot.add_argument(
        "--actuator",
        metavar="FILE.toml",
        help="with envelope: a rated force-speed curve ([rating] speed, force, rms_force) "
        "drawn beside the points, those above it circled",
    )
    plot.add_argument("--out", metavar="DIR", default="plots", help="output folder (default plots)")
    plot.set_defaults(run=run)


def quantity_names(text: str) -> list[str]:
    """The names of ``--quantities``, each known and given once (an unknown one is
    answered with the nearest known name)."""
    names = column_names(text, "--quantities", f"of {', '.join(QUANTITIES)}")
    for name in names:
        if name not in QUANTITIES:
            close = difflib.get_close_matches(name.lower(), list(QUANTITIES), n=1, cutoff=0.5)
            hint = f"did you mean '{close[0]}'?" if close else f"known: {', '.join(QUANTITIES)}"
            raise UsageError(f"--quantities {plain_option(name)}: no such quantity; {hint}")
        if names.count(name) > 1:
            raise UsageError(f"--quantities {name}: given twice")
    return names


def figure_of(
    result: InverseDynamicsResult, quantity: str, motion: str, rating=None, manipulator=None
) -> Figure:
    """The figure of one quantity (a key of :data:`QUANTITIES`), titled with the motion;
    the envelope's with the ``rating`` when given."""
    from .. import plotting

    if quantity == "envelope":
        from ...dynamics.envelope import operating_envelope
        from ..envelope_plots import envelope_figure

        envelope = operating_envelope(result, manipulator)
        return envelope_figure(envelope, f"Operating envelope of the actuators, {motion}", rating)

    if quantity in ("force", "power"):
        equal = np.allclose(result.force, result.force[:, :1], rtol=1e-12, atol=0)
        note = "the three curves coincide" if equal else None
        title = f"{plotting.QUANTITIES[quantity][1]}, {motion}"
        return plotting.actuator_figure(result, quantity, title, note)
    if quantity == "slider":
        return plotting.slider_figure(result, f"Slider motion of the three legs, {motion}")
    return plotting.angles_figure(result, f"Universal-joint angles of the three legs, {motion}")


def run(args: argparse.Namespace) -> int:
    from .. import plotting

    quantities = quantity_names(args.quantities)
    # The files written go to stdout at the end: a closed stdout is refused before the
    # work (as reproduce does).
    standard_output()
    folder, shown = output_folder(args.out)  # checked before the work
    rating = None
    if args.actuator is not None:
        if "envelope" not in quantities:
            raise UsageError(f"--actuator {args.actuator}: only with --quantities envelope")
        from ...dynamics.envelope import ActuatorRating

        rating = ActuatorRating.from_toml(args.actuator)
    inputs = RunInputs.from_args(args)
    require_samples(inputs, least=2, why="a curve")
    with inputs.suggesting_fit():
        result = solve_motion(
            inputs.manipulator, inputs.motion, inputs.times, reactions=False, **inputs.options
        )
    case = inputs.case
    motion = f"{case} motion" if args.amplitude is None else f"amplitude {args.amplitude} m"

    def render(staging: Path) -> list[Path]:
        written: list[Path] = []
        for quantity in quantities:  # one figure open at a time
            figure = figure_of(result, quantity, motion, rating, inputs.manipulator)
            written += plotting.save_figure(figure, staging / quantity)
        return written

    files = write_folder(folder, shown, render)
    write_stdout("".join(f"wrote {path}\n" for path in files))
    return 0
