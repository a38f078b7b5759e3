"""``upu3 export FORMAT``: the mechanism written for another engine (MuJoCo's MJCF)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ...io.output import STDOUT, open_output
from ..arguments import Parser, UsageError, say
from ..inputs import add_model_options, load_manipulator


def register(commands) -> None:
    """Add ``upu3 export`` and its formats to the subparsers ``commands``."""
    export = commands.add_parser("export", help="write the mechanism for another engine")
    formats = export.add_subparsers(dest="format", metavar="FORMAT", parser_class=Parser)
    formats.required = True
    mjcf_command = formats.add_parser(
        "mjcf", help="MuJoCo XML: the leg chains, loops closed by welds, motors A, B, C"
    )
    add_model_options(mjcf_command)
    mjcf_command.add_argument(
        "-o", "--output", required=True, metavar="FILE.xml", help="'-' for standard output"
    )
    mjcf_command.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ...io.mjcf import mjcf

    manipulator = load_manipulator(args)
    to_stdout = args.output == STDOUT
    path = Path(args.output)
    if not to_stdout and path.is_dir():
        raise UsageError(f"-o {args.output!r}: is a folder, expected a file name")
    if not to_stdout and not path.absolute().parent.is_dir():
        raise UsageError(
            f"-o {args.output!r}: folder {str(path.absolute().parent)!r} does not exist"
        )
    text = mjcf(manipulator)
    with open_output(args.output, option="-o") as stream:
        stream.write(text)
    if not to_stdout:
        say(f"wrote {path}")
    return 0
