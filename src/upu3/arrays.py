"""Batch-first arrays: validation of samples of shape (N, 3) and of times (N,)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .errors import MotionError, show


def as_samples(array: np.ndarray, name: str) -> np.ndarray:
    """Validate an array of samples of shape (N, 3) (a single (3,) becomes (1, 3))."""
    value = np.asarray(array, dtype=float)
    if value.ndim == 1:
        value = value[None, :]
    if value.ndim != 2 or value.shape[1] != 3 or value.shape[0] == 0:
        raise MotionError(f"{name}: expected shape (N, 3) with N >= 1, got {np.shape(array)}")
    finite = np.isfinite(value)
    if not finite.all():
        i, j = np.argwhere(~finite)[0]
        raise MotionError(f"{name}[{i}, {j}] = {show(value[i, j])}: must be finite")
    return value


def as_times(times: ArrayLike, name: str = "times") -> np.ndarray:
    """Validate a time array: 1-D (a scalar becomes shape (1,)), finite; returns float64."""
    array = np.atleast_1d(np.asarray(times, dtype=float))
    if array.ndim != 1:
        raise MotionError(f"{name}: expected a 1-D array of times, got shape {array.shape}")
    if array.size == 0:
        raise MotionError(f"{name}: expected at least one time, got none")
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise MotionError(f"{name}[{bad[0]}] = {show(array[bad[0]])}: times must be finite")
    return array
