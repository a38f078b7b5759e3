"""Smoothing and differentiating a recorded run: a zero-phase low-pass filter and
five-point central differences.

The filter is a 4th-order Butterworth run forwards and backwards
(:func:`scipy.signal.sosfiltfilt`): no phase lag, so positions, their derivatives and the
forces filtered alike stay in step (the "parallel filtering" of identification: Gautier,
"Dynamic identification of robots with power model", ICRA 1997). Near both ends the
filter has not settled; those samples, as many as its impulse response takes to fall
below 1e-9 of its sum (:func:`settling`), are left out.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["FILTER_ORDER", "differentiate", "low_pass", "settling"]

FILTER_ORDER = 4
_SETTLED = 1e-9  # the impulse response's tail, as a fraction of its sum, at the kept samples


def _sections(rate: float, cutoff: float):
    from scipy.signal import butter

    return butter(FILTER_ORDER, cutoff, btype="low", fs=rate, output="sos")


def settling(rate: float, cutoff: float) -> int:
    """Samples at each end left out: where the filter's impulse response (at ``rate`` Hz,
    ``cutoff`` Hz) has a tail beyond 1e-9 of its sum, and the two the differences need."""
    from scipy.signal import sosfilt

    length = int(math.ceil(40.0 * rate / cutoff)) + 10
    impulse = np.zeros(length)
    impulse[0] = 1.0
    response = np.abs(sosfilt(_sections(rate, cutoff), impulse))
    tail = np.cumsum(response[::-1])[::-1] / np.sum(response)
    return int(np.argmax(tail < _SETTLED)) + 2


def low_pass(times: np.ndarray, values: np.ndarray, cutoff: float) -> tuple[np.ndarray, slice]:
    """``values`` (N, k) sampled uniformly at ``times`` (s), low-passed at ``cutoff`` Hz
    with no phase lag; and the slice of the samples where the filter has settled."""
    from scipy.signal import sosfiltfilt

    rate = (len(times) - 1) / (times[-1] - times[0])
    edge = settling(rate, cutoff)
    smooth = sosfiltfilt(_sections(rate, cutoff), np.asarray(values, dtype=float), axis=0)
    return smooth, slice(edge, len(times) - edge)


def differentiate(times: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives of ``values`` (N, k) sampled uniformly at ``times``, by
    five-point central differences (errors ``h^4 f^(5) / 30`` and ``h^4 f^(6) / 90``); the
    two samples at each end, which :func:`low_pass` leaves out, by lower-order ones."""
    h = (times[-1] - times[0]) / (len(times) - 1)
    f = np.asarray(values, dtype=float)
    first = np.gradient(f, h, axis=0, edge_order=2)
    second = np.gradient(first, h, axis=0, edge_order=2)
    if len(f) >= 5:
        m2, m1, p1, p2 = f[:-4], f[1:-3], f[3:-1], f[4:]
        centre = f[2:-2]
        first[2:-2] = (m2 - 8.0 * m1 + 8.0 * p1 - p2) / (12.0 * h)
        second[2:-2] = (-m2 + 16.0 * m1 - 30.0 * centre + 16.0 * p1 - p2) / (12.0 * h * h)
    return first, second
