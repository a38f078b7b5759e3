"""The virtual velocities of eq. (8): one virtual motion per actuator, from eq. (5)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SingularPoseError, at_sample
from .inverse import sample_text


def actuation_jacobian(q_inverse: np.ndarray) -> np.ndarray:
    """Matrix mapping the velocity of G to the slider velocities: row i is the third row
    of ``[Q_i]^-1`` (the unit vector of leg i); shape (N, 3, 3)."""
    return q_inverse[..., 2, :]


@dataclass(frozen=True)
class VirtualVelocities:
    """The three virtual motions of eq. (8), one per actuator.

    Attributes
    ----------
    platform : ndarray, shape (N, 3, 3)
        ``[sample, motion a/b/c, component]``: virtual velocity of G, m/s per (m/s of slider).
    joint : ndarray, shape (N, 3, 3, 3)
        ``[sample, motion, leg, joint]``: virtual ``(omega10, omega21, v32)`` of every leg;
        ``joint[:, a, i, 2]`` is 1 for ``i == a`` and 0 otherwise (eq. 8).
    """

    platform: np.ndarray
    joint: np.ndarray


def virtual_message(i: int, time: np.ndarray | None) -> str:
    """The error about sample ``i``, whose actuation matrix (eq. 8) cannot be inverted:
    the words of :class:`~upu3.errors.SingularPoseError` from :func:`virtual_velocities`."""
    return f"{sample_text(i, time)}: parallel singularity, the actuation matrix cannot be inverted"


def virtual_velocities(q_inverse: np.ndarray, time: np.ndarray | None = None) -> VirtualVelocities:
    """Virtual velocities of eq. (8), from the connectivity conditions (5).

    The pose's distance from a parallel singularity is checked once, by
    :func:`inverse_kinematics` against the caller's :class:`ConditionLimits`
    (:func:`actuation_condition`); here only an actuation matrix that cannot be
    inverted at all is refused.

    Parameters
    ----------
    q_inverse : ndarray, shape (N, 3, 3, 3)
        ``[Q_i]^-1``.
    time : ndarray, shape (N,), optional
        Times of the samples, s, for the error message.

    Raises
    ------
    SingularPoseError
        If the actuation matrix is exactly singular (possible only when the
        limits allow any condition number).
    """
    jacobian = actuation_jacobian(q_inverse)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        try:
            inverse = np.linalg.inv(jacobian)
        except np.linalg.LinAlgError:
            inverse = np.full_like(jacobian, np.nan)
    bad = ~np.all(np.isfinite(inverse), axis=(-2, -1))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise SingularPoseError(
            virtual_message(i, time), parameter="position", **at_sample(i, time)
        )
    # Column a of J^-1 is the velocity of G when slider a moves at unit speed alone.
    platform = np.swapaxes(inverse, -1, -2)  # [sample, motion, component]
    joint = np.einsum("nlij,naj->nali", q_inverse, platform)  # eq. (5) for each motion
    return VirtualVelocities(platform=platform, joint=joint)
