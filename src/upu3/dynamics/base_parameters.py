"""The base parameters: the combinations of the parameters that the forces determine.

Some parameters never change the forces (a cylinder's mass sits on its fixed joint A2),
others only in fixed combinations (a piston's moments add to its cylinder's, which turns
with it). The columns of a regressor stacked over many random states show which: a QR
decomposition with column pivoting of the column-scaled stack ``W P = Q R`` gives its
rank ``r``; the first ``r`` pivoted columns are independent, and each other column is a
combination of them, ``W_d = W_i B``, so that ``W theta = W_i (theta_i + B theta_d)``:
the base parameters are ``theta_i + B theta_d`` (Gautier, "Numerical calculation of the
base inertial parameters of robots", J. Robotic Systems 8(4), 1991).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..conditioning import DEFAULT_LIMITS
from ..errors import LimitError, MotionError, SingularPoseError, UnreachablePoseError
from ..model.constants import Model, as_model
from ..model.manipulator import Manipulator
from .regressor import PARAMETER_NAMES, regressor

__all__ = ["BaseParameters", "base_parameters", "reduce"]

# A pivot of the scaled stack below this fraction of the first is a dependence.
RANK_TOLERANCE = 1e-8
# Coefficients of a combination below this are round-off, dropped from it.
COEFFICIENT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class BaseParameters:
    """The identifiable combinations of the parameters.

    Attributes
    ----------
    names : tuple of str
        Each base parameter written as the combination it is
        (``"inertia.cylinder[y2] + inertia.piston[x3]"``), coefficients in SI units.
    matrix : ndarray, shape (B, P)
        ``theta_base = matrix @ theta``.
    independent : ndarray of int, shape (B,)
        The parameter each base parameter is built on (its coefficient 1).
    identifiable : ndarray of bool, shape (P,)
        Whether a parameter alone is a base parameter (the forces determine it).
    """

    names: tuple[str, ...]
    matrix: np.ndarray
    independent: np.ndarray
    identifiable: np.ndarray

    @property
    def rank(self) -> int:
        """The number of base parameters."""
        return len(self.names)


def _combination(lead: int, terms: list[tuple[float, int]]) -> str:
    text = PARAMETER_NAMES[lead]
    for coefficient, k in terms:
        sign = "-" if coefficient < 0 else "+"
        size = abs(coefficient)
        factor = "" if abs(size - 1.0) < 1e-12 else f"{size:.6g} "
        text += f" {sign} {factor}{PARAMETER_NAMES[k]}"
    return text


def reduce(stacked: np.ndarray, *, tolerance: float = RANK_TOLERANCE) -> BaseParameters:
    """The base parameters of a stacked regressor ``stacked`` (M, P), by QR with column
    pivoting of its column-scaled copy (:mod:`scipy.linalg.qr`)."""
    from scipy.linalg import qr, solve_triangular

    w = np.asarray(stacked, dtype=float)
    p = w.shape[1]
    norms = np.linalg.norm(w, axis=0)
    scale = np.max(norms) if norms.size else 0.0
    present = np.flatnonzero(norms > tolerance * scale) if scale > 0.0 else np.array([], int)
    scaled = w[:, present] / norms[present]
    _, r, pivots = qr(scaled, mode="economic", pivoting=True)
    diagonal = np.abs(np.diag(r))
    rank = int(np.sum(diagonal > tolerance * diagonal[0])) if diagonal.size else 0
    independent = present[pivots[:rank]]
    dependent = present[pivots[rank:]]
    coupling = solve_triangular(r[:rank, :rank], r[:rank, rank:])  # scaled: W_d = W_i B
    coupling = coupling / norms[independent][:, None] * norms[dependent][None, :]
    coupling[np.abs(coupling) < COEFFICIENT_TOLERANCE] = 0.0
    order = np.argsort(independent)
    independent, coupling = independent[order], coupling[order]
    matrix = np.zeros((rank, p))
    matrix[np.arange(rank), independent] = 1.0
    matrix[:, dependent] = coupling
    names = tuple(
        _combination(
            int(lead),
            [(float(c), int(k)) for c, k in zip(coupling[row], dependent, strict=True) if c],
        )
        for row, lead in enumerate(independent)
    )
    identifiable = np.zeros(p, dtype=bool)
    alone = ~np.any(coupling != 0.0, axis=1) if dependent.size else np.ones(rank, dtype=bool)
    identifiable[independent[alone]] = True
    return BaseParameters(names, matrix, independent, identifiable)


def base_parameters(
    manipulator: Manipulator | Model,
    *,
    samples: int = 60,
    seed: int = 0,
    engine: str = "compiled",
) -> BaseParameters:
    """The base parameters of ``manipulator``'s geometry, from its regressor at
    ``samples`` random states near the central pose (positions within 2 % of the height,
    velocities about 0.3 m/s, accelerations about 3 m/s^2), stacked and reduced
    (:func:`reduce`).

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism (its geometry and gravity).
    samples : int
        Random states drawn (each gives three rows).
    seed : int
        Of the random states: the same seed, the same base parameters.
    engine : str
        ``"compiled"`` or ``"reference"``.
    """
    model = as_model(manipulator)
    rng = np.random.default_rng(seed)
    spread = 0.02 * model.height
    for _ in range(8):
        position = model.central_position + rng.uniform(-spread, spread, (samples, 3))
        velocity = rng.normal(0.0, 0.3, (samples, 3))
        acceleration = rng.normal(0.0, 3.0, (samples, 3))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                y, _ = regressor(
                    model, position, velocity, acceleration, allow_limits=True, engine=engine,
                    condition_limits=DEFAULT_LIMITS,
                )  # fmt: skip
        except (
            UnreachablePoseError,
            SingularPoseError,
            LimitError,
            MotionError,
        ):  # off the workspace: nearer the central pose
            spread /= 2.0
            continue
        return reduce(y.reshape(-1, y.shape[2]))
    raise MotionError(
        f"base_parameters: no random states near the central pose are reachable "
        f"(spread down to {spread:.3g} m)"
    )
