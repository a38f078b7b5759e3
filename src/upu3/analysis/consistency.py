"""The identified parameters made physical: the vector nearest the nominal one with the
base parameters found, and physically consistent (:func:`consistent_parameters`).

Physical consistency: masses > 0, centres of mass on their bodies, principal moments
about each centre of mass > 0 with the triangle inequality, friction >= 0 (the conditions
of Sousa and Cortesao, "Physical feasibility of robot base inertial parameter
identification", Int. J. Robotics Research 33(6), 2014, for bodies on an axis). Solved by
SLSQP (:func:`scipy.optimize.minimize`).
"""

from __future__ import annotations

import numpy as np

from ..dynamics.base_parameters import BaseParameters
from ..dynamics.regressor import RIGID
from ..errors import MotionError, show

__all__ = ["consistent_parameters", "nearest_parameters"]


def _scales(nominal: np.ndarray) -> np.ndarray:
    """Each parameter's scale for "closest to the nominal": its nominal magnitude, or for
    a zero (friction absent) the unit."""
    return np.where(np.abs(nominal) > 0.0, np.abs(nominal), 1.0)


def nearest_parameters(
    nominal: np.ndarray, base: BaseParameters, base_values: np.ndarray
) -> np.ndarray:
    """The parameters closest to ``nominal`` (relative to it) whose base parameters are
    ``base_values``: ``nominal + D (K D)^+ (base_values - K nominal)``."""
    d = _scales(nominal)
    k = base.matrix
    step = np.linalg.pinv(k * d) @ (base_values - k @ nominal)
    return nominal + d * step


# Margins of physical consistency, relative to the nominal values: a mass at least 1e-6 of
# its nominal one, moments about a centre of mass at least 1e-6 of the nominal largest.
_MARGIN = 1e-6


def _physical_rows(theta: np.ndarray, nominal: np.ndarray, l2: float, l3: float) -> np.ndarray:
    """Each physical condition on ``theta`` as a number >= 0: masses > 0, centres of mass
    on their bodies, moments about the centres of mass > 0 and the triangle inequality,
    friction >= 0 (margins :data:`_MARGIN` of the nominal values)."""
    rows = []
    for first, length, axis in ((0, l2, 0), (5, l3, 2)):
        m, mc, j = theta[first], theta[first + 1], theta[first + 2 : first + 5]
        least_mass = _MARGIN * abs(nominal[first])
        least_moment = _MARGIN * float(np.max(np.abs(nominal[first + 2 : first + 5])))
        least_moment_arm = _MARGIN * abs(nominal[first + 1])
        rows += [m - least_mass, mc - least_moment_arm, m * length - mc - least_moment_arm]
        shift = mc * mc / max(m, least_mass)
        a, b, c = (j[k] - (shift if k != axis else 0.0) for k in range(3))
        rows += [a - least_moment, b - least_moment, c - least_moment]
        rows += [b + c - a - least_moment, a + c - b - least_moment, a + b - c - least_moment]
    rows.append(theta[10] - _MARGIN * abs(nominal[10]))
    rows += list(theta[RIGID:])
    return np.array(rows)


def _null_space(matrix: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the null space of ``matrix`` (P, P - rank)."""
    _, singular, vt = np.linalg.svd(matrix)
    rank = int(np.sum(singular > 1e-12 * singular[0]))
    return vt[rank:].T


def consistent_parameters(manipulator, nominal, base, base_values, normal, start):
    """Physically consistent parameters (SLSQP, :func:`scipy.optimize.minimize`): the
    closest to ``nominal`` (scaled by it) that reproduce the base parameters
    ``base_values``, moving ``start`` in the null space of the base parameters; when none
    does, the least squares of the forces (their normal matrix ``normal`` in the base
    parameters) constrained to physical parameters, with a small pull towards the
    nominal ones for what the data leave free. Returns the parameters and whether the
    base parameters had to change."""
    from scipy.optimize import minimize

    d = _scales(nominal)
    l2, l3 = manipulator.cylinder_length, manipulator.piston_length
    free = _null_space(base.matrix * d)  # scaled directions that keep the base parameters
    offset = (start - nominal) / d

    def physical_in_null(z):
        return _physical_rows(nominal + d * (offset + free @ z), nominal, l2, l3)

    if free.shape[1]:
        result = minimize(
            lambda z: float((offset + free @ z) @ (offset + free @ z)),
            np.zeros(free.shape[1]),
            method="SLSQP", constraints=[{"type": "ineq", "fun": physical_in_null}],
            options={"maxiter": 300, "ftol": 1e-14},
        )  # fmt: skip
        if np.all(physical_in_null(result.x) >= -1e-12):
            return _no_negative_friction(nominal + d * (offset + free @ result.x)), False
    k = base.matrix
    scale = float(base_values @ normal @ base_values) or 1.0

    def objective(x):
        e = k @ (nominal + d * x) - base_values
        return float(e @ normal @ e) / scale + 1e-8 * float(x @ x)

    def gradient(x):
        e = k @ (nominal + d * x) - base_values
        return 2.0 * d * (k.T @ (normal @ e)) / scale + 2e-8 * x

    def physical(x):
        return _physical_rows(nominal + d * x, nominal, l2, l3)

    result = minimize(
        objective, np.zeros(len(nominal)), jac=gradient, method="SLSQP",
        constraints=[{"type": "ineq", "fun": physical}],
        options={"maxiter": 200, "ftol": 1e-12},
    )  # fmt: skip
    if np.any(physical(result.x) < -1e-12):
        raise MotionError(
            "identify: no physically consistent parameters found near the least squares "
            f"solution {show(start)}"
        )
    return _no_negative_friction(nominal + d * result.x), True


def _no_negative_friction(theta: np.ndarray) -> np.ndarray:
    """``theta`` with the optimizer's round-off below a zero friction (>= -1e-12, within
    its constraint's tolerance) set to the zero it stands for."""
    theta = theta.copy()
    friction = theta[RIGID:]
    friction[(friction < 0.0) & (friction >= -1e-12)] = 0.0
    return theta
