"""Rotations and small vector algebra of the paper's frames, written once.

Rotation matrices are the paper's passive ones (eq. 3): ``rot(z, a)`` maps components
in a frame to components in the frame turned by ``a`` about z. Every function works on
batches: the leading axes of its arguments are sample (and leg) axes.
"""

from __future__ import annotations

import numpy as np


def rot_x(angle: np.ndarray | float) -> np.ndarray:
    """Passive rotation about x, ``rot(x, a)`` of eq. (3); shape ``angle.shape + (3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack(
        [
            np.stack([one, zero, zero], -1),
            np.stack([zero, c, s], -1),
            np.stack([zero, -s, c], -1),
        ],
        -2,
    )


def rot_y(angle: np.ndarray | float) -> np.ndarray:
    """Passive rotation about y, ``rot(y, a)`` of eq. (3); shape ``angle.shape + (3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack(
        [
            np.stack([c, zero, -s], -1),
            np.stack([zero, one, zero], -1),
            np.stack([s, zero, c], -1),
        ],
        -2,
    )


def rot_z(angle: np.ndarray | float) -> np.ndarray:
    """Passive rotation about z, ``rot(z, a)`` of eq. (3); shape ``angle.shape + (3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack(
        [
            np.stack([c, s, zero], -1),
            np.stack([-s, c, zero], -1),
            np.stack([zero, zero, one], -1),
        ],
        -2,
    )


U1 = np.array([1.0, 0.0, 0.0])


U3 = np.array([0.0, 0.0, 1.0])


P32 = rot_y(np.pi / 2.0)  # p32 = theta_2 = rot(y, pi/2), eq. (2)-(3)


Z0 = np.array([0.0, 0.0, 1.0])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` over the last axis (length 3), the leading axes broadcast: ``np.cross``'s
    arithmetic, the same products and differences in the same order (so the same bits),
    without its axis bookkeeping, which costs several times the arithmetic on the few
    samples of a forward-dynamics step."""
    a, b = np.asarray(a), np.asarray(b)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    first = a1 * b2 - a2 * b1
    out = np.empty(first.shape + (3,), first.dtype)
    out[..., 0] = first
    np.subtract(a2 * b0, a0 * b2, out=out[..., 1])
    np.subtract(a0 * b1, a1 * b0, out=out[..., 2])
    return out


def cross_u3(v: np.ndarray) -> np.ndarray:
    """``u3~ v``: the skew matrix of ``u3`` applied to ``v`` (last axis)."""
    return np.stack([-v[..., 1], v[..., 0], np.zeros_like(v[..., 0])], -1)


def apply(matrix: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``matrix @ vector`` over the leading (batch) axes: ``p v``."""
    return np.einsum("...ij,...j->...i", matrix, vector)


def apply_transpose(matrix: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``matrix^T @ vector`` over the leading (batch) axes: ``p^T v``."""
    return np.einsum("...ji,...j->...i", matrix, vector)


def rotate_about(axis: np.ndarray, angle: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Rodrigues' rotation of ``vectors`` (N, ..., 3) by ``angle`` (N,) about the unit
    ``axis`` (3,): ``v cos + (a x v) sin + a (a . v)(1 - cos)``."""
    shape = (-1,) + (1,) * (vectors.ndim - 1)
    c, s = np.cos(angle).reshape(shape), np.sin(angle).reshape(shape)
    along = np.einsum("...j,j->...", vectors, axis)[..., None] * axis
    return vectors * c + cross(axis, vectors) * s + along * (1.0 - c)
