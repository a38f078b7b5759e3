"""``upu3 config``: the manipulator description as TOML."""

from __future__ import annotations

import argparse

from ...io.output import write_stdout
from ..inputs import load_manipulator


def register(commands) -> None:
    """Add ``upu3 config`` to the subparsers ``commands``."""
    config = commands.add_parser("config", help="print the manipulator description as TOML")
    config.add_argument("--config", metavar="FILE", help="print this file's manipulator, checked")
    config.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    write_stdout(load_manipulator(args).to_toml())
    return 0
