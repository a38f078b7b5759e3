"""The limits of a retiming, one number or one per actuator, and the actuators' Coulomb
friction along a path (:mod:`upu3.analysis.retime`)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import MotionError, show
from ..model.manipulator import Manipulator  # at run time: typing.get_type_hints resolves it

__all__ = ["coulomb_along", "default_force", "limit_vector"]


def coulomb_along(manipulator: Manipulator, slider_rate: np.ndarray) -> np.ndarray:
    """The actuators' Coulomb friction along a forward motion of the path,
    ``coulomb_i sign(w_i(s))`` (N, 3), N, from ``slider_rate`` ``w = dlambda32/ds``
    (N, 3): the sign of the slider speed ``v32 = w s_dot`` while ``s_dot > 0``."""
    coulomb = np.broadcast_to(np.asarray(manipulator.coulomb_friction, dtype=float), (3,))
    return coulomb * np.sign(slider_rate)  # as upu3.dynamics.friction, sign(0) = 0


def default_force(manipulator: Manipulator, force_limit: Any) -> Any:
    """``force_limit``, or when it is None the manipulator's ``limits.force`` (N; None
    when its file has no ``[limits] force``)."""
    return manipulator.limits.force if force_limit is None else force_limit


def limit_vector(name: str, value: Any, unit: str, required: bool = False) -> np.ndarray:
    """A limit per actuator, (3,): one number for all or three (A, B, C), each finite and
    > 0; None is no limit (``inf``) unless ``required``."""
    if value is None:
        if required:
            raise MotionError(
                f"{name}: required ({unit}, a number or one per actuator A, B, C)"
                + (", or [limits] force in the manipulator file" if name == "force_limit" else "")
            )
        return np.full(3, math.inf)
    try:
        array = np.broadcast_to(np.asarray(value, dtype=float), (3,)).copy()
    except (TypeError, ValueError):
        raise MotionError(
            f"{name} = {show(value)}: expected a number or 3 numbers (A, B, C), {unit}"
        ) from None
    for j, item in enumerate(array):
        if not (math.isfinite(item) and item > 0.0):
            which = "" if np.ndim(value) == 0 else f"[{j}]"
            shown = value if np.ndim(value) == 0 else np.asarray(value).ravel()[j]
            raise MotionError(f"{name}{which} = {show(shown)}: must be a finite number > 0 {unit}")
    return array
