"""The compiled kernel behind the library's calls: :class:`Solver`, prepared once for
control loops and large batches, and the kernel path of :func:`upu3.inverse_dynamics`.

As Pinocchio separates ``Model`` and ``Data``, a :class:`Solver` packs the constant
:class:`~upu3.model.constants.Model` once (:class:`.kernel_algebra.PackedModel`) and then
runs the compiled kernel (:mod:`.kernel`) on each call, with the per-call checks only:
finite inputs, reachable poses, singularities.

Errors keep the words of the NumPy reference (:mod:`.reference`): when the kernel
reports a failing sample, the reference is run on the samples up to it, and raises.
Warnings are worded with the reference's own message functions, from the kernel's
first sample and count.
"""

from __future__ import annotations

import functools
import itertools
import threading
import warnings
from typing import TYPE_CHECKING

import numpy as np

from ..arrays import as_samples, as_times
from ..conditioning import ConditionLimits, checks_ran, warn_near_singular
from ..errors import MotionError, NearSingularWarning, show
from ..kinematics.inverse import actuation_message, constraint_message, gimbal_message
from ..kinematics.limits import settle_limits
from ..model.constants import Model
from . import kernel
from .kernel_algebra import PackedModel
from .reference import lagrange_reference, recursive_reference
from .result import InverseDynamicsResult, JointReactions

if TYPE_CHECKING:
    from concurrent.futures import ThreadPoolExecutor


KERNEL_METHODS = ("recursive", "lagrange")
REFERENCES = {"recursive": recursive_reference, "lagrange": lagrange_reference}
# Below this many samples per thread a batch runs on the calling thread alone.
MIN_SAMPLES_PER_THREAD = 2048
# A shared batch is cut in this many blocks per thread, taken in turn by the threads that
# are free: a thread slowed by other work on its core takes fewer of them.
BLOCKS_PER_THREAD = 8

# Outputs the kernel does not write (reactions=False): shared, never touched.
_UNUSED_REACTIONS = (np.empty((1, 3, 3)),) * 6 + (np.empty((1, 3)),) * 2

_executor: ThreadPoolExecutor | None = None
_executor_lock = threading.Lock()


def uses_kernel(method: str, methods: dict) -> bool:
    """Whether ``method`` of the registry ``methods`` runs the compiled kernel: the
    built-in methods, unless the registry's entry has been replaced."""
    return method in REFERENCES and methods.get(method) is REFERENCES[method]


def check_threads(threads: int) -> int:
    """Validate ``threads`` (an int >= 1)."""
    if isinstance(threads, bool) or not isinstance(threads, int | np.integer) or threads < 1:
        raise MotionError(f"threads = {show(threads)}: must be an integer >= 1")
    return int(threads)


@functools.lru_cache(maxsize=32)
def _packed(model: Model, limits: ConditionLimits) -> PackedModel:
    return PackedModel.from_model(model, limits)


_last_packed: tuple = (None, None, None)


def packed_model(model: Model, limits: ConditionLimits) -> PackedModel:
    """The :class:`PackedModel` of ``model`` and ``limits`` (cached; the last one by
    identity, which skips hashing on repeated calls)."""
    global _last_packed
    last_model, last_limits, packed = _last_packed
    if model is last_model and limits is last_limits:
        return packed
    packed = _packed(model, limits)
    _last_packed = (model, limits, packed)
    return packed


def _pool(threads: int) -> ThreadPoolExecutor:
    from concurrent.futures import ThreadPoolExecutor  # on the first batch that shares

    global _executor
    with _executor_lock:
        if _executor is None or _executor._max_workers < threads - 1:
            _executor = ThreadPoolExecutor(max_workers=threads - 1, thread_name_prefix="upu3")
        return _executor


def checked_samples(array, name: str) -> np.ndarray:
    """(N, 3) float64 C-contiguous samples; arrays that already are pass unchanged (their
    finiteness is checked by the kernel)."""
    fast = _kernel_ready(array)
    return fast if fast is not None else np.ascontiguousarray(as_samples(array, name))


def _kernel_ready(array) -> np.ndarray | None:
    """``array`` as (N, 3) when it is float64 C-contiguous of shape (N, 3) or (3,), else
    None."""
    if type(array) is np.ndarray and array.dtype == np.float64 and array.flags.c_contiguous:
        if array.ndim == 2 and array.shape[1] == 3 and array.shape[0] > 0:
            return array
        if array.shape == (3,):
            return array.reshape(1, 3)
    return None


def checked_batch(position, velocity, acceleration, time):
    """The samples as checked arrays, whole (shapes, finite values, then the times), with
    the messages of :func:`upu3.inverse_dynamics`."""
    position = as_samples(position, "position")
    velocity = as_samples(velocity, "velocity")
    acceleration = as_samples(acceleration, "acceleration")
    n = position.shape[0]
    for name, array in (("velocity", velocity), ("acceleration", acceleration)):
        if array.shape != (n, 3):
            raise MotionError(f"{name}: shape {array.shape} does not match position shape ({n}, 3)")
    if time is not None:
        time = as_times(time, "time")
        if time.shape != (n,):
            raise MotionError(f"time: shape {time.shape} does not match position shape ({n}, 3)")
    return position, velocity, acceleration, time


def kernel_batch(position, velocity, acceleration, time):
    """:func:`checked_batch` for the kernel: float64 C-contiguous samples of matching
    shapes pass as they are, their finiteness left to the kernel's own scan (which the
    threads share); anything else goes through :func:`checked_batch`, so that a fault is
    named as it names it."""
    p, v, a = _kernel_ready(position), _kernel_ready(velocity), _kernel_ready(acceleration)
    if p is None or v is None or a is None or not (p.shape == v.shape == a.shape):
        return checked_batch(position, velocity, acceleration, time)
    if time is not None:
        try:
            times = as_times(time, "time")
        except MotionError:
            times = None
        if times is None or times.shape != (p.shape[0],):
            return checked_batch(position, velocity, acceleration, time)  # raises
        time = times
    return p, v, a, time


def matching_count(position, velocity, acceleration) -> int:
    n = position.shape[0]
    for name, array in (("velocity", velocity), ("acceleration", acceleration)):
        if array.shape[0] != n:
            for other, values in (
                ("position", position), ("velocity", velocity), ("acceleration", acceleration)
            ):  # fmt: skip
                as_samples(values, other)  # a non-finite value is reported first
            raise MotionError(f"{name}: shape {array.shape} does not match position shape ({n}, 3)")
    return n


def run_batch(batch, before, after, n: int, threads: int, report: np.ndarray) -> np.ndarray:
    """Run ``batch(*before, report, start, stop, *after)`` over 0..n, shared by ``threads``
    threads; returns the report of the whole batch.

    A shared batch is cut in contiguous blocks (:data:`BLOCKS_PER_THREAD` per thread),
    each with its own report; every thread takes the next block not yet taken until none
    is left, and the reports are merged in the blocks' order: the outputs and the report
    are those of one run over the batch, whatever thread computed which block.
    """
    if threads == 1 or n < 2 * MIN_SAMPLES_PER_THREAD:
        batch(*before, report, 0, n, *after)  # also resets the report
        return report
    threads = min(threads, n // MIN_SAMPLES_PER_THREAD)
    blocks = min(threads * BLOCKS_PER_THREAD, n // MIN_SAMPLES_PER_THREAD)
    bounds = [n * k // blocks for k in range(blocks + 1)]
    reports = [kernel.new_report() for _ in range(blocks)]
    taken = itertools.count()  # next() on it is atomic under the GIL

    def work() -> None:
        k = next(taken)
        while k < blocks:
            batch(*before, reports[k], bounds[k], bounds[k + 1], *after)
            k = next(taken)

    pool = _pool(threads)
    futures = [pool.submit(work) for _ in range(threads - 1)]
    work()
    for future in futures:
        future.result()
    return kernel.merge_reports(reports)


def _reference(model, method, limits, position, velocity, acceleration, time, reactions, stop):
    """The reference on samples ``0..stop`` (all when None), its warnings silenced (the
    kernel's were issued)."""
    sub = slice(None) if stop is None else slice(0, stop + 1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NearSingularWarning)
        with np.errstate(over="ignore", invalid="ignore"):
            return REFERENCES[method](
                model,
                as_samples(position[sub], "position"),
                as_samples(velocity[sub], "velocity"),
                as_samples(acceleration[sub], "acceleration"),
                None if time is None else time[sub],
                reactions,
                limits,
            )


def settle_report(report, model, method, limits, position, velocity, acceleration, time, reactions,
            stacklevel, allow_limits=False):  # fmt: skip
    """Raise the reference's error, or warn, for what the kernel reported; then the joint
    limits (:func:`~upu3.kinematics.limits.settle_limits`, in the words of the NumPy check).

    Returns None when the kernel's results stand (after any warnings), else the
    reference's result for the whole batch (a pose the kernel leaves to the reference,
    or a rounding disagreement about a pose at a limit: the reference holds).
    """
    fallback = _settle_checks(
        report, model, method, limits, position, velocity, acceleration, time, reactions,
        stacklevel + 1,
    )  # fmt: skip
    if report[kernel.R_LIMIT] >= 0.0:
        settle_limits(
            model.joint_limits,
            int(report[kernel.R_LIMIT]),
            int(report[kernel.R_LIMIT_LEG]),
            int(report[kernel.R_LIMIT_JOINT]),
            float(report[kernel.R_LIMIT_VALUE]),
            int(report[kernel.R_LIMIT_COUNT]),
            time,
            allow_limits,
            stacklevel + 1,
        )
    return fallback


def _settle_checks(report, model, method, limits, position, velocity, acceleration, time,
                   reactions, stacklevel):  # fmt: skip
    """:func:`settle_report` of every check but the joint limits."""
    args = (model, method, limits, position, velocity, acceleration, time, reactions)

    def fail(index: float):
        _reference(*args, int(index))  # raises the reference's error for that sample
        return _reference(*args, None)

    checks_ran("gimbal", "actuation", "constraint")  # the order the kernel checks in

    def warn(check: str, text: str, count: float) -> None:
        warn_near_singular(check, text, limits.warning, int(count), stacklevel + 1)

    if report[kernel.R_NONFINITE] >= 0.0:
        for name, array in (
            ("position", position),
            ("velocity", velocity),
            ("acceleration", acceleration),
        ):
            as_samples(array, name)  # raises
        return _reference(*args, None)
    # In the order of inverse_kinematics: gimbal, sliders, actuation, constraint.
    if report[kernel.R_GIMBAL] >= 0.0:
        return fail(report[kernel.R_GIMBAL])
    if report[kernel.R_GIMBAL_WARNING] >= 0.0:
        i, leg = int(report[kernel.R_GIMBAL_WARNING]), int(report[kernel.R_GIMBAL_LEG])
        text = gimbal_message(position, i, leg, float(report[kernel.R_GIMBAL_VALUE]), time)
        warn("gimbal", text, report[kernel.R_GIMBAL_COUNT])
    for code in (kernel.R_BELOW, kernel.R_ABOVE, kernel.R_ACTUATION):
        if report[code] >= 0.0:
            return fail(report[code])
    if report[kernel.R_ACTUATION_WARNING] >= 0.0:
        i = int(report[kernel.R_ACTUATION_WARNING])
        text = actuation_message(position, i, float(report[kernel.R_ACTUATION_VALUE]), time)
        warn("actuation", text, report[kernel.R_ACTUATION_COUNT])
    if report[kernel.R_CONSTRAINT] >= 0.0:
        return fail(report[kernel.R_CONSTRAINT])
    if report[kernel.R_CONSTRAINT_WARNING] >= 0.0:
        i = int(report[kernel.R_CONSTRAINT_WARNING])
        text = constraint_message(position, i, float(report[kernel.R_CONSTRAINT_VALUE]), time)
        warn("constraint", text, report[kernel.R_CONSTRAINT_COUNT])
    if method == "recursive" and report[kernel.R_VIRTUAL] >= 0.0:
        return fail(report[kernel.R_VIRTUAL])
    if report[kernel.R_FALLBACK] >= 0.0:
        return _reference(*args, None)
    return None


def solve_batch(packed, method, position, velocity, acceleration, time, reactions, threads,
           stacklevel, allow_limits=False):  # fmt: skip
    """Every output of ``method`` by the kernel, with the joint reactions when asked.

    Returns the result and whether its forces are known finite and within
    :data:`~.kernel_algebra.FORCE_LIMIT` (the kernel's check; False when the reference
    computed the result).
    """
    model, limits = packed.model, packed.limits
    p = checked_samples(position, "position")
    v = checked_samples(velocity, "velocity")
    a = checked_samples(acceleration, "acceleration")
    n = matching_count(p, v, a)
    if time is not None:
        time = as_times(time, "time")
        if time.shape != (n,):
            raise MotionError(f"time: shape {time.shape} does not match position shape ({n}, 3)")
    joint_position = np.empty((n, 3, 3))
    joint_velocity = np.empty((n, 3, 3))
    joint_acceleration = np.empty((n, 3, 3))
    force = np.empty((n, 3))
    multipliers = np.empty((n, 9)) if method == "lagrange" else None
    if reactions:
        legs = [np.empty((n, 3, 3)) for _ in range(6)]
        outputs = (*legs, np.empty((n, 3)), np.empty((n, 3)))
    else:
        outputs = _UNUSED_REACTIONS
    joints = (joint_position, joint_velocity, joint_acceleration, force)
    extra = () if multipliers is None else (multipliers,)
    before = (packed.array, p, v, a, *joints, *extra, *outputs)
    entry = kernel.compiled()[method]
    report = run_batch(entry, before, (True, bool(reactions)), n, threads, kernel.new_report())
    if report[kernel.R_ANY]:
        fallback = settle_report(
            report, model, method, limits, p, v, a, time, reactions, stacklevel + 1, allow_limits
        )
        if fallback is not None:
            return fallback, False
    result = InverseDynamicsResult(
        method=method,
        time=time,
        position=p,
        velocity=v,
        acceleration=a,
        joint_position=joint_position,
        joint_velocity=joint_velocity,
        joint_acceleration=joint_acceleration,
        force=force,
        reactions=JointReactions(*outputs) if reactions else None,
        multipliers=multipliers,
    )
    return result, not report[kernel.R_FORCE] >= 0.0


def kernel_inverse_dynamics(
    model: Model,
    position: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    method: str,
    time: np.ndarray | None,
    reactions: bool,
    limits: ConditionLimits,
    threads: int,
    stacklevel: int = 5,
    allow_limits: bool = False,
) -> tuple[InverseDynamicsResult, bool]:
    """:func:`upu3.inverse_dynamics` of a built-in method by the compiled kernel, the
    joint limits checked (a warning instead of the error with ``allow_limits``): the
    result, and whether its forces are known finite and within the force limit."""
    packed = packed_model(model, limits)
    return solve_batch(
        packed, method, position, velocity, acceleration, time, reactions, threads, stacklevel,
        allow_limits,
    )  # fmt: skip
