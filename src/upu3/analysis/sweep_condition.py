"""The actuation condition number of every sample of many designs, compiled: the metric
``worst_condition`` of a sweep.

:func:`leg_condition` is :func:`~upu3.conditioning.actuation_condition` of the unit legs
``A1A4`` written out component by component (``||E||_F ||adj E||_F / |det E|``, with
``||E||_F`` from the unit rows, the adjugate's columns ``u_j x u_k`` and
``det E = u_0 . (u_1 x u_2)``), in one compiled loop over the (D, S) samples instead of
some eighty NumPy passes over (D, S) temporaries; each number is computed by the same
operations in the same order as the NumPy expression it replaces, so the results are
the same to the last bit (``tests/sweep/test_condition.py``). numba is imported on the
first call and the machine code cached, as the kernel's.
"""

from __future__ import annotations

import math
import threading

import numpy as np

_compiled: dict[str, object] = {}
_lock = threading.Lock()


def _conditions(position, reach, out):
    """``out[d, s]``: the condition number at sample ``s`` of design ``d``, from G's
    positions (D, S, 3) and ``reach = A4 - G - A1`` (D, 3 legs, 3); inf where singular."""
    designs, samples = out.shape
    unit = np.empty((3, 3))
    for d in range(designs):
        for s in range(samples):
            for leg in range(3):
                x = position[d, s, 0] + reach[d, leg, 0]
                y = position[d, s, 1] + reach[d, leg, 1]
                z = position[d, s, 2] + reach[d, leg, 2]
                length = math.sqrt(x * x + y * y + z * z)
                unit[leg, 0], unit[leg, 1], unit[leg, 2] = x / length, y / length, z / length
            adjugate2 = 0.0
            determinant = 0.0
            for j, k in ((1, 2), (2, 0), (0, 1)):  # the columns u_j x u_k
                c0 = unit[j, 1] * unit[k, 2] - unit[j, 2] * unit[k, 1]
                c1 = unit[j, 2] * unit[k, 0] - unit[j, 0] * unit[k, 2]
                c2 = unit[j, 0] * unit[k, 1] - unit[j, 1] * unit[k, 0]
                adjugate2 += c0 * c0 + c1 * c1 + c2 * c2
                if j == 1:  # det E = u_0 . (u_1 x u_2)
                    determinant = 0.0 + unit[0, 0] * c0 + unit[0, 1] * c1 + unit[0, 2] * c2
            norm2 = 0.0
            for leg in range(3):
                for k in range(3):
                    norm2 += unit[leg, k] * unit[leg, k]
            condition = math.sqrt(norm2) * math.sqrt(adjugate2) / abs(determinant)
            out[d, s] = condition if math.isfinite(condition) else math.inf


def leg_condition(
    position: np.ndarray, base_joints: np.ndarray, platform_offsets: np.ndarray
) -> np.ndarray:
    """Actuation condition number at each sample of D designs, shape (D, S), from the
    positions of G (D, S, 3), m, and each design's joints ``A1`` and ``A4 - G``
    (D, 3, 3), m; inf where the legs are singular."""
    if not _compiled:
        with _lock:
            if not _compiled:
                import numba

                options = {"cache": True, "nogil": True, "fastmath": False}
                _compiled["loop"] = numba.njit(error_model="numpy", **options)(_conditions)
    position = np.ascontiguousarray(position, dtype=float)
    reach = np.ascontiguousarray(platform_offsets - base_joints, dtype=float)
    out = np.empty(position.shape[:2])
    _compiled["loop"](position, reach, out)
    return out
