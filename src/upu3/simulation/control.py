"""A sampled control loop around the mechanism's forward dynamics (``upu3 control``).

The controller runs every ``1 / rate`` s: computed-torque control, the feed-forward of
the model's inverse dynamics (:meth:`upu3.Solver.forces`, eqs. 12-17) along the desired
motion plus a PD on the slider errors, the gains set by a bandwidth:

    f = f_model(p_d, v_d, a_d) + M_s (w^2 e + 2 zeta w e_dot),   w = 2 pi bandwidth,

``e = J (p_d - p)`` the slider errors (``J`` the sliders' Jacobian, ``v32 = J v``),
``M_s`` the model's inertia seen at the sliders (``f = M_s gamma32`` for a pure slider
acceleration), ``zeta = 1``. The feed-forward is the model's force at the middle of the
sampling interval (the desired motion is known ahead), held with the PD over the interval
(a zero-order hold). The plant is the mechanism's forward dynamics, as
:mod:`upu3.simulation.forward` writes them, ``Q = A(q) q_ddot + b(q, q_dot)`` read off
inverse-dynamics calls, of the manipulator with its masses and moments of inertia scaled
by ``1 + model_error`` (the platform's orientation held, as the joints or the holding
moment hold it), integrated by SciPy's DOP853 from one sample to the next. The same loop
without the feed-forward (the PD alone) is run for comparison.

Each controller call (the model evaluation and the PD) is timed with
:func:`time.perf_counter_ns`: the figures are measured in the run, not assumed.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from ..dynamics import Solver, inverse_dynamics
from ..errors import MotionError, show
from ..model.manipulator import Manipulator  # at run time: typing.get_type_hints resolves it
from ..motion.base import Motion

DAMPING = 1.0  # zeta of the PD: critically damped


@dataclass(frozen=True)
class ControlResult:
    """A simulated control run.

    Attributes
    ----------
    times : ndarray, shape (N,)
        The sampling instants, s.
    position_error, position_error_pd : ndarray, shape (N, 3)
        ``p_d - p`` of G at those instants, m: computed torque, and the PD alone.
    force, force_pd : ndarray, shape (N, 3)
        The forces the two controllers applied, N.
    force_error, force_error_pd : ndarray, shape (N, 3)
        Those forces minus the desired motion's forces (of the real mechanism), N.
    call_us : ndarray, shape (N,)
        The time of each computed-torque controller call, us.
    """

    times: np.ndarray
    position_error: np.ndarray
    position_error_pd: np.ndarray
    force: np.ndarray
    force_pd: np.ndarray
    force_error: np.ndarray
    force_error_pd: np.ndarray
    call_us: np.ndarray

    @staticmethod
    def _rms(error: np.ndarray) -> float:
        return float(np.sqrt(np.mean(np.sum(error**2, axis=1))))

    @property
    def rms_error(self) -> float:
        """RMS of ``|p_d - p|`` over the samples, m (computed torque)."""
        return self._rms(self.position_error)

    @property
    def peak_error(self) -> float:
        """Largest ``|p_d - p|``, m (computed torque)."""
        return float(np.max(np.linalg.norm(self.position_error, axis=1)))

    @property
    def rms_error_pd(self) -> float:
        """RMS of ``|p_d - p|``, m, of the PD alone."""
        return self._rms(self.position_error_pd)

    @property
    def peak_error_pd(self) -> float:
        """Largest ``|p_d - p|``, m, of the PD alone."""
        return float(np.max(np.linalg.norm(self.position_error_pd, axis=1)))

    def to_dict(self) -> dict[str, float]:
        """The figures: errors (m), forces' RMS errors (N), call times (us)."""
        calls = self.call_us
        return {
            "rms_error": self.rms_error,
            "peak_error": self.peak_error,
            "rms_error_pd": self.rms_error_pd,
            "peak_error_pd": self.peak_error_pd,
            "rms_force_error": self._rms(self.force_error),
            "rms_force_error_pd": self._rms(self.force_error_pd),
            "call_us_median": float(np.median(calls)),
            "call_us_p99": float(np.percentile(calls, 99)),
            "call_us_max": float(np.max(calls)),
        }


def perturbed(manipulator: Manipulator, model_error: float) -> Manipulator:
    """``manipulator`` with every mass and moment of inertia scaled by ``1 + model_error``."""
    scale = 1.0 + model_error
    fields = {
        name: getattr(manipulator, name) * scale
        for name in ("cylinder_mass", "piston_mass", "platform_mass")
    }
    for name in ("cylinder_inertia", "piston_inertia", "platform_inertia"):
        fields[name] = tuple(v * scale for v in getattr(manipulator, name))
    return dataclasses.replace(manipulator, **fields)


class _Plant:
    """The mechanism's forward dynamics, ``q_ddot = A^-1 (f - b)``, A and b read off five
    inverse-dynamics samples (as :mod:`upu3.simulation.forward` does)."""

    def __init__(self, manipulator: Manipulator, engine: str) -> None:
        self.solver = Solver(manipulator, engine=engine)
        self.zeros = np.zeros((4, 3))
        self.units = np.vstack([np.zeros(3), np.eye(3)])

    def acceleration(self, p: np.ndarray, v: np.ndarray, f: np.ndarray) -> np.ndarray:
        q = np.tile(p, (5, 1))
        qdot = np.vstack([v, self.zeros])
        qddot = np.vstack([np.zeros(3), self.units])
        Q = self.solver.forces(q, qdot, qddot)
        mass = (Q[2:] - Q[1]).T  # column j: A e_j
        return np.linalg.solve(mass, f - Q[0])


def _slider_terms(manipulator: Manipulator, position: np.ndarray, engine: str):
    """At each of ``position`` (N, 3): the sliders' Jacobian ``J`` (N, 3, 3) and the
    model's inertia at the sliders ``M_s = A J^-1`` (N, 3, 3)."""
    n = len(position)
    eye = np.eye(3)
    p = np.repeat(position, 3, axis=0)
    units = np.tile(eye, (n, 1))
    zero = np.zeros_like(p)
    rates = inverse_dynamics(manipulator, p, units, zero, reactions=False, engine=engine)
    jacobian = rates.slider_velocity.reshape(n, 3, 3).transpose(0, 2, 1)  # column j: J e_j
    pushed = inverse_dynamics(manipulator, p, zero, units, reactions=False, engine=engine)
    rest = inverse_dynamics(
        manipulator, position, np.zeros((n, 3)), np.zeros((n, 3)), reactions=False, engine=engine
    )
    mass = (pushed.force.reshape(n, 3, 3) - rest.force[:, None, :]).transpose(0, 2, 1)
    return jacobian, mass @ np.linalg.inv(jacobian)


def _loop(
    plant: _Plant,
    model: Solver,
    desired: Motion,
    times: np.ndarray,
    gains: tuple,
    feed_forward: bool,
    noise: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One run: the errors at the samples, the applied forces, the call times (us)."""
    from scipy.integrate import solve_ivp  # SciPy's integrators only when simulating

    jacobian, stiffness, damping = gains
    step = times[1] - times[0]
    now = desired.evaluate(times)
    middle = desired.evaluate(times + 0.5 * step)
    p, v = now.position[0].copy(), now.velocity[0].copy()
    errors, forces, calls = np.empty((len(times), 3)), np.empty((len(times), 3)), []
    out = np.empty(3)
    # The first call of a process loads (or compiles) the kernel: not a loop's call.
    model.forces(middle.position[0], middle.velocity[0], middle.acceleration[0], out)
    for k in range(len(times)):
        errors[k] = now.position[k] - p
        measured = p + noise[k]
        started = time.perf_counter_ns()
        e = jacobian[k] @ (now.position[k] - measured)
        e_dot = jacobian[k] @ (now.velocity[k] - v)
        f = stiffness[k] @ e + damping[k] @ e_dot
        if feed_forward:
            f = f + model.forces(
                middle.position[k], middle.velocity[k], middle.acceleration[k], out
            )
        calls.append((time.perf_counter_ns() - started) / 1000.0)
        forces[k] = f
        if k == len(times) - 1:
            break

        def rhs(t, y, f=f):
            return np.concatenate([y[3:], plant.acceleration(y[:3], y[3:], f)])

        run = solve_ivp(
            rhs, (times[k], times[k + 1]), np.concatenate([p, v]), method="DOP853",
            rtol=1e-11, atol=1e-13,
        )  # fmt: skip
        p, v = run.y[:3, -1], run.y[3:, -1]
    return errors, forces, np.array(calls)


def simulate_control(
    manipulator: Manipulator,
    motion: Motion,
    *,
    rate: float = 1000.0,
    model_error: float = 0.0,
    noise: float = 0.0,
    bandwidth: float = 10.0,
    duration: float | None = None,
    seed: int = 0,
    engine: str = "compiled",
) -> ControlResult:
    """Computed-torque control of the mechanism along ``motion``, sampled at ``rate``.

    Parameters
    ----------
    manipulator : Manipulator
        The controller's model of the mechanism.
    motion : Motion
        The desired motion of G; the plant starts on it.
    rate : float
        Sampling rate of the controller, Hz (default 1000), > 0.
    model_error : float
        The real mechanism's masses and moments of inertia are the model's times
        ``1 + model_error`` (dimensionless; 0.2: 20 % heavier), > -1.
    noise : float
        Standard deviation of a white measurement noise on G's position, m (default 0).
    bandwidth : float
        Of the PD, Hz: ``w = 2 pi bandwidth`` (default 10), > 0.
    duration : float, optional
        Simulated span, s (default the motion's).
    seed : int
        Of the noise.
    engine : str
        ``"compiled"`` or ``"reference"``: of the controller's and the plant's solves.

    Returns
    -------
    ControlResult
    """
    for name, value, low, unit in (
        ("rate", rate, 0.0, "Hz"),
        ("bandwidth", bandwidth, 0.0, "Hz"),
        ("model_error", model_error, -1.0, ""),
        ("noise", noise, None, "m"),
    ):
        if not math.isfinite(value) or (low is not None and value <= low):
            raise MotionError(f"{name} = {show(value)}: must be a finite number > {low} {unit}")
    if noise < 0.0:
        raise MotionError(f"noise = {show(noise)}: must be >= 0 m")
    span = motion.duration if duration is None else float(duration)
    if not (math.isfinite(span) and 0.0 < span <= motion.duration * (1 + 1e-12)):
        raise MotionError(
            f"duration = {show(duration)} s: must be > 0 and within the motion's "
            f"{show(motion.duration)} s"
        )
    samples = int(math.floor(span * rate + 1e-9)) + 1
    if samples < 2:
        raise MotionError(f"rate = {show(rate)} Hz: less than one sample in {show(span)} s")
    times = np.arange(samples) / rate
    desired = motion.evaluate(times)
    jacobian, inertia = _slider_terms(manipulator, desired.position, engine)
    w = 2.0 * math.pi * bandwidth
    gains = (jacobian, inertia * w * w, inertia * 2.0 * DAMPING * w)
    real = perturbed(manipulator, model_error)
    plant = _Plant(real, engine)
    model = Solver(manipulator, engine=engine)
    jitter = np.random.default_rng(seed).normal(0.0, noise, (samples, 3)) if noise else None
    jitter = np.zeros((samples, 3)) if jitter is None else jitter
    errors, forces, calls = _loop(plant, model, motion, times, gains, True, jitter)
    errors_pd, forces_pd, _ = _loop(plant, model, motion, times, gains, False, jitter)
    needed = inverse_dynamics(
        real, desired.position, desired.velocity, desired.acceleration, reactions=False,
        engine=engine,
    ).force  # fmt: skip
    return ControlResult(
        times=times,
        position_error=errors,
        position_error_pd=errors_pd,
        force=forces,
        force_pd=forces_pd,
        force_error=forces - needed,
        force_error_pd=forces_pd - needed,
        call_us=calls,
    )
