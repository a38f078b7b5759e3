"""``upu3 retime``: the fastest rest-to-rest timing of a trajectory's path under the
actuators' force, slider-speed and slider-acceleration limits (TOPP-RA,
:func:`~upu3.analysis.retime.retime`), written as a trajectory table every command takes;
the duration said beside that of the trajectory's own timing law, scaled uniformly to meet
the same limits."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ...analysis.retime import DEFAULT_GRIDPOINTS, retime, uniform_duration
from ...io.output import STDOUT, open_output, write_stdout
from ...motion.cosine import PAPER_CASES
from ...motion.path_curve import SHAPES, path_from
from ...motion.waypoints import WaypointMotion
from ..arguments import UsageError, parse_numbers, positive_float, ranged, say
from ..inputs import add_engine, add_model_options, command_motion, load_manipulator

COLUMNS = ("t", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az")
gridpoint_count = ranged(int, 3, 100_000, ">= 3", "<= 100000")


def register(commands) -> None:
    """``upu3 retime``: its options, and :func:`run` to carry it out."""
    command = commands.add_parser(
        "retime",
        help="the fastest timing of a path under force, speed and acceleration limits",
        description="The time-optimal motion of G along the path of the trajectory, from "
        "rest to rest, under |f_i| <= F, |v32_i| <= V and |gamma32_i| <= A (the recursive "
        "method's forces; TOPP-RA on a grid of the path). Prints its duration and that of "
        "the trajectory's own timing law scaled uniformly in time to meet the same limits; "
        "-o writes the motion as a table t,x,y,z,vx,vy,vz,ax,ay,az (s, m, m/s, m/s^2) "
        "that --trajectory takes.",
    )
    motion = command.add_mutually_exclusive_group()
    motion.add_argument(
        "--trajectory", metavar="FILE", help="the motion file whose path is retimed"
    )
    motion.add_argument("--case", choices=list(PAPER_CASES), help="a paper motion's path")
    add_model_options(command)
    command.add_argument(
        "--force-limit",
        metavar="F",
        help="N, > 0: one for every actuator, or A,B,C (default the [limits] force of "
        "--config; one of the two is required)",
    )
    command.add_argument("--speed-limit", metavar="V", help="m/s, > 0: one, or A,B,C")
    command.add_argument("--acceleration-limit", metavar="A", help="m/s^2, > 0: one, or A,B,C")
    command.add_argument(
        "--gridpoints",
        type=gridpoint_count,
        default=DEFAULT_GRIDPOINTS,
        metavar="N",
        help=f"grid points along the path (default {DEFAULT_GRIDPOINTS})",
    )
    command.add_argument(
        "--blend-radius",
        type=positive_float,
        metavar="R",
        help="m: waypoints only, round each inner corner by an arc of radius R (default: "
        "sharp corners, where G stops)",
    )
    command.add_argument(
        "--shape",
        choices=SHAPES,
        help="waypoints only: the straight segments (default) or the quintic spline "
        "through the points",
    )
    command.add_argument("-o", "--output", metavar="FAST.csv", help="the table; '-' stdout")
    command.add_argument(
        "--format", choices=("text", "json"), default="text", help="text (default) or json"
    )
    add_engine(command)
    command.set_defaults(run=run, amplitude=None, duration=None, times=None, samples=None)


def actuator_limits(option: str, text: str | None, unit: str) -> np.ndarray | None:
    """The values of a limit option (one for every actuator, or A,B,C), each > 0; None
    when the option is not given."""
    if text is None:
        return None
    values = parse_numbers(option, text)
    if len(values) not in (1, 3):
        raise UsageError(f"{option} {text!r}: expected one number or three (A,B,C), {unit}")
    for value in values:
        if not value > 0.0:
            raise UsageError(f"{option} {text!r}: {value:g} must be > 0 {unit}")
    return np.array(values) if len(values) == 3 else np.array(values[0])


def table_text(table) -> str:
    """The retimed motion as CSV, every number at full precision (``repr``)."""
    data = np.column_stack([table.time, table.position, table.velocity, table.acceleration])
    lines = [",".join(COLUMNS)]
    lines += [",".join(repr(float(value)) for value in row) for row in data]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    force = actuator_limits("--force-limit", args.force_limit, "N")
    speed = actuator_limits("--speed-limit", args.speed_limit, "m/s")
    acceleration = actuator_limits("--acceleration-limit", args.acceleration_limit, "m/s^2")
    manipulator = load_manipulator(args)
    if force is None and manipulator.limits.force is None:
        raise UsageError(
            "--force-limit: required (N, one number or A,B,C) when the manipulator file "
            "has no [limits] force"
        )
    _, motion = command_motion(args, manipulator)
    if not isinstance(motion, WaypointMotion):
        for given, option in ((args.blend_radius, "--blend-radius"), (args.shape, "--shape")):
            if given is not None:
                raise UsageError(
                    f"{option} {given}: only for a waypoints trajectory, not this "
                    f"{type(motion).__name__}"
                )
    path = path_from(motion, blend_radius=args.blend_radius or 0.0, shape=args.shape or "segments")
    limits = {"force_limit": force, "speed_limit": speed, "acceleration_limit": acceleration}
    table = retime(manipulator, path, gridpoints=args.gridpoints, engine=args.engine, **limits)
    uniform = uniform_duration(
        manipulator, motion, samples=args.gridpoints, engine=args.engine, **limits
    )
    if args.output is not None:
        with open_output(args.output, "w", option="-o") as stream:
            stream.write(table_text(table))
    if args.format == "json":
        text = json.dumps({"duration": table.duration, "uniform_duration": uniform}) + "\n"
    else:
        text = (
            f"minimum duration: {table.duration:.6g} s ({path.length:.6g} m of path, "
            f"{len(table.time)} rows)\n"
            f"uniform time scaling of the trajectory's timing: {uniform:.6g} s\n"
        )
    if args.output == STDOUT:
        for line in text.splitlines():
            say(line)
    else:
        write_stdout(text)
    return 0
