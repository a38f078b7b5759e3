"""The samples of a computation, checked: (N, 3) float64 arrays of matching shapes, the
times (N,), with the messages of :func:`upu3.inverse_dynamics`; arrays the compiled
kernel can take as they are pass unchanged (it scans them for non-finite values itself).
"""

from __future__ import annotations

import numpy as np

from ..arrays import as_samples, as_times
from ..errors import MotionError


def checked_samples(array, name: str) -> np.ndarray:
    """(N, 3) float64 C-contiguous samples; arrays that already are pass unchanged (their
    finiteness is checked by the kernel)."""
    fast = _kernel_ready(array)
    return fast if fast is not None else np.ascontiguousarray(as_samples(array, name))


FLOAT64 = np.dtype(np.float64)


def _kernel_ready(array) -> np.ndarray | None:
    """``array`` as (N, 3) when it is float64 C-contiguous of shape (N, 3) or (3,), else
    None. (Every call of inverse dynamics asks it three times: the native float64 dtype is
    matched by identity first, the flags read once.)"""
    if type(array) is np.ndarray:
        dtype = array.dtype
        if (dtype is FLOAT64 or dtype == FLOAT64) and array.flags.c_contiguous:
            shape = array.shape
            if len(shape) == 2 and shape[1] == 3 and shape[0] > 0:
                return array
            if shape == (3,):
                return array.reshape(1, 3)
    return None


def kernel_ready_samples(position, velocity, acceleration):
    """``(position, velocity, acceleration)`` as (N, 3) arrays when the three are float64,
    C-contiguous, of one shape (N, 3) or (3,); else None. :func:`_kernel_ready` of the
    three in one call (inverse dynamics asks twice a call; a Python call costs a tenth of
    a microsecond)."""
    ndarray = np.ndarray
    if type(position) is not ndarray or type(velocity) is not ndarray:
        return None
    if type(acceleration) is not ndarray:
        return None
    shape = position.shape
    if velocity.shape != shape or acceleration.shape != shape:
        return None
    for array in (position, velocity, acceleration):
        dtype = array.dtype
        if not ((dtype is FLOAT64 or dtype == FLOAT64) and array.flags.c_contiguous):
            return None
    if len(shape) == 2 and shape[1] == 3 and shape[0] > 0:
        return position, velocity, acceleration
    if shape == (3,):
        return position.reshape(1, 3), velocity.reshape(1, 3), acceleration.reshape(1, 3)
    return None


def checked_batch(position, velocity, acceleration, time):
    """The samples as checked arrays, whole (shapes, finite values, then the times), with
    the messages of :func:`upu3.inverse_dynamics`."""
    position = as_samples(position, "position")
    velocity = as_samples(velocity, "velocity")
    acceleration = as_samples(acceleration, "acceleration")
    n = position.shape[0]
    for name, array in (("velocity", velocity), ("acceleration", acceleration)):
        if array.shape != (n, 3):
            raise MotionError(f"{name}: shape {array.shape} does not match position shape ({n}, 3)")
    if time is not None:
        time = as_times(time, "time")
        if time.shape != (n,):
            raise MotionError(f"time: shape {time.shape} does not match position shape ({n}, 3)")
    return position, velocity, acceleration, time


def kernel_batch(position, velocity, acceleration, time):
    """:func:`checked_batch` for the kernel: float64 C-contiguous samples of matching
    shapes pass as they are, their finiteness left to the kernel's own scan (which the
    threads share); anything else goes through :func:`checked_batch`, so that a fault is
    named as it names it."""
    ready = kernel_ready_samples(position, velocity, acceleration)
    if ready is None:
        return checked_batch(position, velocity, acceleration, time)
    p, v, a = ready
    if time is not None:
        try:
            times = as_times(time, "time")
        except MotionError:
            times = None
        if times is None or times.shape != (p.shape[0],):
            return checked_batch(position, velocity, acceleration, time)  # raises
        time = times
    return p, v, a, time


def matching_count(position, velocity, acceleration) -> int:
    n = position.shape[0]
    for name, array in (("velocity", velocity), ("acceleration", acceleration)):
        if array.shape[0] != n:
            for other, values in (
                ("position", position), ("velocity", velocity), ("acceleration", acceleration)
            ):  # fmt: skip
                as_samples(values, other)  # a non-finite value is reported first
            raise MotionError(f"{name}: shape {array.shape} does not match position shape ({n}, 3)")
    return n
