"""The statics of the platform's couples, shared by both methods: which part of a moment
on the platform the legs' constraint couples can carry, and what remains for an outside
agent (the orientation-holding moment).
"""

from __future__ import annotations

import numpy as np

from ..conditioning import FREE_TOLERANCE

# The platform's free rotations: the library's one definition (see its docstring).


def platform_couples(couples: np.ndarray, required: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split a moment on the platform into the legs' couples and an external remainder.

    Parameters
    ----------
    couples : ndarray, shape (N, 3, 3)
        Unit couple direction ``c_i`` of each leg, frame 0.
    required : ndarray, shape (N, 3)
        Moment the couples should supply, N m.

    Returns
    -------
    magnitude : ndarray, shape (N, 3)
        Least-norm ``mu`` with ``sum_i mu_i c_i`` the part of ``required`` in
        the span of the couples, N m (singular values that are zero to round-off,
        the free rotations of :func:`~upu3.conditioning.free_rotations`, left out).
    remainder : ndarray, shape (N, 3)
        The part of ``required`` normal to every couple, N m.
    """
    transpose = np.swapaxes(couples, -1, -2)  # columns c_i
    magnitude = np.einsum("nij,nj->ni", np.linalg.pinv(transpose, rcond=FREE_TOLERANCE), required)
    carried = np.einsum("nij,nj->ni", transpose, magnitude)
    return magnitude, required - carried
