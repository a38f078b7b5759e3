"""The stroke a cosine motion of eq. (4) needs, and the geometry that would give the
sliders that stroke: a shorter piston, a longer cylinder, or a wider ``[limits] stroke``
(the hint of :func:`upu3.analysis.fit.fit_example` when the paper's amplitudes do not fit).

``lambda32 = |A1A4| - l3`` (eq. 1): along eq. (4)'s straight segment each leg's length is
convex, so its extremes are at an end of the segment or at the point nearest
``A1 - (A4 - G)``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..model.manipulator import Manipulator
from ..motion.cosine import CosineMotion


def nearest_along(manipulator: Manipulator, motion: CosineMotion) -> np.ndarray:
    """For each leg, the part (0 to 1) of eq. (4)'s straight travel at which G is nearest
    ``A1 - (A4 - G)``, where the leg is shortest; shape (3,)."""
    centres = manipulator.base_joints - manipulator.platform_joint_offsets  # (3, 3)
    start = np.asarray(motion.start)
    travel = 2.0 * motion.direction  # G goes from start to start + travel
    if not travel @ travel > 0.0:
        return np.zeros(3)
    return np.clip((centres - start) @ travel / (travel @ travel), 0.0, 1.0)


def stroke_needed(manipulator: Manipulator, motion: CosineMotion) -> tuple[float, float]:
    """The shortest and longest leg ``|A1A4|`` of any leg along ``motion``, m: the piston
    must be at most the first less the stroke's min (``lambda32 >= min``), the slider's
    reach at least the second less the piston (``lambda32 <= max``). Along the straight
    segment of eq. (4) each leg's length is convex, so its extremes are at an end or at
    the point nearest A1 - (A4 - G)."""
    centres = manipulator.base_joints - manipulator.platform_joint_offsets  # (3, 3)
    start = np.asarray(motion.start)
    travel = 2.0 * motion.direction  # G goes from start to start + travel
    along = nearest_along(manipulator, motion)
    ends = np.broadcast_to(start, (3, 3))
    points = np.stack([ends, start + along[:, None] * travel, ends + travel])
    lengths = np.linalg.norm(points - centres, axis=-1)  # (3 points, 3 legs)
    return float(lengths.min()), float(lengths.max())


def stroke_suggestion(
    manipulator: Manipulator, motion: CosineMotion, within_joint_limits: bool = True
) -> dict[str, object]:
    """The changes (keyword arguments of ``dataclasses.replace(manipulator, ...)``) that
    give the sliders the stroke ``motion`` needs: a shorter ``piston_length`` and/or a
    longer ``cylinder_length``, keeping a ``[limits] stroke`` given (its min is kept;
    its max is raised as far as needed); when the cylinder holds the motion but that
    narrower stroke does not, only the wider ``limits``. ``{}`` when the sliders already
    reach it. With ``within_joint_limits`` False the stroke is the cylinder's, ``[0, l2]``.

    lambda32 = |A1A4| - l3 (eq. 1): the piston is at most the shortest leg less the
    stroke's min, rounded down to three digits; the stroke's max (the cylinder, for the
    default stroke) at least the longest leg less that piston, rounded up."""
    shortest, longest = stroke_needed(manipulator, motion)
    limits = manipulator.limits
    explicit = within_joint_limits and not limits.stroke_derived
    low, high = limits.stroke if explicit else (0.0, manipulator.cylinder_length)
    l2, l3 = manipulator.cylinder_length, manipulator.piston_length
    reaches = shortest - l3 >= 0.0 and longest - l3 <= l2  # within the cylinder
    if explicit and reaches:
        # The cylinder holds it: a wider [limits] stroke is all it needs, when any.
        slider_low = _round(shortest - l3, math.floor)
        slider_high = _round(longest - l3, math.ceil)
        if slider_low >= low and slider_high <= high:
            return {}
        wider = (min(low, slider_low), min(max(high, slider_high), l2))
        return {"limits": dataclasses.replace(limits, stroke=wider)}
    changes: dict[str, object] = {}
    piston = min(l3, _round(shortest - low, math.floor))
    if piston < l3:
        changes["piston_length"] = piston
    top = _round(longest - piston, math.ceil)  # the slider at the longest leg
    if top > l2:
        changes["cylinder_length"] = top
    if explicit and top > high:
        changes["limits"] = dataclasses.replace(limits, stroke=(low, top))
    return changes


def suggestion_text(changes: dict[str, object]) -> str:
    """``"piston_length <= 0.41 m and cylinder_length >= 0.52 m"``: the changes of
    :func:`stroke_suggestion` in words."""
    words = []
    if "piston_length" in changes:
        words.append(f"piston_length <= {changes['piston_length']:g} m")
    if "cylinder_length" in changes:
        words.append(f"cylinder_length >= {changes['cylinder_length']:g} m")
    if "limits" in changes:
        low, high = changes["limits"].stroke  # type: ignore[attr-defined]
        words.append(f"limits.stroke = [{low:g}, {high:g}] m")
    return " and ".join(words)


def geometry_hint(
    manipulator: Manipulator, motion: CosineMotion, within_joint_limits: bool = True
) -> str:
    """What geometry would reach ``motion`` (stroke only): ``"piston_length <= 0.41 m"``
    and/or ``"cylinder_length >= 0.52 m"`` (with a ``[limits] stroke`` max raised when
    needed), or, when the cylinder holds the stroke but a narrower ``[limits] stroke``
    does not (and ``within_joint_limits``), the wider ``"limits.stroke = [0.05, 0.9] m"``; ''
    when the sliders already reach it (:func:`stroke_suggestion`)."""
    return suggestion_text(stroke_suggestion(manipulator, motion, within_joint_limits))


def _round(value: float, direction) -> float:
    """``value`` rounded to three significant digits, down or up (``math.floor``/``ceil``)."""
    if not value > 0.0:
        return 0.0
    step = 10.0 ** (math.floor(math.log10(abs(value))) - 2)
    return float(f"{direction(value / step) * step:.3g}")
