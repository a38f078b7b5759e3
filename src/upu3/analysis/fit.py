"""The paper's examples fitted to a manipulator: the largest part of their amplitudes that
the geometry reaches within the joint limits of ``[limits]``, away from singularities
(``upu3 reproduce``, ``verify``, ``check``, and every command run without a motion).

Eq. (4) moves G along a straight segment from the central configuration, so a motion
of amplitudes ``s (x*, y*, z*)`` covers part of the segment of any larger ``s``: whether
it fits (every pose reached, within the limits) is monotone in ``s``, and bisection on
that check of inverse kinematics finds the largest ``s <= 1`` that fits.
"""

from __future__ import annotations

import dataclasses
import math
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..conditioning import DEFAULT_LIMITS, DEFAULT_WARNING, ConditionLimits
from ..errors import SingularPoseError, UnreachablePoseError, Upu3Error
from ..kinematics.inverse import inverse_kinematics
from ..kinematics.limits import first_violation, limit_message
from ..model import paper
from ..model.manipulator import Manipulator
from ..motion.base import uniform_times
from ..motion.cosine import CosineMotion, paper_motion
from ..views import Viewed
from .stroke_hint import geometry_hint as geometry_hint  # re-exported: the fit's hint
from .stroke_hint import nearest_along, stroke_suggestion, suggestion_text
from .stroke_hint import stroke_needed as stroke_needed  # re-exported: the stroke a motion needs


class ExampleError(Upu3Error):
    """A paper example cannot run on the manipulator given."""


# The margin an example keeps from singularities: no pose where `solve` would warn (every
# condition number at most 1e3, about three digits of the forces kept).
FIT_LIMITS = ConditionLimits(warning=DEFAULT_WARNING, error=DEFAULT_WARNING)

# Below this part of the paper's amplitudes an example shows nothing worth reproducing.
MIN_FACTOR = 0.01

_FIT_SAMPLES = 1001  # times at which a motion is checked


def amplitude_text(amplitude: Sequence[float]) -> str:
    """``z* = 0.15 m`` or ``x* = y* = 0.05 m``: the nonzero eq. (4) amplitudes."""
    groups: dict[float, list[str]] = {}
    for axis, value in zip("xyz", amplitude, strict=True):
        if value != 0.0:
            groups.setdefault(float(value), []).append(f"{axis}*")
    if not groups:
        return "no motion"
    return ", ".join(f"{' = '.join(names)} = {value:g} m" for value, names in groups.items())


def motion_failure(
    manipulators: Sequence[Manipulator],
    motion: CosineMotion,
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
    within_joint_limits: bool = True,
) -> str | None:
    """Why ``motion`` does not fit, or None when every manipulator reaches it at every
    check time within its joint limits (``[limits]``: the stroke, the joint angles; not
    checked when ``within_joint_limits`` is False) and with every condition number within
    ``condition_limits.error`` (never warns).

    The reason is the message of the first pose refused (leg, time, value and rule),
    after the base axes of the manipulator refused when several are given."""
    # The check times, and those where a leg is shortest or longest (its slider's
    # extreme, between check times): a motion that fits fits at every time.
    times = np.union1d(
        uniform_times(motion.duration, _FIT_SAMPLES), _extreme_times(manipulators, motion)
    )
    position = motion.evaluate(times).position
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for manipulator in manipulators:
            try:
                configuration = inverse_kinematics(
                    manipulator, position, times, condition_limits=condition_limits
                )
            except (UnreachablePoseError, SingularPoseError) as error:
                return _with_axes(manipulators, manipulator, str(error))
            joints = configuration.joint_position
            found = first_violation(manipulator.limits, joints) if within_joint_limits else None
            if found is not None:
                index, leg, joint, _ = found
                value = float(joints[index, leg, joint])
                text = limit_message(manipulator.limits, index, leg, joint, value, times)
                return _with_axes(manipulators, manipulator, text)
    return None


def _with_axes(manipulators: Sequence[Manipulator], manipulator: Manipulator, text: str) -> str:
    """``text``, after the base axes of ``manipulator`` when several are tried; without
    the sample's index in the fit's own check times (``position[578] = ...``, ``(sample
    578)``), which mean nothing to the user: the pose is named by G and its time."""
    text = re.sub(r" \(sample \d+\)", "", re.sub(r"^position\[\d+\] = ", "G = ", text))
    if len(manipulators) == 1:
        return text
    axis = manipulator.base_axis
    return f"with {axis if isinstance(axis, str) else 'the given'} base axes, {text}"


def scaled_motion(motion: CosineMotion, factor: float) -> CosineMotion:
    """``motion`` with its amplitudes times ``factor`` (to six significant digits)."""
    amplitude = tuple(float(f"{factor * v:.6g}") for v in motion.amplitude)
    return CosineMotion(start=motion.start, amplitude=amplitude, duration=motion.duration)


def fitting_amplitude(
    manipulators: Sequence[Manipulator],
    motion: CosineMotion,
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
    within_joint_limits: bool = True,
) -> tuple[float, float, float] | None:
    """The largest ``s * motion.amplitude``, ``0 < s <= 1`` (by bisection, then rounded
    down so that the largest amplitude has three significant digits), that every
    manipulator follows over the whole motion within ``condition_limits`` and, unless
    ``within_joint_limits`` is False, its joint limits (:func:`motion_failure`); None when none
    can, however small."""

    def fits(factor: float) -> bool:
        scaled = scaled_motion(motion, factor)
        return motion_failure(manipulators, scaled, condition_limits, within_joint_limits) is None

    low, high = 0.0, 1.0
    for _ in range(40):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if fits(middle) else (low, middle)
    largest = max(abs(v) for v in motion.amplitude)
    if low <= 0.0 or largest == 0.0:
        return None
    step = 10.0 ** (math.floor(math.log10(low * largest)) - 2)  # of the largest amplitude
    count = math.floor(low * largest / step)
    while count > 0 and not fits(count * step / largest):
        count -= 1
    return scaled_motion(motion, count * step / largest).amplitude if count > 0 else None


def _extreme_times(manipulators: Sequence[Manipulator], motion: CosineMotion) -> np.ndarray:
    """The times, s, at which a leg of one of ``manipulators`` is shortest along ``motion``
    (eq. 4: G covers the part ``(1 - cos(pi t / T)) / 2`` of its travel at t)."""
    along = np.concatenate([nearest_along(m, motion) for m in manipulators])
    return motion.duration / math.pi * np.arccos(np.clip(1.0 - 2.0 * along, -1.0, 1.0))


@dataclass(frozen=True, repr=False)
class ExampleFit(Viewed):
    """One of the paper's examples as it runs on a manipulator (:func:`fit_example`).

    Attributes
    ----------
    case : str
        ``"vertical"``, ``"horizontal"`` or ``"combined"``.
    motion : CosineMotion
        The motion to run: the paper's when it fits, else the scaled one.
    paper_amplitude : tuple of 3 floats
        The paper's ``(x*, y*, z*)``, m.
    factor : float
        ``motion.amplitude / paper_amplitude``, at most 1 (exactly 1 for the paper's).
    reason : str or None
        Why the paper's amplitudes do not fit (the first pose refused); None when they do.
    hint : str
        The geometry that would give the sliders the stroke of the paper's amplitudes
        (:func:`geometry_hint`); '' when the stroke is not what stops it.
    condition_limit : float
        The largest condition number the fitted motion was allowed (``inf``: reach only).
    within_joint_limits : bool
        Whether the fitted motion was kept within the joint limits of ``[limits]``.
    hint_falls_short : str
        Why the paper's amplitudes would still not fit with ``hint`` applied (the first
        pose the changed design refuses: a joint angle, a singularity); '' when they
        would (the design of the hint was checked).
    """

    case: str
    motion: CosineMotion
    paper_amplitude: tuple[float, float, float]
    factor: float
    reason: str | None = None
    hint: str = ""
    condition_limit: float = FIT_LIMITS.error
    within_joint_limits: bool = True
    hint_falls_short: str = ""

    @property
    def scaled(self) -> bool:
        return self.factor < 1.0

    @property
    def label(self) -> str:
        """``"vertical"``, or ``"vertical x0.619 (z* = 0.0929 m)"`` when scaled."""
        if not self.scaled:
            return self.case
        return f"{self.case} x{self.factor:.3g} ({amplitude_text(self.motion.amplitude)})"

    def title(self, words: str) -> str:
        """A figure's ``words`` for the example, with a second line when it is scaled."""
        if not self.scaled:
            return words
        return f"{words},\nscaled x{self.factor:.3g} to {amplitude_text(self.motion.amplitude)}"

    def brief(self, command: str = "COMMAND") -> str:
        """One short line saying which amplitudes run ('' for the paper's own); the full
        reason is :meth:`text`, which ``upu3 -v COMMAND`` prints instead."""
        if not self.scaled:
            return ""
        within = "follows" if math.isfinite(self.condition_limit) else "reaches"
        return (
            f"{self.case} example scaled by {self.factor:.3g} to "
            f"{amplitude_text(self.motion.amplitude)} (the largest this manipulator "
            f"{within}; upu3 -v {command} says why)"
        )

    def text(self) -> str:
        """One line saying which amplitudes run and why ('' for the paper's own)."""
        if not self.scaled:
            return ""
        needs = f"; {hint_words(self.hint, self.hint_falls_short)}" if self.hint else ""
        limit = self.condition_limit
        within = "follows" if math.isfinite(limit) else "reaches"
        if self.within_joint_limits:
            within += " within its joint limits"
        if math.isfinite(limit):
            within += f", condition numbers <= {limit:g}"
        return (
            f"{self.case} example scaled by {self.factor:.3g} to "
            f"{amplitude_text(self.motion.amplitude)} (the largest this manipulator "
            f"{within}): the paper's "
            f"{amplitude_text(self.paper_amplitude)} does not fit: {self.reason}{needs}"
        )


def hint_words(hint: str, falls_short: str) -> str:
    """``"piston_length <= 0.3 m would reach it"``, or, when the design of the hint still
    refuses the motion, what it would do and what then stops it."""
    if not falls_short:
        return f"{hint} would reach it"
    return f"{hint} would give the sliders their stroke, but then {falls_short}"


def checked_hint(
    manipulators: Sequence[Manipulator],
    motion: CosineMotion,
    condition_limits: ConditionLimits,
    within_joint_limits: bool,
) -> tuple[str, str]:
    """The stroke hint for ``motion`` on ``manipulators[0]`` (:func:`stroke_suggestion`),
    and why the motion still would not fit (:func:`motion_failure`) on every manipulator
    with the hint applied ('' when it would): a hint is only given as reaching the motion
    when the design it suggests passes that very check."""
    changes = stroke_suggestion(manipulators[0], motion, within_joint_limits)
    if not changes:
        return "", ""
    changed = [dataclasses.replace(m, **changes) for m in manipulators]
    still = motion_failure(changed, motion, condition_limits, within_joint_limits)
    return suggestion_text(changes), still or ""


def fit_example(
    case: str,
    manipulators: Sequence[Manipulator],
    duration: float = paper.DURATION,
    condition_limits: ConditionLimits = FIT_LIMITS,
    within_joint_limits: bool = True,
) -> ExampleFit:
    """The paper's example ``case`` from the central configuration of ``manipulators[0]``,
    scaled down when needed to the largest part of its amplitudes (:func:`fitting_amplitude`)
    that every manipulator in ``manipulators`` follows within its joint limits and within
    ``condition_limits`` (by default with the margin of :data:`FIT_LIMITS` from singularities).

    Parameters
    ----------
    case : str
        A key of :data:`~upu3.motion.cosine.PAPER_CASES`.
    manipulators : sequence of Manipulator
        The manipulator given first, then any it is run beside (same geometry, other base
        axes, as ``reproduce`` does).
    duration : float
        T of eq. (4), s.
    condition_limits : ConditionLimits
        The largest condition number allowed along the motion (``condition_limits.error``).
    within_joint_limits : bool
        Keep the motion within the joint limits of each manipulator's ``[limits]`` (the
        stroke, and the joint angles when given); False: reach alone (``upu3 check``,
        which reports the poses beyond the limits).

    Raises
    ------
    ExampleError
        Not even :data:`MIN_FACTOR` of the paper's amplitudes fits: names the example,
        why, and what would fit.
    """
    motion = paper_motion(case, manipulators[0], duration)
    reason = motion_failure(manipulators, motion, condition_limits, within_joint_limits)
    if reason is None:
        amplitude = motion.amplitude
        return ExampleFit(
            case, motion, amplitude, 1.0, None, "", condition_limits.error, within_joint_limits
        )
    hint, falls_short = checked_hint(manipulators, motion, condition_limits, within_joint_limits)
    amplitude = fitting_amplitude(manipulators, motion, condition_limits, within_joint_limits)
    largest = max(abs(v) for v in motion.amplitude)
    factor = 0.0 if amplitude is None else max(abs(v) for v in amplitude) / largest
    if factor < MIN_FACTOR:
        small = motion_failure(
            manipulators, scaled_motion(motion, MIN_FACTOR), condition_limits, within_joint_limits
        )
        would = (
            (
                f"with {hint} the sliders would reach it"
                if not falls_short
                else hint_words(hint, falls_short)
            )
            if hint
            else "no amplitude in this direction keeps away from the singularity: move the "
            "central configuration (height, radii) away from it (upu3 check shows the "
            "condition numbers)"
        )
        raise ExampleError(
            f"{case} example (eq. 4, {amplitude_text(motion.amplitude)}) does not fit this "
            f"manipulator, not even scaled by {MIN_FACTOR:g}: {small or reason}; {would}"
        )
    fitted = CosineMotion(motion.start, amplitude, duration)
    return ExampleFit(
        case,
        fitted,
        motion.amplitude,
        factor,
        reason,
        hint,
        condition_limits.error,
        within_joint_limits,
        falls_short,
    )
