"""``upu3 fk``: the platform position from the three slider positions (forward kinematics)."""

from __future__ import annotations

import argparse

from ..._version import __version__
from ...io.output import write_stdout
from ...io.tables import Table
from ...kinematics.forward import ASSEMBLY_MODES, forward_kinematics
from ..arguments import parse_numbers
from ..inputs import add_allow_limits, add_model_options, load_manipulator


def register(commands) -> None:
    """Add ``upu3 fk`` to the subparsers ``commands``."""
    fk = commands.add_parser(
        "fk",
        help="forward kinematics: the platform position x,y,z from the slider positions",
        description="The position of the platform centre G in frame 0 (z0 points down, m) "
        "from the slider positions lambda32 of legs A, B, C (m, as the lambda32_* columns of "
        "`upu3 solve`), in closed form: the intersection of three spheres. Printed as CSV "
        "x,y,z with a header, at full precision, or as JSON.",
    )
    fk.add_argument(
        "--sliders",
        required=True,
        metavar="LA,LB,LC",
        help="slider positions lambda32 of legs A, B, C in m, each in [0, cylinder_length] "
        "and within the file's [limits] stroke; the pose's universal-joint angles within "
        "its [limits] angles (--allow-limits: a warning instead)",
    )
    add_model_options(fk)
    fk.add_argument(
        "--assembly",
        choices=ASSEMBLY_MODES,
        default="below",
        help="below the base (z > 0, the paper's; default) or its mirror image above it",
    )
    fk.add_argument(
        "--format",
        choices=("csv", "json"),
        default="csv",
        help="csv (default; a header line and one row x,y,z) or json, on standard output",
    )
    add_allow_limits(fk)
    fk.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    sliders = parse_numbers("--sliders", args.sliders, 3)
    manipulator = load_manipulator(args)
    position = forward_kinematics(
        manipulator, [sliders], assembly=args.assembly, allow_limits=args.allow_limits
    )
    table = Table({axis: position[:, k] for k, axis in enumerate("xyz")}, dict.fromkeys("xyz", "m"))
    if args.format == "json":
        meta = {
            "upu3": __version__,
            "sliders": sliders,
            "assembly": args.assembly,
            "manipulator": manipulator.to_dict(),
        }
        write_stdout(table.to_json(meta))
    else:
        write_stdout(table.to_csv())
    return 0
