"""One run as a report shows it (``upu3 report``): the solve, with the joint reactions,
every warning it gave (one line each), and the mobility of its poses. No plotting here:
:mod:`upu3.app.report` and :mod:`upu3.app.report_content` draw and write it.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..conditioning import DEFAULT_LIMITS, ConditionLimits
from ..dynamics import solve_motion
from ..dynamics.envelope import ActuatorRating
from ..dynamics.result import InverseDynamicsResult
from ..errors import MotionError
from ..model.manipulator import Manipulator
from .mobility import MobilityReport, mobility
from .structure_motion import check_structure_limits, given_sections, structural_columns


@dataclass(frozen=True)
class ReportRun:
    """One solved run and what was said about it.

    Attributes
    ----------
    manipulator : Manipulator
        The mechanism solved.
    motion_text : str
        The motion, in words (e.g. ``"vertical: eq. (4), amplitude ..."``).
    result : InverseDynamicsResult
        From :func:`~upu3.dynamics.api.solve_motion`, with the joint reactions (the
        same result object ``upu3 solve`` writes).
    mobility : MobilityReport
        Of the run's poses.
    warnings : tuple of str
        Every warning the solve gave (near-singular poses, limits), one line each, and
        the orientation-holding moment when the joint axes leave the platform free.
    free_rotation : bool
        Whether the legs leave the platform's orientation free at some sample (then
        something else must apply the holding moment).
    rating : ActuatorRating or None
        A rated force-speed curve to hold each actuator's operating points against
        (``upu3 report --actuator FILE.toml``), or None.
    """

    manipulator: Manipulator
    motion_text: str
    result: InverseDynamicsResult
    mobility: MobilityReport
    warnings: tuple[str, ...]
    free_rotation: bool
    rating: ActuatorRating | None = None


def solve_for_report(
    manipulator: Manipulator,
    motion,
    times: np.ndarray,
    motion_text: str,
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
    allow_limits: bool = False,
    rating: ActuatorRating | None = None,
) -> tuple[ReportRun, list[warnings.WarningMessage]]:
    """Solve ``motion`` at ``times`` (recursive method, with reactions), recording every
    warning; returns the run and the warnings as caught (for the caller to pass on).

    Parameters
    ----------
    manipulator : Manipulator
        The mechanism.
    motion : Motion
        Any motion of G (:class:`~upu3.motion.base.Motion`).
    times : ndarray, shape (N,)
        Sample times, s, two or more.
    motion_text : str
        The motion in words, for the page.
    condition_limits : ConditionLimits
        When to warn about and when to refuse a near-singular pose.
    allow_limits : bool
        Warn, rather than refuse, at a pose beyond the manipulator's joint limits.
    rating : ActuatorRating or None
        A rated force-speed curve the report holds the operating points against.

    Raises
    ------
    Upu3Error
        As :func:`~upu3.dynamics.api.solve_motion` (an unreachable pose names the
        leg and the time); fewer than two samples.
    """
    if len(times) < 2:
        raise MotionError(f"times: {len(times)} sample; a report needs 2 or more")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = solve_motion(
            manipulator,
            motion,
            times,
            reactions=True,
            condition_limits=condition_limits,
            allow_limits=allow_limits,
        )
        if given_sections(manipulator):  # the clearance and buckling limits, as solve's
            columns = structural_columns(manipulator, result)
            check_structure_limits(manipulator, columns, result.time, allow_limits=allow_limits)
        report = mobility(manipulator, result.position, result.time)
    said = [" ".join(_words(item.message).split()) for item in caught]  # one line each
    free = bool(any(axes.shape[0] > 0 for axes in report.free_rotation_axes))
    if free:
        peak = float(np.max(np.linalg.norm(result.holding_moment, axis=-1)))
        said.append(
            "the joint axes leave the platform free to rotate: the actuator forces shown "
            "hold only if something else (a guide, a torque arm) applies the holding moment "
            f"on the platform, up to {peak:.4g} N m (panel 'holding moment'; M_yaw in "
            "`upu3 solve`)"
        )
    run = ReportRun(manipulator, motion_text, result, report, tuple(said), free, rating)
    return run, list(caught)


def _words(warning: Warning) -> str:
    """A warning's full sentence: a near-singular pose's ``detail`` (the pose, its time,
    the condition number), else its message."""
    detail = getattr(warning, "detail", None)
    return str(warning) if detail is None else detail
