"""The inverse-dynamics entry point: one result contract, several methods.

``inverse_dynamics(model, position, velocity, acceleration, method=...)``
runs the chosen method on a batch of samples and returns an
:class:`InverseDynamicsResult`. Each method is a plain function registered in
:data:`METHODS`; all of them fill the same fields, so that every test and
output can run over every method.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING

import numpy as np

from ..conditioning import DEFAULT_LIMITS, ConditionLimits, WarningTally
from ..errors import (
    MotionError,
    NearSingularWarning,
    sample_number,
    samples_numbered_from,
    show,
    show_time,
)
from ..kinematics.limits import check_joint_limits
from ..model.checks import LIMITS
from ..model.constants import Model, as_model
from ..model.paper import LEG_NAMES
from ..motion.base import Motion, sample_times
from .kernel_algebra import FORCE_LIMIT
from .reference import lagrange_reference as _lagrange
from .reference import recursive_reference as _recursive
from .result import InverseDynamicsResult, gather_results
from .solver import check_threads, kernel_batch, kernel_inverse_dynamics, uses_kernel
from .solver import checked_batch as _checked_samples

if TYPE_CHECKING:
    from ..model.manipulator import Manipulator

# A method: (model, position, velocity, acceleration, time, reactions, limits) -> result.
MethodFunction = Callable[
    [Model, np.ndarray, np.ndarray, np.ndarray, "np.ndarray | None", bool, ConditionLimits],
    InverseDynamicsResult,
]


METHODS: dict[str, MethodFunction] = {"recursive": _recursive, "lagrange": _lagrange}

# The methods whose results carry Lagrange multipliers (eq. 19).
MULTIPLIER_METHODS = frozenset({"lagrange"})

# Samples computed at once by a long run. The temporaries of a chunk (a few kB a sample
# with the joint reactions) then fit in the processor's caches: measured on the paper's
# combined motion, 4096 samples a chunk run about twice as fast as 65536 or more, and
# 512 to 8192 within 15 % of each other (benchmarks/bench_solve_stream.py --chunks).
DEFAULT_CHUNK = 4096
# The compiled kernel allocates only its outputs, so its runs need no small chunks; long
# ones let threads share a chunk (2 threads: 1.7x one on a chunk of 1e6, none on 4096).
KERNEL_CHUNK = 1 << 20

# FORCE_LIMIT (imported above, N): an actuator force beyond the weight of 1e9 kg (far
# beyond the 1e5 kg a manipulator's mass may be) in the strongest gravity the inputs allow
# is no machine's: it is refused, as those inputs are.


def inverse_dynamics(
    manipulator: Manipulator | Model,
    position: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    method: str = "recursive",
    time: np.ndarray | None = None,
    reactions: bool = True,
    limits: ConditionLimits = DEFAULT_LIMITS,
    chunk: int | None = None,
    threads: int = 1,
    allow_limits: bool = False,
) -> InverseDynamicsResult:
    """Forces and powers of the three actuators for a prescribed motion of G.

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism.
    position : array_like, shape (N, 3)
        Position of G in frame 0, m (a single sample may be given as shape (3,)).
    velocity : array_like, shape (N, 3)
        Velocity of G, m/s.
    acceleration : array_like, shape (N, 3)
        Acceleration of G, m/s^2.
    method : str
        ``"recursive"`` (eqs. 12-17) or ``"lagrange"`` (eqs. 18-23); see :data:`METHODS`.
    time : array_like, shape (N,), optional
        Times of the samples, s; carried into the result and error messages.
    reactions : bool
        Also compute the joint reactions and the orientation-holding moment
        (default); ``False`` computes the forces alone, faster.
    limits : ConditionLimits
        When to warn about, and when to refuse, poses near a singularity.
    chunk : int, optional
        More samples than this are computed ``chunk`` at a time (default: 1,048,576 where
        the compiled kernel computes, 4096 for a method of NumPy code)
        (:func:`inverse_dynamics_chunks`), so that the temporaries stay bounded; the
        result is the same, bit for bit.
    threads : int
        Threads sharing the batch (default 1); the results do not depend on it. The
        built-in methods run the compiled kernel (:mod:`upu3.dynamics.kernel`, which
        releases the GIL), the joint reactions included.
    allow_limits : bool
        A pose beyond the manipulator's joint limits (``manipulator.limits``: the
        sliders' stroke, the universal joints' angle ranges) gives a
        :class:`~upu3.errors.LimitWarning` instead of the error (default False).

    Returns
    -------
    InverseDynamicsResult

    Raises
    ------
    LimitError
        At the first sample beyond a joint limit (unless ``allow_limits``), naming the
        leg, the time (or sample), the joint's value and the limit. The other checks
        (unreachable and singular poses) come first.
    """
    model = as_model(manipulator)
    shape = np.shape(position)
    n = shape[0] if len(shape) == 2 else 1
    if n > _chunk_size(chunk, method):
        pieces = inverse_dynamics_chunks(
            model, position, velocity, acceleration, method, time, reactions, limits, chunk,
            threads, allow_limits,
        )  # fmt: skip
        return gather_results(pieces, n)
    return _inverse_dynamics(
        model, position, velocity, acceleration, method, time, reactions, limits, None, threads,
        allow_limits,
    )  # fmt: skip


def _inverse_dynamics(
    model: Model,
    position: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    method: str,
    time: np.ndarray | None,
    reactions: bool,
    limits: ConditionLimits,
    motion: Motion | None,
    threads: int = 1,
    allow_limits: bool = False,
) -> InverseDynamicsResult:
    """:func:`inverse_dynamics`; ``motion``, when the samples come from one, is named in
    the message of a force beyond :data:`FORCE_LIMIT`."""
    threads = check_threads(threads)
    _check_method(method)
    given = (position, velocity, acceleration, time)
    compiled = uses_kernel(method, METHODS)
    # The kernel scans the samples for non-finite values itself, in its threads.
    position, velocity, acceleration, time = (kernel_batch if compiled else _checked_samples)(
        *given
    )
    if not isinstance(limits, ConditionLimits):
        _checked_samples(*given)  # a fault of the samples is named first
        raise MotionError(f"limits: expected a upu3.ConditionLimits, got {type(limits).__name__}")
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported below, once
        if compiled:
            # The kernel checks the joint limits too (solver.settle_report).
            result, within = kernel_inverse_dynamics(
                model, position, velocity, acceleration, method, time, reactions, limits, threads,
                allow_limits=allow_limits,
            )  # fmt: skip
            if within or np.all(np.abs(result.force) <= FORCE_LIMIT):
                return result  # finite and within the force limit: nothing to refuse
            # Refused below, in the words (and numbers) of the NumPy reference.
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", NearSingularWarning)  # the kernel's were
                result = METHODS[method](
                    model, position, velocity, acceleration, time, reactions, limits
                )
        else:
            result = METHODS[method](
                model, position, velocity, acceleration, time, reactions, limits
            )
            check_joint_limits(
                model.joint_limits, result.joint_position, time, allow_limits, stacklevel=5
            )
    bad = np.flatnonzero(~np.all(np.isfinite(result.force), axis=1))
    if bad.size:
        i = int(bad[0])
        when = f"t = {show_time(time[i])} s" if time is not None else f"sample {sample_number(i)}"
        raise MotionError(
            f"force = {result.force[i].tolist()!r} at {when}: overflows floating point; "
            f"acceleration = {acceleration[i].tolist()!r} m/s^2 or the masses are too large"
        )
    _check_force_limit(model, result, method, limits, motion)
    return result


def _check_force_limit(
    model: Model,
    result: InverseDynamicsResult,
    method: str,
    limits: ConditionLimits,
    motion: Motion | None,
) -> None:
    """Refuse a force beyond :data:`FORCE_LIMIT`, naming the sample and the input at fault:
    the weights alone (masses, gravity, a pose near a singularity) or the motion."""
    beyond = np.abs(result.force) > FORCE_LIMIT
    if not np.any(beyond):
        return
    i = int(np.flatnonzero(np.any(beyond, axis=1))[0])
    leg = int(np.argmax(np.abs(result.force[i])))
    time = result.time
    when = f"t = {show_time(time[i])} s" if time is not None else f"sample {sample_number(i)}"
    head = (
        f"force f_{LEG_NAMES[leg]} = {show(result.force[i, leg])} N at {when}: beyond "
        f"{FORCE_LIMIT:g} N in magnitude (no machine's: the weight of {LIMITS['mass']:g} kg "
        f"in the strongest gravity allowed, {LIMITS['gravity']:g} m/s^2)"
    )
    at_rest = np.zeros((1, 3))
    with np.errstate(over="ignore", invalid="ignore"):
        static = METHODS[method](
            model, result.position[i : i + 1], at_rest, at_rest, None, False, limits
        ).force
    if not np.all(np.abs(static) <= FORCE_LIMIT):
        raise MotionError(
            f"{head}; the weights alone need {show(np.max(np.abs(static)))} N in this pose: "
            "the masses or gravity are too large for the mechanism"
        )
    cause = (
        f"acceleration = {show(result.acceleration[i])} m/s^2, "
        f"velocity = {show(result.velocity[i])} m/s"
    )
    pace = getattr(motion, "pace_text", None)  # the motion's entry that sets its speed
    if pace is not None and time is not None:
        cause += f" ({pace(float(time[i]))})"
    elif motion is not None:
        cause += f" (motion duration = {show(motion.duration)} s is too short)"
    raise MotionError(f"{head}; the motion is too fast for the mechanism: {cause}")


def solve_motion(
    manipulator: Manipulator | Model,
    motion: Motion,
    times: np.ndarray,
    method: str = "recursive",
    reactions: bool = True,
    limits: ConditionLimits = DEFAULT_LIMITS,
    chunk: int | None = None,
    threads: int = 1,
    allow_limits: bool = False,
) -> InverseDynamicsResult:
    """:func:`inverse_dynamics` along a motion sampled at ``times`` (shape (N,), s).

    The times must increase and lie in the motion, ``0 <= t <= motion.duration``
    (:class:`~upu3.errors.MotionError` otherwise), as on the command line. More than
    ``chunk`` samples are computed ``chunk`` at a time (:func:`solve_motion_chunks`), with
    the same result. The joint limits are checked as by :func:`inverse_dynamics`
    (``allow_limits``).
    """
    times = sample_times(motion.duration, times)
    if times.shape[0] > _chunk_size(chunk, method):
        pieces = solve_motion_chunks(
            manipulator, motion, times, method, reactions, limits, chunk, threads, allow_limits
        )
        return gather_results(pieces, times.shape[0])
    model = as_model(manipulator)
    samples = motion.evaluate(times)
    return _inverse_dynamics(
        model,
        samples.position,
        samples.velocity,
        samples.acceleration,
        method,
        samples.time,
        reactions,
        limits,
        motion,
        threads,
        allow_limits,
    )


def solve_motion_chunks(
    manipulator: Manipulator | Model,
    motion: Motion,
    times: np.ndarray,
    method: str = "recursive",
    reactions: bool = True,
    limits: ConditionLimits = DEFAULT_LIMITS,
    chunk: int | None = None,
    threads: int = 1,
    allow_limits: bool = False,
) -> Iterator[InverseDynamicsResult]:
    """:func:`solve_motion`, ``chunk`` samples at a time: the results of consecutive
    pieces of ``times``, each computed when the previous one has been taken.

    Memory stays bounded for any number of samples. The pieces put together are
    :func:`solve_motion`'s result, bit for bit. The times and the method are checked
    here, before any piece is computed.

    Parameters
    ----------
    manipulator, motion, times, method, reactions, limits, threads, allow_limits
        As for :func:`solve_motion`.
    chunk : int, optional
        Samples per piece (the last one may be shorter), >= 1; default as for
        :func:`inverse_dynamics`.

    Yields
    ------
    InverseDynamicsResult
        Of ``times[k * chunk : (k + 1) * chunk]``, k = 0, 1, ...

    Notes
    -----
    A refused sample is named by its index in the whole run and its time, as
    :func:`solve_motion` names it; the pieces before it have been yielded. Each
    :class:`~upu3.errors.NearSingularWarning` comes once, after the last piece (or
    at the error), naming the first sample beyond the limit and counting them over
    every piece computed. When samples break different rules, the first piece that
    holds one reports it: a call on every sample at once checks rule by rule over
    all the samples, and may name another sample first.
    """
    model = as_model(manipulator)
    times = sample_times(motion.duration, times)
    size = _chunk_size(chunk, method)
    _check_method(method)

    def pieces() -> Iterator[tuple[int, tuple]]:
        for start in range(0, times.shape[0], size):
            samples = motion.evaluate(times[start : start + size])
            yield start, (samples.position, samples.velocity, samples.acceleration, samples.time)

    return _run_chunks(model, pieces(), method, reactions, limits, motion, threads, allow_limits)


def inverse_dynamics_chunks(
    manipulator: Manipulator | Model,
    position: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    method: str = "recursive",
    time: np.ndarray | None = None,
    reactions: bool = True,
    limits: ConditionLimits = DEFAULT_LIMITS,
    chunk: int | None = None,
    threads: int = 1,
    allow_limits: bool = False,
) -> Iterator[InverseDynamicsResult]:
    """:func:`inverse_dynamics`, ``chunk`` samples at a time (see
    :func:`solve_motion_chunks`): the results of consecutive pieces of the samples.

    The arrays are checked whole (shapes, finite values) before any piece is computed.
    """
    model = as_model(manipulator)
    size = _chunk_size(chunk, method)
    _check_method(method)
    position, velocity, acceleration, time = _checked_samples(
        position, velocity, acceleration, time
    )

    def pieces() -> Iterator[tuple[int, tuple]]:
        for start in range(0, position.shape[0], size):
            part = slice(start, start + size)
            yield (
                start,
                (
                    position[part],
                    velocity[part],
                    acceleration[part],
                    None if time is None else time[part],
                ),
            )

    return _run_chunks(model, pieces(), method, reactions, limits, None, threads, allow_limits)


def _chunk_size(chunk: int | None, method: str) -> int:
    """Samples per chunk: ``chunk``, or by default :data:`KERNEL_CHUNK` where the compiled
    kernel computes (every output of the built-in methods), else :data:`DEFAULT_CHUNK`."""
    if chunk is None:
        return KERNEL_CHUNK if uses_kernel(method, METHODS) else DEFAULT_CHUNK
    if isinstance(chunk, bool) or not isinstance(chunk, int | np.integer) or chunk < 1:
        raise MotionError(f"chunk = {show(chunk)}: must be an integer >= 1 (samples)")
    return int(chunk)


def _check_method(method: str) -> None:
    if method not in METHODS:
        raise MotionError(f"method = {show(method)}: must be one of {', '.join(METHODS)}")


def _run_chunks(
    model: Model,
    pieces: Iterator[tuple[int, tuple]],
    method: str,
    reactions: bool,
    limits: ConditionLimits,
    motion: Motion | None,
    threads: int,
    allow_limits: bool = False,
) -> Iterator[InverseDynamicsResult]:
    """The result of each ``(first sample, (position, velocity, acceleration, time))``
    piece; its messages number the samples in the whole run, its warnings are counted
    over every piece and given once, at the end."""
    tally = WarningTally()
    try:
        for start, (position, velocity, acceleration, time) in pieces:
            # Set and reset around the computation only: a generator shares its
            # caller's context between two pieces.
            with samples_numbered_from(start), tally.collecting():
                result = _inverse_dynamics(
                    model,
                    position,
                    velocity,
                    acceleration,
                    method,
                    time,
                    reactions,
                    limits,
                    motion,
                    threads,
                    allow_limits,
                )
            yield result
    finally:
        tally.emit()
