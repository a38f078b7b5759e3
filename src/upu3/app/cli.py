"""The ``upu3`` command line.

Every user mistake ends with one line on stderr and exit status 2; an
unexpected failure ends with one line and status 1 (``--verbose`` shows the
traceback). Ctrl-C, SIGTERM and SIGHUP clean up and end with one line and
status 130, 143, 129; a closed pipe on stdout ends quietly with 141. Messages
go to stderr only. Nothing here is imported by the library.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import traceback
import warnings
from collections.abc import Sequence

from .._version import __version__
from ..conditioning import CONDITION_NUMBER_DEFINITION
from ..dynamics import METHODS
from ..errors import Upu3Error
from ..io.output import (
    STDOUT,
    ClosedOutput,
    DiscardOutput,
    cannot_write_stdout,
)
from ..io.resultfile import FORMATS
from ..io.tables import COLUMN_DOC
from ..userfiles import recording_inputs
from . import fk_command, plot_command, size_command, sweep_command, workspace_command
from .animate_command import add_command as add_animate_command
from .arguments import (
    STRICT_FAILURE,
    Parser,
    check_outputs_are_not_inputs,
    check_path_options,
    non_negative_int,
    one_line,
    one_line_warning,
    positive_float,
    sample_count,
    say,
)
from .commands import (
    _cmd_check,
    _cmd_config,
    _cmd_export,
    _cmd_reproduce,
    _cmd_simulate,
    _cmd_solve,
    _cmd_verify,
)
from .inputs import (
    METHOD_HELP,
    add_allow_limits,
    add_condition_limit,
    add_engine,
    add_model_options,
    add_motion_options,
)
from .report_command import add_command as add_report_command


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="upu3",
        description="Kinematics and inverse dynamics of the 3-UPU parallel manipulator "
        "(Staicu & Popa).",
        epilog="exit status: 0 done, 1 internal error, verify disagreed, check --strict found "
        "a free motion, or simulate's motion ended early (written up to there), 2 a mistake or "
        "an output that cannot be written (a closed stdout too), 130/143/129 interrupted "
        "by SIGINT/SIGTERM/SIGHUP, 141 stdout's reader went away",
    )
    parser.add_argument("--version", action="version", version=f"upu3 {__version__}")
    parser.add_argument(
        "-v", "--verbose", action="store_true", help="show the detail behind an error"
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)

    reproduce = commands.add_parser(
        "reproduce", help="the paper's two examples: Figs. 2-5, tables, summary"
    )
    add_model_options(reproduce)
    reproduce.add_argument("--out", metavar="DIR", default="results", help="output folder")
    reproduce.add_argument(
        "--samples", type=sample_count, help="samples over the 3 s (default 301)"
    )
    add_allow_limits(reproduce)
    reproduce.set_defaults(run=_cmd_reproduce)

    solve = commands.add_parser(
        "solve",
        help="one motion: joints, forces and powers as CSV or JSON",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="columns:\n" + COLUMN_DOC,
    )
    add_motion_options(solve)
    add_model_options(solve)
    solve.add_argument("--method", choices=list(METHODS), default="recursive", help=METHOD_HELP)
    add_condition_limit(solve)
    add_engine(solve)
    solve.add_argument(
        "--columns",
        metavar="NAME,...",
        help="only these columns, in this order (names as in the CSV header, below); the "
        "joint reactions are computed only when a column needs them",
    )
    solve.add_argument(
        "--format",
        choices=FORMATS,
        default="csv",
        help="csv (default; rows written as they are computed), json, or npz (NumPy: one "
        "array per column, units and meta as JSON text; binary, so to a file)",
    )
    solve.add_argument(
        "-o",
        "--output",
        default=STDOUT,
        metavar="FILE",
        help="write to FILE, complete or not at all (default '-': standard output)",
    )
    solve.set_defaults(run=_cmd_solve)

    simulate = commands.add_parser(
        "simulate",
        help="forward dynamics: the motion under a table of actuator forces",
        description="Integrate the mechanism under the actuator forces of a CSV table "
        "(columns t,f_A,f_B,f_C in s and N, cubic-spline interpolated; other columns are "
        "ignored). The motion starts from the table's first row when it has the columns "
        "x,y,z,vx,vy,vz (as `upu3 solve` writes), else from the central configuration at "
        "rest (said on stderr). With vertical base axes the platform's yaw is simulated "
        "too (no moment holds it).",
    )
    simulate.add_argument(
        "--forces",
        required=True,
        metavar="FILE.csv",
        help="force table; - reads standard input (e.g. piped from `upu3 solve`)",
    )
    add_model_options(simulate)
    simulate.add_argument(
        "--duration", type=positive_float, metavar="S", help="s (default: the table's span)"
    )
    grid = simulate.add_mutually_exclusive_group()
    grid.add_argument("--times", metavar="T1,T2,...", help="output times in s, increasing")
    grid.add_argument(
        "--samples",
        type=sample_count,
        metavar="N",
        help="uniform output times (default: the table's times)",
    )
    simulate.add_argument(
        "--format",
        choices=("csv", "json"),
        default="csv",
        help="csv (default; a row per output time) or json, to -o (default standard output)",
    )
    simulate.add_argument(
        "-o",
        "--output",
        default=STDOUT,
        metavar="FILE",
        help="write to FILE, complete or not at all (default '-': standard output); a motion "
        "that ends early (a joint reaches a limit of [limits], or leaves the workspace) is "
        "written up to there, the reason said on stderr, exit status 1",
    )
    add_allow_limits(simulate)
    simulate.set_defaults(run=_cmd_simulate)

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
    mjcf_command.set_defaults(run=_cmd_export)

    check = commands.add_parser(
        "check",
        help="mobility along a motion: constraint couples, free motions, singularities",
        description="The platform's mobility along a motion: the legs' constraint couples, "
        "the free motions and the singular poses (where `solve` refuses). check does not "
        "compute forces: a motion whose forces `solve` refuses (e.g. too short a --duration) "
        "can still pass check. It prints the largest of each condition number along the "
        f"motion; {CONDITION_NUMBER_DEFINITION}.",
    )
    add_model_options(check)
    add_motion_options(check)
    add_condition_limit(check)
    check.add_argument(
        "--strict",
        action="store_true",
        help=f"exit with status {STRICT_FAILURE} when the platform has a free motion (a free "
        "rotation, or any motion with the actuators held) or is at a singular pose (gimbal "
        "lock, parallel or constraint singularity beyond the error limit) or, along a motion "
        "given, beyond the joint limits at any sample (unless --allow-limits); with no motion "
        "option the default motion is fitted within them, as in every command",
    )
    check.set_defaults(run=_cmd_check)

    verify = commands.add_parser(
        "verify", help="hold the recursive and Lagrange methods against each other and energy"
    )
    add_model_options(verify)
    verify.add_argument(
        "--samples", type=sample_count, default=31, metavar="N", help="per case (default 31)"
    )
    verify.add_argument(
        "--random",
        type=non_negative_int,
        default=20,
        metavar="K",
        help="random manipulators and motions (default 20)",
    )
    verify.add_argument("--seed", type=non_negative_int, default=0, help="of the random cases")
    add_allow_limits(verify)
    verify.set_defaults(run=_cmd_verify)

    config = commands.add_parser("config", help="print the manipulator description as TOML")
    config.add_argument("--config", metavar="FILE", help="print this file's manipulator, checked")
    config.set_defaults(run=_cmd_config)
    sweep_command.add_command(commands)
    size_command.add_command(commands)
    plot_command.add_command(commands)
    fk_command.add_command(commands)
    add_report_command(commands)
    add_animate_command(commands)
    workspace_command.add_command(commands)
    return parser


# Signals that end a run like Ctrl-C does (clean up, one line): status 128 + number.
_SIGNALS = {
    signal.SIGINT: "interrupted",
    signal.SIGTERM: "terminated",
    signal.SIGHUP: "hangup",
}
BROKEN_PIPE_STATUS = 128 + signal.SIGPIPE  # as a shell reports a tool killed by SIGPIPE


class _Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised where the program runs so cleanups run as for Ctrl-C."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _on_signal(signum: int, frame: object) -> None:
    for number in (signal.SIGTERM, signal.SIGHUP):  # a repeat must not cut the cleanup
        signal.signal(number, signal.SIG_IGN)
    raise _Terminated(signum)


def _hold_standard_fds() -> None:
    """Put /dev/null on a closed descriptor 0, 1 or 2, so that no file opened later
    takes its number (and receives what is written to stdout or stderr)."""
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            placeholder = os.open(os.devnull, os.O_RDWR)
            if placeholder != fd:
                os.dup2(placeholder, fd)
                os.close(placeholder)


def _silence_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null, so that the interpreter's last
    flush of what is still buffered does not fail again ("Exception ignored")."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``upu3`` console script; returns the exit status.

    0 success; 1 an internal error (or ``verify`` found a disagreement); 2 a mistake in
    the input or an output that cannot be written (also a closed stdout); 130, 143,
    129 interrupted by SIGINT, SIGTERM, SIGHUP; 141 stdout's reader went away.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    _hold_standard_fds()
    streams = sys.stdout, sys.stderr
    if sys.stdout is None:  # started with stdout closed
        sys.stdout = ClosedOutput()
    if sys.stderr is None:  # started with stderr closed: never print into stdout
        sys.stderr = DiscardOutput()
    handlers = {}
    with contextlib.suppress(ValueError):  # not in the main thread: leave signals alone
        for number in (signal.SIGTERM, signal.SIGHUP):
            handlers[number] = signal.signal(number, _on_signal)
    try:
        return _run(argv)
    finally:
        for number, handler in handlers.items():
            signal.signal(number, handler)
        if streams[0] is None:
            sys.stdout = None
        if streams[1] is None:
            sys.stderr = None


def _run(argv: list[str]) -> int:
    verbose = "-v" in argv or "--verbose" in argv

    def explain() -> None:
        if verbose:
            with contextlib.suppress(OSError, ValueError):
                traceback.print_exc(file=sys.stderr)

    parser = build_parser()
    warnings.showwarning = one_line_warning
    # A user of the command line hears upu3's warnings, not the deprecation notices that
    # one library gives about another (matplotlib 3.7 about pyparsing >= 3.1).
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    warnings.filterwarnings("ignore", category=PendingDeprecationWarning)
    try:
        args = parser.parse_args(argv)
        check_path_options(args)
        check_outputs_are_not_inputs(args)
        if not getattr(args, "run", None):
            with contextlib.suppress(OSError, ValueError):
                parser.print_help(sys.stderr)
            return 2
        with recording_inputs():  # no output replaces a file the command read
            status = args.run(args)
        try:
            sys.stdout.flush()  # a broken or full stdout fails here, not at exit
        except BrokenPipeError:
            raise
        except OSError as error:
            raise cannot_write_stdout(error) from None
        return status
    except Upu3Error as error:
        explain()
        say(f"upu3: error: {one_line(error)}")
        return 2
    except KeyboardInterrupt as error:
        signum = error.signum if isinstance(error, _Terminated) else signal.SIGINT
        say(f"upu3: {_SIGNALS[signum]}")
        return 128 + signum
    except MemoryError:
        say("upu3: error: not enough memory: ask for fewer samples")
        return 2
    except BrokenPipeError:  # the reader of stdout went away (`upu3 solve | head`)
        _silence_stdout()
        return BROKEN_PIPE_STATUS
    except OSError as error:
        explain()
        where = f"{error.filename}: " if error.filename else ""
        say(f"upu3: error: {where}{error.strerror or error}")
        return 2
    except Exception as error:  # noqa: BLE001 - the last line of defence: never a traceback
        explain()
        say(
            f"upu3: internal error: {type(error).__name__}: {one_line(error)} "
            "(rerun with --verbose)"
        )
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
