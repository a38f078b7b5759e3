"""``upu3 excite``: an exciting trajectory for identification, written as a trajectory
table (:func:`upu3.exciting_trajectory`)."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ...analysis.excitation import base_condition, exciting_trajectory
from ...dynamics.base_parameters import base_parameters
from ...io.output import open_output, write_stdout
from ...motion.cosine import paper_motion
from ..arguments import positive_float, ranged
from ..inputs import add_engine, load_manipulator
from .retime import actuator_limits

harmonic_count = ranged(int, 2, 20, "an integer from 2 to 20", "an integer from 2 to 20")


def register(commands) -> None:
    """Add ``upu3 excite`` to the subparsers ``commands``."""
    command = commands.add_parser(
        "excite",
        help="design an exciting trajectory for identification (a trajectory table)",
        description="A periodic motion of G, a finite Fourier series per axis starting and "
        "ending at rest at the central pose, that minimizes the condition number of the "
        "stacked regressor of the base parameters, within the workspace, the joint limits "
        "of --config, its legs' clearance when it has [collision], and the optional speed "
        "and force limits. Writes a trajectory table "
        "t,x,y,z,vx,vy,vz,ax,ay,az (CSV) every command takes (--trajectory), and prints "
        "the condition number reached beside that of the paper's combined motion.",
    )
    command.add_argument("--config", metavar="FILE", help="the manipulator (default the paper's)")
    command.add_argument("--duration", type=positive_float, required=True, metavar="S",
                         help="of the motion, s: a whole number of periods")  # fmt: skip
    command.add_argument("--harmonics", type=harmonic_count, default=3, metavar="K",
                         help="terms of the series per axis (default 3)")  # fmt: skip
    command.add_argument("--period", type=positive_float, metavar="T",
                         help="of the series, s (default the duration)")  # fmt: skip
    command.add_argument("--speed-limit", metavar="V",
                         help="largest slider speed |v32|, m/s, > 0: one, or A,B,C")  # fmt: skip
    command.add_argument("--force-limit", metavar="F",
                         help="largest actuator force |f|, nominal parameters, N, > 0: one, "
                         "or A,B,C (default the [limits] force of --config)")  # fmt: skip
    command.add_argument("--rate", type=positive_float, default=200.0, metavar="HZ",
                         help="rows of the table per second (default 200)")  # fmt: skip
    command.add_argument("--iterations", type=ranged(int, 1, 100000, ">= 1", "<= 100000"),
                         default=600, help="of the optimizer (default 600)")  # fmt: skip
    command.add_argument("-o", "--output", metavar="EXCITE.csv", required=True,
                         help="the trajectory table; '-' standard output")  # fmt: skip
    add_engine(command)
    command.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    speed = actuator_limits("--speed-limit", args.speed_limit, "m/s")
    force = actuator_limits("--force-limit", args.force_limit, "N")
    manipulator = load_manipulator(args)
    design = exciting_trajectory(
        manipulator, duration=args.duration, harmonics=args.harmonics, period=args.period,
        speed_limit=speed, force_limit=force, rate=args.rate,
        iterations=args.iterations, engine=args.engine,
    )  # fmt: skip
    motion = design.motion
    rows = np.column_stack([motion.time, motion.position, motion.velocity, motion.acceleration])
    with open_output(args.output, option="-o") as stream:
        stream.write("t,x,y,z,vx,vy,vz,ax,ay,az\n")
        for row in rows.tolist():
            stream.write(",".join(map(repr, row)) + "\n")
    base = base_parameters(manipulator, engine=args.engine)
    paper = paper_motion("combined", manipulator)
    samples = paper.evaluate(np.linspace(0.0, paper.duration, 16 * args.harmonics))
    try:
        reference = base_condition(manipulator, samples.position, samples.velocity,
                                   samples.acceleration, base, engine=args.engine)  # fmt: skip
        paper_text = f"{reference:.4g}"
    except ValueError as error:  # the paper's motion does not fit this manipulator
        paper_text = f"not reachable here ({error})"
    message = (
        f"condition number of the scaled base regressor: {design.condition:.4g} "
        f"(the paper's combined motion: {paper_text}); {len(rows)} rows, period "
        f"{design.period:g} s\n"
    )
    if args.output == "-":  # the table on standard output: the message beside it, on stderr
        sys.stderr.write(message)
    else:
        write_stdout(message)
    return 0
