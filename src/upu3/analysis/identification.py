"""Identification of the dynamic parameters from a recorded run: :func:`identify`.

The forces are linear in the parameters (:func:`upu3.regressor`), so the measured forces
along a measured motion give them by least squares (Khalil and Dombre, *Modeling,
Identification and Control of Robots*, 2002, chapter 12; Gautier, "Dynamic
identification of robots with power model", ICRA 1997). Step by step:

1. The motion: the slider positions (or G's) smoothed and differentiated by a zero-phase
   low-pass filter (a Butterworth filter run forwards and backwards,
   :func:`scipy.signal.sosfiltfilt`, and five-point central differences), G from the
   sliders by the forward kinematics. The samples at both ends
   where the filter has not settled are left out. G's position with its velocities and
   accelerations given is used as it is. The forces are taken as measured: their noise,
   independent of the motion, leaves the least squares unbiased, where a filter would
   smear the jumps of Coulomb friction.
2. The base parameters (:func:`upu3.base_parameters`) by least squares on the stacked
   regressor's independent columns: their values, standard deviations
   ``sigma^2 (W^T W)^-1`` with ``sigma^2`` the residual's variance, the condition number
   of the column-scaled regressor.
3. The full vector closest to the nominal one (scaled by it) that reproduces them: what
   the data cannot identify keeps its nominal value.
4. Physical consistency: masses > 0, centres of mass on their bodies, moments about each
   centre of mass > 0 with the triangle inequality; when the plain solution breaks one, a
   least squares constrained to them (:func:`scipy.optimize.minimize`, SLSQP).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..dynamics.base_parameters import BaseParameters, base_parameters
from ..dynamics.regressor import manipulator_with, parameters, regressor
from ..errors import ConfigError
from ..kinematics.forward import forward_kinematics
from ..model.manipulator import Manipulator
from .consistency import consistent_parameters, nearest_parameters
from .identification_checks import checked_run, not_excited
from .signals import differentiate, low_pass

__all__ = ["DEFAULT_CUTOFF", "FitWarning", "Identification", "identify", "predict", "validate"]

DEFAULT_CUTOFF = 20.0  # Hz: ten times a fast motion's frequencies, below 50 Hz mains
# A residual beyond this fraction of the RMS force: no parameters fit the forces.
POOR_FIT = 0.05


class FitWarning(UserWarning):
    """The identified model leaves a residual far above the measurements' noise."""


@dataclass(frozen=True)
class Identification:
    """What :func:`identify` found.

    Attributes
    ----------
    manipulator : Manipulator
        The nominal one with the identified parameters (a file every command takes:
        ``manipulator.to_toml()``).
    names : tuple of str
        The parameters (:data:`~upu3.dynamics.regressor.PARAMETER_NAMES`).
    values, nominal : ndarray, shape (P,)
        Identified and nominal parameters, SI units.
    std : ndarray, shape (P,)
        Standard deviation of each parameter the data identify alone; NaN for the others
        (which keep their nominal value, or the value closest to it in the combinations).
    identified : ndarray of bool, shape (P,)
        Whether the data identify each parameter alone.
    base : BaseParameters
        The identifiable combinations.
    base_values, base_std : ndarray, shape (B,)
        Their estimates and standard deviations.
    condition : float
        Condition number of the column-scaled regressor of the base parameters.
    rms_residual : ndarray, shape (3,)
        RMS of measured minus predicted forces per actuator, N.
    rms_force : ndarray, shape (3,)
        RMS of the measured forces per actuator, N.
    samples, left_out : int
        Samples used, and left out at the ends where the filter has not settled.
    cutoff : float or None
        The filter's cutoff, Hz (None: the motion's derivatives were given).
    constrained : bool
        Whether no physical parameters reproduce the least squares' base parameters, and a
        least squares constrained to physical ones gave the result.
    """

    manipulator: Manipulator
    names: tuple[str, ...]
    values: np.ndarray
    nominal: np.ndarray
    std: np.ndarray
    identified: np.ndarray
    base: BaseParameters
    base_values: np.ndarray
    base_std: np.ndarray
    condition: float
    rms_residual: np.ndarray
    rms_force: np.ndarray
    samples: int
    left_out: int
    cutoff: float | None
    constrained: bool = False

    def to_dict(self) -> dict:
        """Plain numbers (JSON): every parameter, every base parameter, the fit."""

        def number(x: float) -> float | None:
            return None if not math.isfinite(x) else float(x)

        return {
            "parameters": [
                {
                    "name": name,
                    "value": float(value),
                    "nominal": float(nominal),
                    "std": number(std),
                    "identified": bool(known),
                }
                for name, value, nominal, std, known in zip(
                    self.names,
                    self.values,
                    self.nominal,
                    self.std,
                    self.identified,
                    strict=True,
                )  # fmt: skip
            ],
            "base_parameters": [
                {"name": name, "value": float(value), "std": float(std)}
                for name, value, std in zip(
                    self.base.names, self.base_values, self.base_std, strict=True
                )
            ],
            "condition": float(self.condition),
            "rms_residual": self.rms_residual.tolist(),
            "rms_force": self.rms_force.tolist(),
            "samples": self.samples,
            "left_out": self.left_out,
            "cutoff": self.cutoff,
            "constrained": self.constrained,
        }


def _motion(manipulator, times, sliders, positions, velocities, accelerations, cutoff):
    """The kept samples' positions, velocities, accelerations of G, the kept slice and
    the cutoff used (None when the derivatives were given)."""
    if positions is not None and velocities is not None and accelerations is not None:
        return positions, velocities, accelerations, slice(0, len(times)), None
    smooth, kept = low_pass(times, sliders if sliders is not None else positions, cutoff)
    if sliders is not None:
        g = forward_kinematics(manipulator, smooth, allow_limits=True)
    else:
        g = smooth
    velocity, acceleration = differentiate(times, g)
    return g[kept], velocity[kept], acceleration[kept], kept, cutoff


def identify(
    manipulator: Manipulator,
    times: ArrayLike,
    forces: ArrayLike,
    *,
    sliders: ArrayLike | None = None,
    positions: ArrayLike | None = None,
    velocities: ArrayLike | None = None,
    accelerations: ArrayLike | None = None,
    cutoff: float = DEFAULT_CUTOFF,
    engine: str = "compiled",
) -> Identification:
    """The dynamic parameters that the recorded run ``(times, motion, forces)`` gives.

    Parameters
    ----------
    manipulator : Manipulator
        The nominal mechanism: its geometry and gravity are taken as known, its
        parameters are the starting point kept where the data say nothing.
    times : array_like, shape (N,)
        Sample times, s: increasing, uniformly spaced.
    forces : array_like, shape (N, 3)
        The measured forces of actuators A, B, C, N.
    sliders : array_like, shape (N, 3), optional
        The slider positions ``lambda32`` of legs A, B, C, m (the encoders').
    positions : array_like, shape (N, 3), optional
        Of G, m, instead of ``sliders``; with ``velocities`` (m/s) and ``accelerations``
        (m/s^2) used as they are, else filtered and differentiated.
    cutoff : float
        The low-pass filter's cutoff, Hz (:data:`DEFAULT_CUTOFF`), below half the
        sampling rate.
    engine : str
        ``"compiled"`` or ``"reference"``.

    Returns
    -------
    Identification

    Raises
    ------
    MotionError
        A run too short, unsorted or unevenly sampled, not finite, of the wrong shape, or
        a motion that excites too few base parameters (the regressor's rank named).

    Warns
    -----
    FitWarning
        When the RMS residual is beyond 5 % of the RMS force.
    """
    times, forces, motion = checked_run(
        times, forces, sliders, positions, velocities, accelerations, cutoff
    )
    p, v, a, kept, used_cutoff = _motion(manipulator, times, *motion, cutoff)
    # The forces as measured: their noise, independent of the motion, leaves the least
    # squares unbiased, and a filter would smear the jumps of Coulomb friction.
    measured = forces[kept]
    y, names = regressor(manipulator, p, v, a, allow_limits=True, engine=engine)
    w = y.reshape(-1, len(names))
    f = measured.reshape(-1)
    base = base_parameters(manipulator, engine=engine)
    wb = w[:, base.independent]
    norms = np.linalg.norm(wb, axis=0)
    not_excited(base, wb, norms, len(p))
    scaled = wb / norms
    singular = np.linalg.svd(scaled, compute_uv=False)
    condition = float(singular[0] / singular[-1])
    solution, *_ = np.linalg.lstsq(scaled, f, rcond=None)
    base_values = solution / norms
    residual = f - wb @ base_values
    dof = max(len(f) - base.rank, 1)
    sigma2 = float(residual @ residual) / dof
    covariance = sigma2 * np.linalg.inv(scaled.T @ scaled) / np.outer(norms, norms)
    base_std = np.sqrt(np.diag(covariance))
    nominal, _ = parameters(manipulator)
    values = nearest_parameters(nominal, base, base_values)
    constrained = False
    try:
        identified_manipulator = manipulator_with(manipulator, values)
    except ConfigError:
        values, constrained = consistent_parameters(
            manipulator, nominal, base, base_values, wb.T @ wb, values
        )
        identified_manipulator = manipulator_with(manipulator, values)
        residual = f - w @ values
    std = np.full(len(names), np.nan)
    where = {int(k): row for row, k in enumerate(base.independent)}
    for k in np.flatnonzero(base.identifiable):
        std[k] = base_std[where[int(k)]]
    rms_residual = np.sqrt(np.mean(residual.reshape(-1, 3) ** 2, axis=0))
    rms_force = np.sqrt(np.mean(measured**2, axis=0))
    # The residual of the result, physically consistent.
    total = float(np.sqrt(np.mean(residual**2)))
    if total > POOR_FIT * float(np.sqrt(np.mean(f**2))):
        warnings.warn(
            f"identify: the RMS residual of the forces, {total:.4g} N, is "
            f"{100 * total / np.sqrt(np.mean(f**2)):.3g} % of the RMS force: no physical "
            "parameters of this geometry fit the measured forces (wrong geometry, units, "
            "sign or leg order of the forces, or friction the model lacks)",
            FitWarning,
            stacklevel=2,
        )
    return Identification(
        manipulator=identified_manipulator, names=names, values=values, nominal=nominal,
        std=std, identified=base.identifiable.copy(), base=base, base_values=base_values,
        base_std=base_std, condition=condition, rms_residual=rms_residual,
        rms_force=rms_force, samples=len(p), left_out=len(times) - len(p),
        cutoff=used_cutoff, constrained=constrained,
    )  # fmt: skip


def predict(
    manipulator: Manipulator,
    times: np.ndarray,
    *,
    sliders: np.ndarray | None = None,
    positions: np.ndarray | None = None,
    velocities: np.ndarray | None = None,
    accelerations: np.ndarray | None = None,
    cutoff: float = DEFAULT_CUTOFF,
    engine: str = "compiled",
) -> tuple[slice, np.ndarray]:
    """The forces ``manipulator`` predicts along a recorded motion, on the samples the
    filter keeps: ``(kept, forces)``, ``kept`` a slice of the run's samples, forces
    (M, 3) N."""
    from ..dynamics.api import inverse_dynamics

    times = np.asarray(times, dtype=float)
    p, v, a, kept, _ = _motion(manipulator, times, sliders, positions, velocities,
                               accelerations, cutoff)  # fmt: skip
    result = inverse_dynamics(
        manipulator, p, v, a, reactions=False, allow_limits=True, engine=engine
    )
    return kept, result.force


def validate(
    manipulator: Manipulator,
    times: np.ndarray,
    forces: np.ndarray,
    *,
    sliders: np.ndarray | None = None,
    positions: np.ndarray | None = None,
    velocities: np.ndarray | None = None,
    accelerations: np.ndarray | None = None,
    cutoff: float = DEFAULT_CUTOFF,
    engine: str = "compiled",
) -> dict:
    """How well ``manipulator`` predicts the forces of another recorded run: the RMS error
    per actuator (N), relative to each actuator's RMS force and over all three, on the
    samples the filter keeps (the measured forces as they are, as :func:`identify` takes
    them).

    Parameters are those of :func:`identify`; the result is a dict with ``rms_error``,
    ``relative`` (each (3,)), ``relative_all`` and ``samples``.
    """
    times, forces, motion = checked_run(
        times, forces, sliders, positions, velocities, accelerations, cutoff
    )
    kept, predicted = predict(
        manipulator, times, sliders=motion[0], positions=motion[1], velocities=motion[2],
        accelerations=motion[3], cutoff=cutoff, engine=engine,
    )  # fmt: skip
    measured = forces[kept]
    error = predicted - measured
    rms_error = np.sqrt(np.mean(error**2, axis=0))
    rms_force = np.sqrt(np.mean(measured**2, axis=0))
    return {
        "rms_error": rms_error,
        "relative": rms_error / np.where(rms_force > 0.0, rms_force, 1.0),
        "relative_all": float(np.sqrt(np.mean(error**2)) / np.sqrt(np.mean(measured**2))),
        "samples": int(len(measured)),
    }
