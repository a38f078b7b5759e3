"""The checks of a recorded run before identification, and of its excitation: each
refusal one line naming the input, its value and the rule it broke."""

from __future__ import annotations

import math

import numpy as np

from ..dynamics.base_parameters import RANK_TOLERANCE, BaseParameters
from ..errors import MotionError, show
from .signals import settling

__all__ = ["MINIMUM_SAMPLES", "checked_run", "not_excited"]

# Samples a run must keep after the filter's ends are left out.
MINIMUM_SAMPLES = 20
# Sample intervals may differ from their mean by this fraction (times printed rounded).
UNIFORM = 1e-6


def _samples(name: str, values, n: int) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.shape != (n, 3):
        raise MotionError(f"{name}: shape {array.shape}, expected ({n}, 3), one row a sample")
    bad = np.flatnonzero(~np.all(np.isfinite(array), axis=1))
    if bad.size:
        i = int(bad[0])
        raise MotionError(f"{name}[{i}] = {show(array[i])}: not finite (sample {i + 1})")
    return array


def checked_run(times, forces, sliders, positions, velocities, accelerations, cutoff):
    """The run's arrays checked: ``(times, forces, (sliders, positions, velocities,
    accelerations))``."""
    t = np.asarray(times, dtype=float)
    if t.ndim != 1:
        raise MotionError(f"times: shape {t.shape}, expected (N,)")
    if not np.all(np.isfinite(t)):
        i = int(np.flatnonzero(~np.isfinite(t))[0])
        raise MotionError(f"times[{i}] = {show(t[i])}: not finite")
    n = len(t)
    if n < MINIMUM_SAMPLES:
        raise MotionError(
            f"times: {n} samples; a run needs at least {MINIMUM_SAMPLES} (better, some seconds "
            "of motion)"
        )
    steps = np.diff(t)
    if np.any(steps <= 0.0):
        i = int(np.flatnonzero(steps <= 0.0)[0])
        raise MotionError(
            f"times[{i + 1}] = {show(t[i + 1])} after times[{i}] = {show(t[i])}: the times "
            "must increase (sort the run by t)"
        )
    step = (t[-1] - t[0]) / (n - 1)
    uneven = float(np.max(np.abs(steps - step)))
    derivatives = positions is not None and velocities is not None and accelerations is not None
    if uneven > UNIFORM * step and not derivatives:  # the filter's need
        raise MotionError(
            f"times: intervals from {show(steps.min())} to {show(steps.max())} s; the filter "
            "needs uniform sampling (resample the run at a constant rate)"
        )
    f = _samples("forces", forces, n)
    if (sliders is None) == (positions is None):
        raise MotionError("identify: give the motion as sliders or as positions (one of them)")
    if (velocities is None) != (accelerations is None) or (
        sliders is not None and velocities is not None
    ):
        raise MotionError(
            "identify: velocities and accelerations go together, with positions (both or "
            "neither; without them the positions are filtered and differentiated)"
        )
    motion = [
        None if values is None else _samples(name, values, n)
        for name, values in (
            ("sliders", sliders), ("positions", positions), ("velocities", velocities),
            ("accelerations", accelerations),
        )
    ]  # fmt: skip
    if not derivatives:
        rate = 1.0 / step
        if (
            isinstance(cutoff, bool)
            or not isinstance(cutoff, int | float)
            or not (math.isfinite(cutoff) and 0.0 < cutoff < rate / 2.0)
        ):
            raise MotionError(
                f"cutoff = {show(cutoff)}: must be > 0 and below half the sampling rate, "
                f"{rate / 2.0:.6g} Hz"
            )
        edge = settling(rate, float(cutoff))
        if n - 2 * edge < MINIMUM_SAMPLES:
            raise MotionError(
                f"times: {n} samples over {show(t[-1] - t[0])} s; the filter at cutoff "
                f"{show(cutoff)} Hz leaves out {edge} samples at each end to settle, which "
                f"leaves fewer than {MINIMUM_SAMPLES}: record at least "
                f"{(2 * edge + MINIMUM_SAMPLES) * step:.3g} s, or raise the cutoff"
            )
    return t, f, motion


def not_excited(base: BaseParameters, columns: np.ndarray, norms: np.ndarray, samples: int):
    """Refuse a motion whose regressor ``columns`` (of the base parameters, column norms
    ``norms``) has a rank below the base parameters' count, naming the rank and what the
    motion leaves unexcited."""
    from scipy.linalg import qr

    largest = float(np.max(norms)) if norms.size else 0.0
    dead = norms <= RANK_TOLERANCE * largest if largest > 0.0 else np.ones(len(norms), bool)
    rank = 0
    alive = np.flatnonzero(~dead)
    if alive.size:  # the columns that move: which of them the motion tells apart
        _, r, pivots = qr(columns[:, alive] / norms[alive], mode="economic", pivoting=True)
        diagonal = np.abs(np.diag(r))
        rank = int(np.sum(diagonal > RANK_TOLERANCE * diagonal[0]))
        dead[alive[pivots[rank:]]] = True
    if rank == base.rank:
        return
    names = [base.names[k] for k in np.flatnonzero(dead)]
    shown = "; ".join(names[:4]) + (f"; ... ({len(names)} in all)" if len(names) > 4 else "")
    raise MotionError(
        f"identify: the motion excites too little: the regressor of its {samples} samples has "
        f"rank {rank} for {base.rank} base parameters (not excited: {shown}); a motion at rest "
        "or along one direction cannot identify them: record an exciting trajectory "
        "(upu3 excite)"
    )
