"""Exciting trajectories for identification: :func:`exciting_trajectory`.

A periodic motion of G, a finite Fourier series per axis (Swevers, Ganseman, Tukel, De
Schutter and Van Brussel, "Optimal robot excitation and identification", IEEE Trans.
Robotics and Automation 13(5), 1997),

    ``x(t) = x0 + sum_k alpha_k sin(k w t) - beta_k cos(k w t)``, ``w = 2 pi / T``,

that starts and ends at rest at the central pose (``x(0) = central``, and
``sum_k k alpha_k = 0``, ``sum_k k^2 beta_k = 0``: no velocity and no acceleration at
``t = 0``, hence at every multiple of ``T``), whose coefficients minimize the condition
number of the stacked regressor of the base parameters (column-scaled) over one period,
within the workspace, the joint limits, the legs' clearance (``collision.margin``, as
``upu3 solve`` holds it) when the file has ``[collision]``, and the speed and force limits
when given (Nelder-Mead on the
coefficients; a motion breaking a limit is no candidate).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..dynamics.api import inverse_dynamics
from ..dynamics.base_parameters import base_parameters
from ..dynamics.regressor import regressor
from ..errors import LimitError, MotionError, SingularPoseError, UnreachablePoseError, show
from ..model.manipulator import Manipulator
from ..motion.table import TableMotion
from .clearance import leg_clearance
from .path_limits import limit_vector

__all__ = ["ExcitingTrajectory", "base_condition", "exciting_trajectory"]

_REFUSED = (LimitError, MotionError, SingularPoseError, UnreachablePoseError)
_INFEASIBLE = 1e300


@dataclass(frozen=True)
class ExcitingTrajectory:
    """A designed excitation: ``motion`` (a table of G's position, velocity and
    acceleration over the duration), ``condition`` the condition number it reaches
    (over one period), ``period`` (s) and the coefficients ``alpha``, ``beta`` (m), (3, K)."""

    motion: TableMotion
    condition: float
    period: float
    alpha: np.ndarray
    beta: np.ndarray


def _series(central, alpha, beta, period, t):
    """Position, velocity, acceleration of the series at times ``t``; (N, 3) each."""
    k = np.arange(1, alpha.shape[1] + 1)
    w = 2.0 * math.pi / period
    angle = w * t[:, None] * k  # (N, K)
    s, c = np.sin(angle), np.cos(angle)
    x0 = central + beta.sum(1)
    position = x0 + s @ alpha.T - c @ beta.T
    velocity = (c * (w * k)) @ alpha.T + (s * (w * k)) @ beta.T
    acceleration = -(s * (w * k) ** 2) @ alpha.T + (c * (w * k) ** 2) @ beta.T
    return position, velocity, acceleration


def _coefficients(free: np.ndarray, harmonics: int):
    """The free coefficients completed so that the series starts at rest: (3, K) each."""
    k = np.arange(1, harmonics + 1)
    half = free.reshape(2, 3, harmonics - 1)
    alpha = np.concatenate([half[0], -(half[0] @ k[:-1])[:, None] / k[-1]], 1)
    beta = np.concatenate([half[1], -(half[1] @ k[:-1] ** 2)[:, None] / k[-1] ** 2], 1)
    return alpha, beta


def base_condition(manipulator, position, velocity, acceleration, base, *, engine="compiled"):
    """The condition number of the column-scaled regressor of the base parameters ``base``
    along the samples; raises as :func:`upu3.regressor` for a sample it refuses."""
    y, _ = regressor(manipulator, position, velocity, acceleration, engine=engine)
    w = y.reshape(-1, y.shape[2])[:, base.independent]
    norms = np.linalg.norm(w, axis=0)
    if np.any(norms == 0.0):
        return math.inf
    singular = np.linalg.svd(w / norms, compute_uv=False)
    return float(singular[0] / singular[-1]) if singular[-1] > 0.0 else math.inf


def exciting_trajectory(
    manipulator: Manipulator,
    *,
    duration: float,
    harmonics: int = 3,
    period: float | None = None,
    speed_limit: float | ArrayLike | None = None,
    force_limit: float | ArrayLike | None = None,
    rate: float = 200.0,
    iterations: int = 600,
    seed: int = 0,
    engine: str = "compiled",
) -> ExcitingTrajectory:
    """A periodic motion of G that excites the base parameters (see the module).

    Parameters
    ----------
    manipulator : Manipulator
        The mechanism (its geometry, limits and nominal parameters; with ``[collision]``
        the motion keeps ``collision.margin`` between the legs, m, as ``upu3 solve``
        holds it; the buckling margin of ``[structure]`` is not held here).
    duration : float
        Of the motion, s: a whole number of periods.
    harmonics : int
        Terms of the series per axis, >= 2.
    period : float, optional
        Of the series, s; default ``duration``.
    speed_limit : float or sequence of 3 floats, optional
        Largest slider speed ``|v32|`` allowed, m/s: one for every actuator, or A, B, C.
    force_limit : float or sequence of 3 floats, optional
        Largest actuator force ``|f|`` (nominal parameters) allowed, N, one or three
        (A, B, C); default the
        manipulator's ``limits.force`` (``[limits] force`` of its file, one per actuator)
        when it has one, else none.
    rate : float
        Samples of the table per second, Hz.
    iterations : int
        Of the optimizer (Nelder-Mead).
    seed : int
        Of the starting coefficients.
    engine : str
        ``"compiled"`` or ``"reference"``.

    Raises
    ------
    MotionError
        A bad option, or no exciting motion found within the limits.
    """
    from scipy.optimize import minimize

    period = duration if period is None else period
    for name, value in (("duration", duration), ("period", period), ("rate", rate)):
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not (math.isfinite(value) and value > 0.0)
        ):
            raise MotionError(f"{name} = {show(value)}: must be a finite number > 0 (s or Hz)")
    cycles = duration / period
    if abs(cycles - round(cycles)) > 1e-9 * max(cycles, 1.0) or round(cycles) < 1:
        raise MotionError(
            f"duration = {show(duration)} s: must be a whole number of periods "
            f"(period = {show(period)} s), so that the motion ends at rest at the central pose"
        )
    if isinstance(harmonics, bool) or not isinstance(harmonics, int) or not 2 <= harmonics <= 20:
        raise MotionError(f"harmonics = {show(harmonics)}: must be an integer from 2 to 20")
    if force_limit is None and manipulator.limits.force is not None:
        force_limit = manipulator.limits.force  # N, per actuator (checked)
    # One number for the three actuators or one each (A, B, C), as retime takes them.
    speed_limit = None if speed_limit is None else limit_vector("speed_limit", speed_limit, "m/s")
    force_limit = None if force_limit is None else limit_vector("force_limit", force_limit, "N")
    base = base_parameters(manipulator, engine=engine)
    central = manipulator.central_position
    t = np.linspace(0.0, period, 16 * harmonics + 1)[:-1]  # one period, rows of the stack
    size = 0.02 * manipulator.height

    def cost(free: np.ndarray) -> float:
        alpha, beta = _coefficients(free * size, harmonics)
        p, v, a = _series(central, alpha, beta, period, t)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")  # a pose near a singularity: no candidate
                if not _clear(manipulator, p):
                    return _INFEASIBLE
                if speed_limit is not None or force_limit is not None:
                    result = inverse_dynamics(manipulator, p, v, a, reactions=False, engine=engine)
                    if not _held(result, speed_limit, force_limit):
                        return _INFEASIBLE
                return base_condition(manipulator, p, v, a, base, engine=engine)
        except (*_REFUSED, Warning):
            return _INFEASIBLE

    rng = np.random.default_rng(seed)
    start = None
    for _ in range(40):  # a feasible start, smaller until it is
        guess = rng.normal(0.0, 1.0, 6 * (harmonics - 1))
        for shrink in (1.0, 0.5, 0.25, 0.1):
            if cost(guess * shrink) < _INFEASIBLE:
                start = guess * shrink
                break
        if start is not None:
            break
    if start is None:
        raise MotionError(
            "excite: no motion about the central pose stays within the workspace and the "
            "limits (loosen --speed-limit or --force-limit, or widen [limits] or "
            "collision.margin)"
        )
    best = minimize(
        lambda x: math.log(cost(x)), start, method="Nelder-Mead",
        options={"maxiter": iterations, "xatol": 1e-4, "fatol": 1e-6},
    )  # fmt: skip
    free = best.x if best.fun < math.log(cost(start)) else start
    times = np.arange(round(duration * rate) + 1) / rate
    for _ in range(60):  # the limits held at every row of the table, not only the stack's
        alpha, beta = _coefficients(free * size, harmonics)
        if _within(manipulator, *_series(central, alpha, beta, period, times),
                   speed_limit, force_limit, engine):  # fmt: skip
            break
        free = 0.97 * free  # a little smaller, until it is
    else:
        raise MotionError(
            "excite: the motion found breaks a limit between the optimizer's samples "
            "(raise --rate, or loosen --speed-limit or --force-limit)"
        )
    p, v, a = _series(central, alpha, beta, period, times)
    motion = TableMotion(times, p, v, a, source="upu3 excite")
    return ExcitingTrajectory(motion, cost(free), period, alpha, beta)


def _within(manipulator, p, v, a, speed_limit, force_limit, engine) -> bool:
    """Whether the samples stay within the workspace, the joint limits (no warning near a
    singularity), the legs' clearance ([collision]) and the speed and force limits."""
    if not _clear(manipulator, p):
        return False
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            result = inverse_dynamics(manipulator, p, v, a, reactions=False, engine=engine)
    except (*_REFUSED, Warning):
        return False
    return _held(result, speed_limit, force_limit)


def _clear(manipulator: Manipulator, position: np.ndarray) -> bool:
    """Whether every pair of legs keeps ``collision.margin`` (m) at the poses ``position``
    (N, 3), as ``upu3 solve`` requires it; True without ``[collision]``. Poses a leg cannot
    reach are the inverse kinematics' to refuse."""
    structure = manipulator.structure
    if structure is None or not structure.collision_given:
        return True
    clearance = leg_clearance(manipulator, position)
    return not bool(np.any(clearance < structure.collision_margin))


def _held(result, speed_limit, force_limit) -> bool:
    """Whether the solved samples keep the speed (m/s) and force (N) limits, (3,) each,
    one an actuator."""
    if speed_limit is not None and np.any(np.abs(result.joint_velocity[:, :, 2]) > speed_limit):
        return False
    return force_limit is None or not bool(np.any(np.abs(result.force) > force_limit))
