"""``upu3 reproduce``: the paper's two examples, their figures, tables and a summary."""

from __future__ import annotations

import argparse

from ...analysis.reproduce import reproduce_examples
from ...io.output import standard_output, write_stdout
from ...io.transaction import output_folder
from .. import reproduce as rendering
from ..arguments import sample_count, say
from ..inputs import add_allow_limits, add_model_options, fit_notice, load_manipulator
from ..reproduce import simulation_text, summary_text, write_reproduction


def register(commands) -> None:
    """Add ``upu3 reproduce`` to the subparsers ``commands``."""
    command = commands.add_parser(
        "reproduce", help="the paper's two examples: Figs. 2-5, tables, summary"
    )
    add_model_options(command)
    command.add_argument("--out", metavar="DIR", default="results", help="output folder")
    command.add_argument("--samples", type=sample_count, help="samples over the 3 s (default 301)")
    add_allow_limits(command)
    command.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    # The summary goes to stdout once the files are written: a closed stdout is refused
    # before the work (a full or broken one can only show when written to).
    standard_output()
    manipulator = load_manipulator(args)
    samples = args.samples or 301
    folder = output_folder(args.out)  # checked before the work
    computed = reproduce_examples(
        manipulator,
        samples=samples,
        allow_limits=args.allow_limits,
        cases=tuple(case for case, *_ in rendering.EXAMPLES),  # the examples drawn
    )
    done = write_reproduction(computed, manipulator, folder)
    for fit in done.fits.values():
        if fit.scaled:
            say(fit_notice(args, fit))
    write_stdout(
        summary_text(done.summaries, manipulator.base_axis, samples, done.fits)
        + simulation_text(done.simulations, manipulator.base_axis, done.departures)
        + f"wrote {len(done.files)} files to {args.out}\n"
    )
    return 0
