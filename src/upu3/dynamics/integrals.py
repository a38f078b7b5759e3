"""The integrals of the sizing over the samples' times: the exact integrals of Simpson's
parabolas through the samples (:func:`interpolant_integrals`), split at the zeros of the
power into the work delivered and absorbed (see :mod:`upu3.dynamics.sizing`)."""

from __future__ import annotations

import numpy as np

# Three-point Gauss-Legendre on [-1, 1]: exact for polynomials up to degree 5.
_GAUSS_NODES = np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)])
_GAUSS_WEIGHTS = np.array([5.0, 8.0, 5.0]) / 9.0


def _panels(time: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The interpolant's panels: the first of the three samples each parabola passes
    through, and the interval ``[start, end]`` (sample indices) it covers."""
    n = len(time)
    first = np.arange(0, n - 2, 2)
    start, end = first, first + 2
    if n % 2 == 0:  # the last interval, on the parabola through the last three samples
        first = np.append(first, n - 3)
        start, end = np.append(start, n - 2), np.append(end, n - 1)
    return first, start, end


def interpolant_integrals(
    time: np.ndarray, signal: np.ndarray, other: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``int max(q, 0)``, ``int min(q, 0)`` of the interpolant ``q`` of ``signal`` and
    ``int r^2`` of the interpolant ``r`` of ``other`` (both (N, k)), over ``time`` (N,)."""
    if len(time) == 2:  # one straight line
        c0s, c1s = signal[:1], (signal[1:] - signal[:1]) / (time[1] - time[0])
        c0r, c1r = other[:1], (other[1:] - other[:1]) / (time[1] - time[0])
        c2s, c2r = np.zeros_like(c0s), np.zeros_like(c0r)
        low, high = np.zeros(1), np.array([time[1] - time[0]])
    else:
        first, start, end = _panels(time)
        t0, t1, t2 = time[first], time[first + 1], time[first + 2]
        low, high = time[start] - t0, time[end] - t0  # in s = t - t0
        c0s, c1s, c2s = _parabola(t0, t1, t2, signal[first], signal[first + 1], signal[first + 2])
        c0r, c1r, c2r = _parabola(t0, t1, t2, other[first], other[first + 1], other[first + 2])
    low, high = low[:, None], high[:, None]
    positive, negative = _signed_parts(c0s, c1s, c2s, low, high)
    half, middle = (high - low) / 2, (high + low) / 2
    square = 0.0
    for node, weight in zip(_GAUSS_NODES, _GAUSS_WEIGHTS, strict=True):
        s = middle + half * node
        square = square + weight * half * (c0r + c1r * s + c2r * s * s) ** 2
    return positive.sum(axis=0), negative.sum(axis=0), np.sum(square, axis=0)


def _parabola(t0, t1, t2, y0, y1, y2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``c0 + c1 s + c2 s^2``, ``s = t - t0``, through the three samples (Newton's
    divided differences); times (M,), values (M, k)."""
    h0, h1 = (t1 - t0)[:, None], (t2 - t1)[:, None]
    d01, d12 = (y1 - y0) / h0, (y2 - y1) / h1
    c2 = (d12 - d01) / (h0 + h1)
    return y0, d01 - c2 * h0, c2


def _signed_parts(c0, c1, c2, low, high) -> tuple[np.ndarray, np.ndarray]:
    """Integrals over ``[low, high]`` of the positive and of the negative part of each
    ``c0 + c1 s + c2 s^2``: split at its zeros inside the interval, where it keeps one
    sign on each piece."""
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(c1 * c1 - 4.0 * c2 * c0)  # NaN: no real zero
        q = -0.5 * (c1 + np.copysign(root, c1))  # the stable form of the two roots
        quadratic = c2 != 0
        first = np.where(quadratic, q / c2, -c0 / c1)
        second = np.where(quadratic, c0 / q, np.nan)
    zeros = np.stack([first, second], axis=-1)
    inside = np.isfinite(zeros) & (zeros > low[..., None]) & (zeros < high[..., None])
    zeros = np.sort(np.where(inside, zeros, high[..., None]), axis=-1)
    start = np.broadcast_to(low, c0.shape)[..., None]
    end = np.broadcast_to(high, c0.shape)[..., None]
    cuts = np.concatenate([start, zeros, end], axis=-1)
    a, b, c = c0[..., None], c1[..., None], c2[..., None]
    antiderivative = cuts * (a + cuts * (b / 2 + cuts * c / 3))
    pieces = np.diff(antiderivative, axis=-1)
    return np.sum(np.maximum(pieces, 0.0), axis=-1), np.sum(np.minimum(pieces, 0.0), axis=-1)
