"""The commands of ``upu3``: each parses its options, calls the library and formats.

No physics here: what a command computes comes from the library, so the Python API
gives the same answers.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from .._version import __version__
from ..conditioning import ConditionLimits
from ..dynamics import MULTIPLIER_METHODS, solve_motion_chunks
from ..io.output import (
    STDOUT,
    open_output,
    standard_output,
    stdout_errors,
    write_stdout,
)
from ..io.resultfile import BINARY_FORMATS, write_result
from ..io.tables import Table, needs_reactions, result_columns
from ..model.manipulator import Manipulator
from .arguments import (
    STRICT_FAILURE,
    UsageError,
    column_names,
    parse_numbers,
    say,
)
from .inputs import (
    command_motion,
    fit_notice,
    fitted_default,
    load_manipulator,
    motion_times,
    solve_options,
    suggesting_fit,
)


def _cmd_solve(args: argparse.Namespace) -> int:
    manipulator = load_manipulator(args)
    case, motion = command_motion(args, manipulator)
    times = motion_times(args, motion)
    names = None if args.columns is None else column_names(args.columns)
    multipliers = args.method in MULTIPLIER_METHODS
    columns = result_columns(names, multipliers=multipliers, option="--columns")
    binary = args.format in BINARY_FORMATS
    if binary and args.output == STDOUT and _is_terminal(sys.stdout):
        raise UsageError(
            f"--format {args.format}: standard output is a terminal; redirect it "
            f"(> FILE.{args.format}) or give -o FILE.{args.format}"
        )
    # The joint reactions only when a column needs them: forces alone are much faster.
    reactions = names is None or needs_reactions(columns)
    pieces = solve_motion_chunks(
        manipulator,
        motion,
        times,
        method=args.method,
        reactions=reactions,
        **solve_options(args),
    )
    pieces = _suggesting_amplitude(pieces, args, manipulator, motion)
    meta = {
        "upu3": __version__,
        "method": args.method,
        "case": case,
        "motion": motion.to_dict(),
        "manipulator": manipulator.to_dict(),
    }
    with open_output(args.output, "wb" if binary else "w", option="-o") as stream:
        if args.output == STDOUT:
            with stdout_errors():
                write_result(pieces, columns, args.format, stream, meta)
        else:
            write_result(pieces, columns, args.format, stream, meta)
    return 0


def _suggesting_amplitude(pieces, args: argparse.Namespace, manipulator: Manipulator, motion):
    """The chunks of a motion; an unreachable or singular pose, or one beyond the joint
    limits, of an eq. (4) motion the user gave is answered with an amplitude that fits
    (:func:`~upu3.app.inputs.suggesting_fit`)."""
    with suggesting_fit(args, manipulator, motion):
        yield from pieces


def _is_terminal(stream: object) -> bool:
    try:
        return bool(stream.isatty())  # type: ignore[attr-defined]
    except (AttributeError, OSError, ValueError):
        return False


def _write(table: Table, form: str, meta: dict | None = None) -> None:
    """A table on stdout, as CSV or as JSON with ``meta``."""
    write_stdout(table.to_json(meta) if form == "json" else table.to_csv())


def _cmd_simulate(args: argparse.Namespace) -> int:
    from ..io.forcetable import STATE_COLUMNS, read_force_table
    from ..io.tables import simulation_table
    from ..simulation.forward import SimulationError, simulate, simulation_times

    manipulator = load_manipulator(args)
    table = read_force_table(args.forces)
    times = None if args.times is None else parse_numbers("--times", args.times)
    span, times = simulation_times(table, args.duration, times, args.samples)
    initial = table.initial_state
    stopped = None
    try:
        result = simulate(
            manipulator,
            table,
            span,
            initial_state=initial,
            times=times,
            allow_limits=args.allow_limits,
        )
    except SimulationError as error:
        if error.partial is None:  # nothing integrated: an error of the inputs or the start
            raise
        # The motion ends early (a joint limit, the workspace's edge): what was
        # integrated is written, and why it ends said on stderr (status 1).
        result, stopped = error.partial, error
    if initial is None:  # said once the simulation succeeded: an error stays one line
        given = table.state_columns
        missing = [name for name in STATE_COLUMNS if name not in given]
        why = (
            f"has {','.join(given)} but not {','.join(missing)}: the state needs all six"
            if given
            else f"has no {','.join(STATE_COLUMNS)} columns"
        )
        say(
            f"upu3: simulate started from the central configuration at rest (the force table {why})"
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
    if stopped is not None:
        meta["stopped"] = {"time": stopped.time, "reason": str(stopped)}
    text = out.to_json(meta) if args.format == "json" else out.to_csv()
    with open_output(args.output, "w", option="-o") as stream:
        if args.output == STDOUT:
            with stdout_errors():
                stream.write(text)
        else:
            stream.write(text)
    if stopped is not None:
        print(f"upu3: simulate: {stopped}", file=sys.stderr)
        return 1
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..io.mjcf import mjcf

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


def _cmd_check(args: argparse.Namespace) -> int:
    from ..analysis.mobility import mobility
    from ..kinematics.limits import limit_violations

    manipulator = load_manipulator(args)
    # With no motion option, the paper's vertical example fitted as every command fits it
    # (within the joint limits, away from singularities); the poses beyond the limits are
    # reported for a motion the user gave.
    case, motion = command_motion(args, manipulator, reach_fallback=True)
    fitted = fitted_default(args)
    allowed = bool(args.allow_limits)
    samples = motion.evaluate(motion_times(args, motion))
    # The warnings `solve` gives on these poses (gimbal lock, near-parallel legs); a
    # singular pose is reported rather than refused.
    limits = ConditionLimits(warning=args.condition_limit, error=math.inf)
    with suggesting_fit(args, manipulator, motion):
        report = mobility(manipulator, samples.position, samples.time, limits)
        beyond, first_beyond = limit_violations(manipulator, samples.position, samples.time)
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
        # The condition numbers of the mobility report, as `workspace` and `solve` use them.
        f"largest gimbal-lock condition number: {report.condition[:, 0].max():.3g}",
        f"largest actuation condition number: {report.condition[:, 1].max():.3g}",
        f"largest constraint condition number: {report.condition[:, 2].max():.3g}"
        + (" (free rotations left out)" if np.any(report.free_motion) else ""),
        "joint limits: " + _limits_line(fitted, allowed, beyond, count, first_beyond),
        "verdict:",
        *("  " + line for line in report.verdict().splitlines()),
    ]
    write_stdout("\n".join(lines) + "\n")
    free = report.free_motion
    singular = np.any(report.singular, axis=1)
    # Reported, never a failure: beyond the limits with --allow-limits, or along the
    # default motion, fitted within them (its samples between the fit's checks).
    beyond = 0 if (allowed or fitted is not None) else beyond
    if args.strict and (np.any(free | singular) or beyond):
        if beyond:
            print(f"upu3: check --strict: {beyond} of {count} samples beyond the joint "
                  f"limits, first {first_beyond}", file=sys.stderr)  # fmt: skip
        for mask, what in ((free, "has a free motion"), (singular, "is at a singular pose")):
            if np.any(mask):
                first = int(np.flatnonzero(mask)[0])
                print(
                    f"upu3: check --strict: the platform {what} at "
                    f"{int(np.count_nonzero(mask))} of {count} "
                    f"{'sample' if count == 1 else 'samples'}, first at "
                    f"t = {samples.time[first]:.6g} s",
                    file=sys.stderr,
                )
        return STRICT_FAILURE
    return 0


def _limits_line(
    fitted: str | None, allowed: bool, beyond: int, count: int, first_beyond: str | None
) -> str:
    """check's line on the joint limits: the samples beyond them (allowed, with
    ``--allow-limits``), and how the default motion was fitted (``fitted``)."""
    how = "" if fitted is None else f" (the default motion, fitted {fitted})"
    if first_beyond is None:
        return "every sample within them" + how
    text = f"{beyond} of {count} {'sample' if count == 1 else 'samples'} beyond them, "
    return text + f"first {first_beyond}" + (" (allowed)" if allowed else "") + how


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce, simulation_text, summary_text

    # The summary goes to stdout once the files are written: a closed stdout is refused
    # before the work (a full or broken one can only show when written to).
    standard_output()
    manipulator = load_manipulator(args)
    report = reproduce(
        manipulator, args.out, samples=args.samples or 301, allow_limits=args.allow_limits
    )
    for fit in report.fits.values():
        if fit.scaled:
            say(fit_notice(args, fit))
    write_stdout(
        summary_text(report.summaries, manipulator.base_axis, args.samples or 301, report.fits)
        + simulation_text(report.simulations, manipulator.base_axis, report.departures)
        + f"wrote {len(report.files)} files to {args.out}\n"
    )
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from ..analysis.verify import verify, verify_table

    manipulator = load_manipulator(args)
    checks = verify(
        manipulator,
        samples=args.samples,
        random_cases=args.random,
        seed=args.seed,
        allow_limits=args.allow_limits,
    )
    for check in checks:
        if check.fit is not None and check.fit.scaled:
            say(fit_notice(args, check.fit))
    write_stdout(verify_table(checks))
    failed = [c.name for c in checks if not c.passed]
    if failed:
        print(f"upu3: verify failed on {len(failed)} case(s): {', '.join(failed)}", file=sys.stderr)
        return 1
    write_stdout(f"all {len(checks)} cases agree\n")
    return 0


def _cmd_config(args: argparse.Namespace) -> int:
    write_stdout(load_manipulator(args).to_toml())
    return 0
