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
import dataclasses
import difflib
import math
import os
import re
import signal
import sys
import traceback
import warnings
from collections.abc import Sequence

import numpy as np

from . import __version__
from .dynamics import METHODS, solve_motion
from .errors import Upu3Error
from .kinematics import ConditionLimits
from .model import Manipulator, show
from .motion import PAPER_CASES, CosineMotion, paper_motion, times_within, uniform_times
from .output import (
    STDOUT,
    ClosedOutput,
    DiscardOutput,
    cannot_write_stdout,
    open_output,
    write_stdout,
)
from .tables import COLUMN_DOC, Table, result_table

DEFAULT_SAMPLES = 31
STRICT_FAILURE = 1  # exit status of `check --strict` when the platform has a free motion


class UsageError(Upu3Error):
    """A command-line option is malformed."""


# A value that starts like a negative number (``-0.1,0,0``, ``-1,0``, ``-.5``, ``-2e-3``)
# is a value, never an option: argparse's own test accepts only a single plain number.
_NEGATIVE_NUMBER = re.compile(r"^-\.?\d")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, raised rather than printed.

    Options are never abbreviated (``--dur`` is refused, not taken for ``--duration``);
    an unknown option is answered with the nearest known option of its command.
    """

    def __init__(self, *args, **kwargs) -> None:
        kwargs["allow_abbrev"] = False
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}")

    def parse_known_args(self, args=None, namespace=None):  # type: ignore[override]
        try:
            namespace, extras = super().parse_known_args(args, namespace)
        except UsageError as missing:
            if not str(missing).startswith(f"{self.prog}: the following arguments are required"):
                raise
            # A mistyped required option (--force for --forces): name the typo, not the gap.
            extras = self._extras_ignoring_required(args, missing)
            if extras:
                self.error(self._unrecognized(extras[0]))
            raise
        if extras:
            self.error(self._unrecognized(extras[0]))
        return namespace, extras

    def _extras_ignoring_required(self, args, missing: UsageError) -> list[str]:
        required = [action for action in self._actions if action.required]
        try:
            for action in required:
                action.required = False
            _, extras = super().parse_known_args(args, None)
        except UsageError:
            raise missing from None
        finally:
            for action in required:
                action.required = True
        return extras

    def _unrecognized(self, argument: str) -> str:
        """``unrecognized argument X``, with the nearest option of this command."""
        if not argument.startswith("-") or _NEGATIVE_NUMBER.match(argument):
            return f"unrecognized argument {_plain(argument)}"
        name = argument.split("=", 1)[0]
        known = sorted(
            option
            for option in self._option_string_actions
            if option.startswith("--") and option not in ("--help", "--version")
        )
        starting = [option for option in known if option.startswith(name)]
        close = starting or difflib.get_close_matches(name, known, n=1, cutoff=0.6)
        if len(close) == 1:
            hint = f"; did you mean {close[0]}?"
        elif close:
            hint = f"; did you mean one of {', '.join(close)}?"
        else:
            hint = f"; {self.prog} knows {', '.join(known)}" if known else ""
        return f"unrecognized argument {_plain(name)}{hint}"


def _plain(text: str) -> str:
    """A command-line word for a one-line message: as typed when plain, else quoted."""
    return text if text.isprintable() and " " not in text and len(text) <= 40 else show(text, 40)


def _numbers(option: str, text: str, count: int | None = None) -> list[float]:
    values = []
    for item in text.split(","):
        item = item.strip()
        try:
            value = float(item)
        except ValueError:
            raise UsageError(f"{option} {text!r}: {item!r} is not a number") from None
        if not math.isfinite(value):
            raise UsageError(f"{option} {text!r}: {item!r} is not a finite number")
        values.append(value)
    if count is not None and len(values) != count:
        raise UsageError(f"{option} {text!r}: expected {count} comma-separated numbers")
    return values


MAX_SAMPLES = 1_000_000
MAX_RANDOM = 10_000


def _ranged(convert: type, low: float, high: float, below: str, above: str):
    """An argparse type: ``convert(text)`` (int or float), finite, within [low, high];
    ``below`` and ``above`` say the rule a value out of range broke."""
    noun = "an integer" if convert is int else "a number"

    def parse(text: str):
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {noun}") from None
        if not (math.isfinite(value) and value >= low):
            raise argparse.ArgumentTypeError(f"{text!r} must be {below}")
        if value > high:
            raise argparse.ArgumentTypeError(f"{text!r} must be {above}")
        return value

    return parse


_positive_float = _ranged(
    float, math.ulp(0.0), math.inf, "a finite number > 0", "a finite number > 0"
)
_sample_count = _ranged(int, 2, MAX_SAMPLES, ">= 2 (both ends are included)", f"<= {MAX_SAMPLES}")
_condition_limit = _ranged(
    float,
    1.0,
    ConditionLimits().error,
    f"between 1 and {ConditionLimits().error:g}",
    f"between 1 and {ConditionLimits().error:g}",
)
_non_negative_int = _ranged(int, 0, MAX_RANDOM, ">= 0", f"<= {MAX_RANDOM}")


def _one_line(message: object) -> str:
    """Any message on one line (a last guard: messages are written as one line already)."""
    return " ".join(str(message).split())


def _say(line: str) -> None:
    """One line on stderr, only there: dropped when stderr is closed or broken (the exit
    status still tells)."""
    stream = sys.stderr
    if stream is None:
        return
    with contextlib.suppress(OSError, ValueError):
        stream.write(line + "\n")
        stream.flush()


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    _say(f"upu3: warning: {_one_line(message)}")


def _load_manipulator(args: argparse.Namespace) -> Manipulator:
    """The manipulator of ``--config`` (default the paper's), with ``--base-axis`` applied."""
    if args.config is None:
        manipulator = Manipulator.paper()
    elif not args.config.strip():
        raise UsageError(
            f"--config {args.config!r}: empty file name (leave --config out for the paper's "
            "manipulator)"
        )
    else:
        manipulator = Manipulator.from_toml(args.config)
    axis = getattr(args, "base_axis", None)
    if axis is not None:
        try:
            manipulator = dataclasses.replace(manipulator, base_axis=axis)
        except Upu3Error as error:
            raise UsageError(f"--base-axis {axis}: {error}") from None
    return manipulator


def _times(args: argparse.Namespace, duration: float) -> np.ndarray:
    if args.times is None:
        return uniform_times(duration, args.samples or DEFAULT_SAMPLES)
    times = np.array(_numbers("--times", args.times))
    if np.any(np.diff(times) <= 0):
        k = int(np.flatnonzero(np.diff(times) <= 0)[0])
        raise UsageError(
            f"--times: times must increase, but {show(times[k])} is followed by "
            f"{show(times[k + 1])}"
        )
    return times_within(times, duration, "--times")


def _motion(args: argparse.Namespace, manipulator: Manipulator) -> tuple[str, CosineMotion]:
    """The motion of ``--case`` or ``--amplitude`` with ``--duration``."""
    if args.amplitude is not None:
        amplitude = _numbers("--amplitude", args.amplitude, 3)
        start = tuple(float(v) for v in manipulator.central_position)
        return "custom", CosineMotion(
            start=start, amplitude=tuple(amplitude), duration=args.duration
        )
    case = args.case or "vertical"
    return case, paper_motion(case, manipulator, args.duration)


def _cmd_solve(args: argparse.Namespace) -> int:
    manipulator = _load_manipulator(args)
    case, motion = _motion(args, manipulator)
    times = _times(args, motion.duration)
    limits = ConditionLimits(warning=args.condition_limit)
    result = solve_motion(manipulator, motion, times, method=args.method, limits=limits)
    meta = {
        "upu3": __version__,
        "method": args.method,
        "case": case,
        "motion": {
            "kind": "cosine, eq. (4)",
            "start": list(motion.start),
            "amplitude": list(motion.amplitude),
            "duration": motion.duration,
        },
        "manipulator": manipulator.to_dict(),
    }
    _write(result_table(result), args.format, meta)
    return 0


def _write(table: Table, form: str, meta: dict | None = None) -> None:
    """A table on stdout, as CSV or as JSON with ``meta``."""
    write_stdout(table.to_json(meta) if form == "json" else table.to_csv())


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .forward import simulate
    from .tables import STATE_COLUMNS, read_force_table, simulation_table

    manipulator = _load_manipulator(args)
    table = read_force_table(args.forces)
    start, end = float(table.time[0]), float(table.time[-1])
    if args.duration is not None:
        if start + args.duration > end * (1 + 1e-12) + 1e-12:
            raise UsageError(
                f"--duration {args.duration!r}: the force table spans only {end - start!r} s "
                f"({start!r} to {end!r} s)"
            )
        end = start + args.duration
    if args.times is not None:
        times = np.array(_numbers("--times", args.times))
        if np.any(np.diff(times) <= 0) or times[0] < start or times[-1] > end:
            raise UsageError(
                f"--times: must increase within the simulated span [{start!r}, {end!r}] s"
            )
    elif args.samples is not None:
        times = np.linspace(start, end, args.samples)
    else:
        inside = table.time[table.time <= end]
        times = inside if inside[-1] == end else np.append(inside, end)
    initial = table.initial_state
    result = simulate(manipulator, table, (start, end), initial_state=initial, times=times)
    if initial is None:  # said once the simulation succeeded: an error stays one line
        print(
            "upu3: simulate started from the central configuration at rest (the force table "
            f"has no {','.join(STATE_COLUMNS)} columns)",
            file=sys.stderr,
        )
    out = simulation_table(result)
    meta = {
        "upu3": __version__,
        "forces": args.forces,
        "initial_state": (
            "central configuration at rest"
            if initial is None
            else {k: [float(v) for v in initial[k]] for k in ("position", "velocity")}
        ),
        "yaw_free": result.yaw_free,
        "manipulator": manipulator.to_dict(),
    }
    _write(out, args.format, meta)
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .export import mjcf

    manipulator = _load_manipulator(args)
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
        _say(f"wrote {path}")
    return 0


def _cmd_check(args: argparse.Namespace) -> int:
    from .kinematics import inverse_kinematics
    from .mobility import mobility

    manipulator = _load_manipulator(args)
    case, motion = _motion(args, manipulator)
    samples = motion.evaluate(_times(args, motion.duration))
    # The warnings `solve` gives on these poses (gimbal lock, near-parallel legs); a
    # singular pose is reported below rather than refused.
    inverse_kinematics(
        manipulator,
        samples.position,
        samples.time,
        ConditionLimits(warning=args.condition_limit, error=math.inf),
    )
    report = mobility(manipulator, samples.position, samples.time)
    axis = manipulator.base_axis
    axis_text = axis if isinstance(axis, str) else "given vectors " + repr([list(a) for a in axis])
    count = len(samples.time)
    ranks = sorted(set(report.constraint_rank.tolist()))
    locked = sorted(set(report.locked_rank.tolist()))
    lines = [
        f"base joint axes: {axis_text}",
        f"motion: {case}, {count} {'sample' if count == 1 else 'samples'} "
        + (
            f"at t = {samples.time[0]:.6g} s"
            if count == 1
            else f"over [{samples.time[0]:.6g}, {samples.time[-1]:.6g}] s"
        ),
        f"rank of the three legs' constraint couples: {', '.join(map(str, ranks))} "
        "(3 holds the orientation)",
        f"rank of all six leg wrenches, actuators held: {', '.join(map(str, locked))} "
        "(6 holds the platform rigidly)",
        f"smallest constraint conditioning: {report.constraint_conditioning.min():.3g}",
        f"smallest actuation conditioning: {report.actuation_conditioning.min():.3g}",
        "verdict:",
        *("  " + line for line in report.verdict().splitlines()),
    ]
    sys.stdout.write("\n".join(lines) + "\n")
    free = (report.constraint_rank < 3) | (report.locked_rank < 6)
    if args.strict and np.any(free):
        first = int(np.flatnonzero(free)[0])
        print(
            f"upu3: check --strict: the platform has a free motion at "
            f"{int(np.count_nonzero(free))} of {count} {'sample' if count == 1 else 'samples'}, "
            f"first at t = {samples.time[first]:.6g} s",
            file=sys.stderr,
        )
        return STRICT_FAILURE
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce, simulation_text, summary_text

    manipulator = _load_manipulator(args)
    report = reproduce(manipulator, args.out, samples=args.samples or 301)
    write_stdout(
        summary_text(report.summaries, manipulator.base_axis, args.samples or 301)
        + simulation_text(report.simulations, manipulator.base_axis)
        + f"wrote {len(report.files)} files to {args.out}\n"
    )
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from .verify import verify, verify_table

    manipulator = _load_manipulator(args)
    checks = verify(manipulator, samples=args.samples, random_cases=args.random, seed=args.seed)
    sys.stdout.write(verify_table(checks))
    failed = [c.name for c in checks if not c.passed]
    if failed:
        print(f"upu3: verify failed on {len(failed)} case(s): {', '.join(failed)}", file=sys.stderr)
        return 1
    sys.stdout.write(f"all {len(checks)} cases agree\n")
    return 0


def _cmd_config(args: argparse.Namespace) -> int:
    sys.stdout.write(_load_manipulator(args).to_toml())
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="upu3",
        description="Kinematics and inverse dynamics of the 3-UPU parallel manipulator "
        "(Staicu & Popa).",
        epilog="exit status: 0 done, 1 internal error, verify disagreed or check --strict found "
        "a free motion, 2 a mistake or "
        "an output that cannot be written (a closed stdout too), 130/143/129 interrupted "
        "by SIGINT/SIGTERM/SIGHUP, 141 stdout's reader went away",
    )
    parser.add_argument("--version", action="version", version=f"upu3 {__version__}")
    parser.add_argument(
        "-v", "--verbose", action="store_true", help="show the detail behind an error"
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    config_help = "manipulator description (TOML); default: the paper's"
    axis_help = (
        "first axis of the base joints, overriding the file (default: the file's, or vertical)"
    )

    def add_model_options(command: argparse.ArgumentParser) -> None:
        command.add_argument("--config", metavar="FILE", help=config_help)
        command.add_argument("--base-axis", choices=("vertical", "tangent"), help=axis_help)

    reproduce = commands.add_parser(
        "reproduce", help="the paper's two examples: Figs. 2-5, tables, summary"
    )
    add_model_options(reproduce)
    reproduce.add_argument("--out", metavar="DIR", default="results", help="output folder")
    reproduce.add_argument(
        "--samples", type=_sample_count, help="samples over the 3 s (default 301)"
    )
    reproduce.set_defaults(run=_cmd_reproduce)

    def add_motion_options(command: argparse.ArgumentParser) -> None:
        motion = command.add_mutually_exclusive_group()
        motion.add_argument(
            "--case", choices=list(PAPER_CASES), help="a paper motion (default vertical)"
        )
        motion.add_argument(
            "--amplitude",
            metavar="X,Y,Z",
            help="eq. (4) amplitudes x*, y*, z* in m, from the central configuration: G "
            "moves by 2 x*, 2 y*, 2 z* (the amplitude is half the travel; z* > 0 is up); "
            "negative values need no '='",
        )
        command.add_argument(
            "--duration", type=_positive_float, default=3.0, metavar="S", help="s (default 3)"
        )
        grid = command.add_mutually_exclusive_group()
        grid.add_argument("--times", metavar="T1,T2,...", help="times in s, increasing")
        grid.add_argument(
            "--samples",
            type=_sample_count,
            metavar="N",
            help=f"uniform samples, both ends included (default {DEFAULT_SAMPLES})",
        )

    def add_condition_limit(command: argparse.ArgumentParser) -> None:
        command.add_argument(
            "--condition-limit",
            type=_condition_limit,
            default=ConditionLimits().warning,
            metavar="C",
            help="warn when a pose's condition number (gimbal lock of a universal joint, or "
            "the actuation matrix) exceeds C (default %(default)g; `solve` refuses poses "
            "beyond 1e10)",
        )

    solve = commands.add_parser(
        "solve",
        help="one motion: joints, forces and powers as CSV or JSON",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="columns:\n" + COLUMN_DOC,
    )
    add_motion_options(solve)
    add_model_options(solve)
    solve.add_argument("--method", choices=list(METHODS), default="recursive")
    add_condition_limit(solve)
    solve.add_argument("--format", choices=("csv", "json"), default="csv")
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
        "--duration", type=_positive_float, metavar="S", help="s (default: the table's span)"
    )
    grid = simulate.add_mutually_exclusive_group()
    grid.add_argument("--times", metavar="T1,T2,...", help="output times in s, increasing")
    grid.add_argument(
        "--samples",
        type=_sample_count,
        metavar="N",
        help="uniform output times (default: the table's times)",
    )
    simulate.add_argument("--format", choices=("csv", "json"), default="csv")
    simulate.set_defaults(run=_cmd_simulate)

    export = commands.add_parser("export", help="write the mechanism for another engine")
    formats = export.add_subparsers(dest="format", metavar="FORMAT", parser_class=_Parser)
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
        "check", help="mobility along a motion: constraint couples, free motions, singularities"
    )
    add_model_options(check)
    add_motion_options(check)
    add_condition_limit(check)
    check.add_argument(
        "--strict",
        action="store_true",
        help=f"exit with status {STRICT_FAILURE} when the platform has a free motion (a free "
        "rotation, or any motion with the actuators held) at any sample",
    )
    check.set_defaults(run=_cmd_check)

    verify = commands.add_parser(
        "verify", help="hold the recursive and Lagrange methods against each other and energy"
    )
    add_model_options(verify)
    verify.add_argument(
        "--samples", type=_sample_count, default=31, metavar="N", help="per case (default 31)"
    )
    verify.add_argument(
        "--random",
        type=_non_negative_int,
        default=20,
        metavar="K",
        help="random manipulators and motions (default 20)",
    )
    verify.add_argument("--seed", type=_non_negative_int, default=0, help="of the random cases")
    verify.set_defaults(run=_cmd_verify)

    config = commands.add_parser("config", help="print the manipulator description as TOML")
    config.add_argument("--config", metavar="FILE", help="print this file's manipulator, checked")
    config.set_defaults(run=_cmd_config)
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
    warnings.showwarning = _one_line_warning
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "run", None):
            with contextlib.suppress(OSError, ValueError):
                parser.print_help(sys.stderr)
            return 2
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
        _say(f"upu3: error: {_one_line(error)}")
        return 2
    except KeyboardInterrupt as error:
        signum = error.signum if isinstance(error, _Terminated) else signal.SIGINT
        _say(f"upu3: {_SIGNALS[signum]}")
        return 128 + signum
    except MemoryError:
        _say("upu3: error: not enough memory: ask for fewer samples")
        return 2
    except BrokenPipeError:  # the reader of stdout went away (`upu3 solve | head`)
        _silence_stdout()
        return BROKEN_PIPE_STATUS
    except OSError as error:
        explain()
        where = f"{error.filename}: " if error.filename else ""
        _say(f"upu3: error: {where}{error.strerror or error}")
        return 2
    except Exception as error:  # noqa: BLE001 - the last line of defence: never a traceback
        explain()
        _say(
            f"upu3: internal error: {type(error).__name__}: {_one_line(error)} "
            "(rerun with --verbose)"
        )
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
