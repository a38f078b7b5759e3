"""``upu3 check``: the platform's mobility along a motion (constraint couples, free
motions, singular poses) and its joint limits."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from ...conditioning import CONDITION_NUMBER_DEFINITION, ConditionLimits
from ...io.output import write_stdout
from ..arguments import STRICT_FAILURE
from ..inputs import (
    RunInputs,
    add_condition_limit,
    add_model_options,
    add_motion_options,
    fitted_default,
)


def register(commands) -> None:
    """Add ``upu3 check`` to the subparsers ``commands``."""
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
    check.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ...analysis.mobility import mobility
    from ...kinematics.limits import limit_violations

    # With no motion option, the paper's vertical example fitted as every command fits it
    # (within the joint limits, away from singularities); the poses beyond the limits are
    # reported for a motion the user gave.
    inputs = RunInputs.from_args(args, reach_fallback=True)
    manipulator, case = inputs.manipulator, inputs.case
    fitted = fitted_default(args)
    allowed = bool(args.allow_limits)
    samples = inputs.motion.evaluate(inputs.times)
    # The warnings `solve` gives on these poses (gimbal lock, near-parallel legs); a
    # singular pose is reported rather than refused.
    limits = ConditionLimits(warning=args.condition_limit, error=math.inf)
    with inputs.suggesting_fit():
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
