"""``upu3 report``: one run as a self-contained interactive HTML page (the mechanism
moving in 3-D beside its forces, powers, slider motion and joint angles, the sizing
table, the parameters and every warning)."""

from __future__ import annotations

import argparse
import warnings

from ...analysis.report_run import solve_for_report
from ...dynamics.envelope import ActuatorRating
from ...io.output import open_output
from ...motion.base import Motion
from ...motion.cosine import CosineMotion
from ...motion.helix import HelixMotion
from ...motion.table import TableMotion
from ...motion.waypoints import WaypointMotion
from ..arguments import UsageError
from ..inputs import RunInputs, add_condition_limit, add_model_options, add_motion_options
from ..report_content import REPORT_SAMPLES

# About 6 kB of HTML a sample on top of plotly.js (4.8 MB): 5001 samples make some 35 MB.
MAX_REPORT_SAMPLES = 5001


def register(commands) -> None:
    """Add ``upu3 report`` to the subcommands ``commands``."""
    report = commands.add_parser(
        "report",
        help="one run as an interactive HTML page: 3-D animation, forces, sizing, warnings",
        description="Solve one motion and write it as one self-contained HTML file that "
        "opens offline (plotly.js inlined, nothing fetched): the mechanism moving in 3-D "
        "(time slider, play/pause, a camera you can turn) beside the actuator forces and "
        "powers, slider position, velocity and acceleration, joint angles and the holding "
        "moment, each with a marker at the animation's time; the sizing table, the "
        "manipulator's parameters and every warning of the solve; with --actuator, a "
        "rated force-speed curve drawn beside the operating points and, per actuator, "
        "where the motion leaves it and by how much (as upu3 size --actuator). Needs the "
        "extra upu3[report] (plotly).",
    )
    add_model_options(report)
    add_motion_options(  # this command's own default number of samples
        report,
        samples_help=f"uniform samples, both ends included, one animation frame each (default "
        f"{REPORT_SAMPLES}; about 6 kB of HTML each, at most {MAX_REPORT_SAMPLES})",
    )
    add_condition_limit(report)
    report.add_argument(
        "-o",
        "--output",
        default="report.html",
        metavar="FILE.html",
        help="the page, written complete or not at all (default report.html; '-': stdout)",
    )
    report.add_argument(
        "--actuator",
        metavar="FILE.toml",
        help="a rated force-speed curve ([rating] speed = [...] m/s, force = [...] N, "
        "rms_force N): drawn in the envelope panel, and each actuator's points outside it, "
        "the worst excess and its speed and the RMS margin said under the envelope table",
    )
    report.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..report import render_report  # plotly, only when a report is made

    # The rating file is read before the work (a bad one is refused, nothing written).
    rating = None if args.actuator is None else ActuatorRating.from_toml(args.actuator)
    inputs = RunInputs.from_args(args, default_samples=REPORT_SAMPLES)
    case, motion, times = inputs.case, inputs.motion, inputs.times
    option = inputs.sample_option()
    if len(times) < 2:
        raise UsageError(f"{option}: {len(times)} sample; a report needs 2 or more")
    if len(times) > MAX_REPORT_SAMPLES:
        raise UsageError(
            f"{option}: {len(times)} samples; a report holds at most {MAX_REPORT_SAMPLES} "
            "(each sample is a frame of the animation)"
        )
    with inputs.suggesting_fit():
        run, caught = solve_for_report(
            inputs.manipulator,
            motion,
            times,
            _motion_text(case, motion),
            rating=rating,
            **inputs.options,
        )
    page = render_report(run, "upu3 report: " + (case or "motion"))
    with open_output(args.output, "w", option="-o") as stream:
        stream.write(page)
    for item in caught:  # said on stderr too, as `upu3 solve` says them
        warnings.showwarning(item.message, item.category, item.filename, item.lineno)
    return 0


def _motion_text(case: str | None, motion: Motion) -> str:
    """The motion in words for the report's parameters: ``"waypoints: 2 straight
    segments through 3 waypoints (quintic law), duration 2 s"`` (never a class name)."""
    label = f"{case}: " if case else ""
    return f"{label}{_motion_words(motion)}, duration {float(motion.duration):g} s"


def _motion_words(motion: Motion) -> str:
    if isinstance(motion, CosineMotion):
        shown = ", ".join(f"{float(a):g}" for a in motion.amplitude)
        return f"eq. (4), amplitudes x*, y*, z* = ({shown}) m"
    if isinstance(motion, WaypointMotion):
        count = len(motion.durations)
        return (
            f"{count} straight segment{'s' if count > 1 else ''} through {count + 1} "
            "waypoints, at rest at each (quintic law)"
        )
    if isinstance(motion, HelixMotion):
        centre = ", ".join(f"{float(c):g}" for c in motion.center)
        return (
            f"helix about the vertical through ({centre}) m, radius {motion.radius:g} m, "
            f"{motion.turns:g} turn(s), rise {motion.rise:g} m (quintic law)"
        )
    if isinstance(motion, TableMotion):
        given = (
            "velocities and accelerations given"
            if motion.derivatives_given
            else ("positions only, a quintic spline through them")
        )
        where = f" of {motion.source}" if motion.source else ""
        return f"table{where}, {motion.time.size} rows ({given})"
    return "a motion given in Python"
