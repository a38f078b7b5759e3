"""``upu3 verify``: the two methods held against each other and against energy balance."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..dynamics import METHODS, inverse_dynamics, solve_motion
from ..dynamics.friction import actuator_friction
from ..errors import SingularPoseError, UnreachablePoseError, Upu3Error
from ..model.manipulator import Manipulator
from ..motion.base import Motion, uniform_times
from ..motion.cosine import PAPER_CASES, CosineMotion, paper_motion
from .energy import mechanical_energy
from .fit import (
    ExampleError,
    ExampleFit,
    amplitude_text,
    fit_example,
    fitting_amplitude,
    scaled_motion,
)
from .sampling import random_manipulator, random_motion

FORCE_TOLERANCE = 1e-8  # largest force difference / largest |force| of the case
ENERGY_TOLERANCE = 1e-7  # W, |sum of powers - d/dt(T + V)|
_STEP = 1e-3  # s, fourth-order central difference of the energy
_STENCIL = ((-2.0, 1.0), (-1.0, -8.0), (1.0, 8.0), (2.0, -1.0))


def example_error(
    case: str, manipulators: Sequence[Manipulator], error: Upu3Error, duration: float
) -> ExampleError:
    """The one-line error for the paper's example ``case`` failing on ``manipulators``
    (the first is the one given): which example, why, and an amplitude that fits."""
    motion = paper_motion(case, manipulators[0], duration)
    fit = fitting_amplitude(manipulators, within_reach(manipulators[0], motion))
    if fit is None:
        hint = "no smaller amplitude in this direction fits either"
    else:
        hint = (
            f"the manipulator follows {amplitude_text(fit)} instead "
            f"(--amplitude {','.join(f'{v:g}' for v in fit)} with upu3 solve or check)"
        )
    return ExampleError(
        f"{case} example (eq. 4, {amplitude_text(motion.amplitude)}) does not fit this "
        f"manipulator: {error}; {hint}"
    )


def within_reach(manipulator: Manipulator, motion: CosineMotion) -> CosineMotion:
    """``motion`` scaled down, when it is larger, to the amplitude beyond which no leg can
    follow it, so that the bisection of :func:`~upu3.analysis.fit.fitting_amplitude`
    (40 halvings of the amplitude given) finds a fitting part of any amplitude, 1e20 m
    as well as 1 m.

    A leg reaches G only when ``|G - (A1_i - (A4_i - G))| = lambda32 + l3 <= l2 + l3``
    (the slider inside its cylinder), and eq. (4) takes G to ``start + 2 s direction`` at
    ``t = T``; so a factor ``s`` fits only if ``2 s |direction| <= l2 + l3 + |c_i - start|``
    for every leg (the triangle inequality), and the amplitude at that bound still holds
    every amplitude that fits.
    """
    centres = manipulator.base_joints - manipulator.platform_joint_offsets  # (3 legs, 3)
    distance = np.linalg.norm(centres - np.asarray(motion.start), axis=-1)  # (3,)
    reach = manipulator.cylinder_length + manipulator.piston_length + float(distance.min())
    direction = motion.direction
    largest = float(np.max(np.abs(direction)))
    if largest == 0.0:
        return motion
    travel = 2.0 * largest * float(np.linalg.norm(direction / largest))  # never overflows
    if travel <= reach:
        return motion
    return scaled_motion(motion, reach / travel)


def amplitude_error(
    manipulator: Manipulator,
    motion: CosineMotion,
    error: Upu3Error,
    option: str = "--amplitude",
    case: str | None = None,
    file: str | None = None,
) -> Upu3Error:
    """The one-line error for an eq. (4) motion of a given amplitude (``option``, as the user
    wrote it), of the paper's example ``case`` (``--case``), or of a ``[trajectory]`` of
    ``kind = "cosine"`` in a file (``file``: the option and path that named it, e.g.
    ``"--trajectory pick.toml"``), that ``manipulator`` cannot follow: the pose at fault
    and an amplitude that fits (:func:`fitting_amplitude`), in the same direction, in the
    same words for each."""
    fit = fitting_amplitude([manipulator], within_reach(manipulator, motion))
    given = ",".join(f"{v:g}" for v in motion.amplitude)
    if fit is None:
        hint = "no smaller amplitude in this direction fits either"
    elif file is not None:
        values = ", ".join(f"{v:g}" for v in fit)
        hint = f"the manipulator follows amplitude = [{values}] in its [trajectory]"
    else:
        hint = f"the manipulator follows {option} {','.join(f'{v:g}' for v in fit)}"
        if case is not None:
            hint += f" (or leave --case {case} out: the example then runs scaled to fit)"
    detail = amplitude_text(motion.amplitude)
    if file is not None:
        what, detail = file, f'kind = "cosine", {detail}'
    else:
        what = f"{option} {given}" if case is None else f"--case {case}"
    return type(error)(f"{what} ({detail}) does not fit this manipulator: {error}; {hint}")


def energy_residual(
    manipulator: Manipulator,
    motion: Motion,
    times: np.ndarray,
    method: str,
    allow_limits: bool = False,
) -> np.ndarray:
    """``sum_i P_i - d/dt(T + V) - sum_i (viscous_i v32_i^2 + coulomb_i |v32_i|)`` along
    ``motion`` at ``times`` (N,), W: the actuators' power less the rate of the energy and
    the heat of their friction (none without ``[actuators]`` friction).

    Each method's own joint rates enter its energy; the time derivative is a
    fourth-order central difference of step 1 ms (error ~1e-10 W here).
    """
    result = solve_motion(
        manipulator, motion, times, method=method, reactions=False, allow_limits=allow_limits
    )
    rate = np.zeros_like(times)
    for offset, weight in _STENCIL:
        # The stencil reaches past the ends of the motion: its formula, evaluated there
        # (solve_motion refuses such times).
        shifted_times = times + offset * _STEP
        if isinstance(motion, CosineMotion):  # it refuses times beyond its ends unless asked
            samples = motion.evaluate(shifted_times, extrapolate=True)
        else:
            samples = motion.evaluate(shifted_times)
        shifted = inverse_dynamics(
            manipulator,
            samples.position,
            samples.velocity,
            samples.acceleration,
            method=method,
            times=samples.time,
            reactions=False,
            allow_limits=allow_limits,
        )
        energy = mechanical_energy(
            manipulator,
            shifted.position,
            shifted.velocity,
            shifted.joint_position,
            shifted.joint_velocity,
        )
        rate += weight * energy / (12.0 * _STEP)
    v32 = result.joint_velocity[:, :, 2]
    heat = np.sum(actuator_friction(manipulator.model, v32) * v32, axis=-1)
    return result.power.sum(-1) - rate - heat


@dataclass(frozen=True)
class CaseCheck:
    """The verdict on one manipulator and motion.

    Attributes
    ----------
    name : str
    force_difference : float
        Largest |f_recursive - f_lagrange| over samples and legs, N.
    force_scale : float
        Largest |f| of the case, N.
    energy_residual : dict of str to float
        Largest |energy residual| of each method, W.
    fit : ExampleFit or None
        For a paper example, the amplitudes it ran with and why (:func:`fit_example`).
    """

    name: str
    force_difference: float
    force_scale: float
    energy_residual: dict[str, float]
    fit: ExampleFit | None = None

    @property
    def relative_force_difference(self) -> float:
        return self.force_difference / self.force_scale

    @property
    def passed(self) -> bool:
        return self.relative_force_difference <= FORCE_TOLERANCE and all(
            r <= ENERGY_TOLERANCE for r in self.energy_residual.values()
        )


def check_case(
    name: str, manipulator: Manipulator, motion: Motion, samples: int, allow_limits: bool = False
) -> CaseCheck:
    """Run every method on one case and measure agreement and energy balance
    (``allow_limits``: poses beyond the joint limits warn instead of failing)."""
    times = uniform_times(motion.duration, samples)
    forces = {
        m: solve_motion(
            manipulator, motion, times, method=m, reactions=False, allow_limits=allow_limits
        ).force
        for m in METHODS
    }
    reference = forces["recursive"]
    difference = max(float(np.max(np.abs(f - reference))) for f in forces.values())
    residuals = {
        m: float(np.max(np.abs(energy_residual(manipulator, motion, times, m, allow_limits))))
        for m in METHODS
    }
    return CaseCheck(name, difference, float(np.max(np.abs(reference))), residuals)


def verify(
    manipulator: Manipulator,
    samples: int = 31,
    random_cases: int = 20,
    seed: int = 0,
    allow_limits: bool = False,
) -> list[CaseCheck]:
    """The paper's three cases on ``manipulator``, then ``random_cases`` random
    manipulators and motions (seeded, inside the reachable non-singular region).

    A paper case the manipulator cannot follow runs scaled down to the largest part of
    its amplitudes that it follows (:func:`~upu3.analysis.fit.fit_example`; the check's
    ``fit`` says so); :class:`~upu3.analysis.fit.ExampleError` when not even a small part
    fits."""
    checks = []
    for case in PAPER_CASES:
        # Scaled down when the paper's do not fit (within the joint limits unless allowed).
        fit = fit_example(case, [manipulator], within_joint_limits=not allow_limits)
        try:
            check = check_case(case, manipulator, fit.motion, samples, allow_limits)
        except (UnreachablePoseError, SingularPoseError) as error:
            raise example_error(case, [manipulator], error, fit.motion.duration) from None
        checks.append(dataclasses.replace(check, fit=fit))
    rng = np.random.default_rng(seed)
    for k in range(random_cases):
        random_m = random_manipulator(rng)
        checks.append(
            check_case(f"random {k + 1}", random_m, random_motion(rng, random_m), samples)
        )
    return checks


def verify_table(checks: list[CaseCheck]) -> str:
    methods = list(METHODS)
    header = (
        f"{'case':<11} {'max |df| [N]':>13} {'relative':>10} "
        + " ".join(f"{'energy ' + m + ' [W]':>22}" for m in methods)
        + "  verdict"
    )
    lines = [header]
    for c in checks:
        lines.append(
            f"{c.name:<11} {c.force_difference:>13.3e} {c.relative_force_difference:>10.2e} "
            + " ".join(f"{c.energy_residual[m]:>22.3e}" for m in methods)
            + f"  {'ok' if c.passed else 'FAIL'}"
        )
    # Which cases ran scaled to fit; the reason is the command's stderr line (-v: in full).
    lines += [
        f"{c.name} ran scaled to fit: {c.fit.label}"
        for c in checks
        if c.fit is not None and c.fit.scaled
    ]
    lines.append(
        f"tolerances: forces {FORCE_TOLERANCE:g} relative, energy balance {ENERGY_TOLERANCE:g} W"
    )
    return "\n".join(lines) + "\n"
