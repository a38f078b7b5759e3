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
    if type(array) is np.ndarray and array.dtype == np.float64 and array.flags.c_contiguous:
        if array.ndim == 2 and array.shape[1] == 3 and array.shape[0] > 0:
            return array
        if array.shape == (3,):
            return array.reshape(1, 3)
    return np.ascontiguousarray(as_samples(array, name))


def matching_count(position, velocity, acceleration) -> int:
    n = position.shape[0]
    for name, array in (("velocity", velocity), ("acceleration", acceleration)):
        if array.shape[0] != n:
            for other, values in (("velocity", velocity), ("acceleration", acceleration)):
                as_samples(values, other)  # a non-finite value is reported first
            raise MotionError(f"{name}: shape {array.shape} does not match position shape ({n}, 3)")
    return n


def run_batch(batch, before, after, n: int, threads: int, report: np.ndarray) -> np.ndarray:
    """Run ``batch(*before, report, start, stop, *after)`` over 0..n in ``threads``
    contiguous chunks; returns the (merged) report."""
    if threads == 1 or n < 2 * MIN_SAMPLES_PER_THREAD:
        batch(*before, report, 0, n, *after)  # also resets the report
        return report
    threads = min(threads, n // MIN_SAMPLES_PER_THREAD)
    bounds = [n * k // threads for k in range(threads + 1)]
    reports = [report] + [kernel.new_report() for _ in range(threads - 1)]
    pool = _pool(threads)
    futures = [
        pool.submit(batch, *before, reports[k], bounds[k], bounds[k + 1], *after)
        for k in range(1, threads)
    ]
    batch(*before, reports[0], bounds[0], bounds[1], *after)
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
    """Every output of ``method`` by the kernel (the reactions too for the recursive
    method; Lagrange's reactions by the reference)."""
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
    multipliers = None
    joints = (joint_position, joint_velocity, joint_acceleration, force)
    entries = kernel.compiled()
    with_reactions = reactions and method == "recursive"
    if method == "recursive":
        if with_reactions:
            legs = [np.empty((n, 3, 3)) for _ in range(6)]
            outputs = (*legs, np.empty((n, 3)), np.empty((n, 3)))
        else:
            outputs = _UNUSED_REACTIONS
        before = (packed.array, p, v, a, *joints, *outputs)
        after = (True, with_reactions)
    else:
        multipliers = np.empty((n, 9))
        before = (packed.array, p, v, a, *joints, multipliers)
        after = (True,)
    report = run_batch(entries[method], before, after, n, threads, kernel.new_report())
    if report[kernel.R_ANY]:
        fallback = settle_report(
            report, model, method, limits, p, v, a, time, reactions, stacklevel + 1, allow_limits
        )
        if fallback is not None:
            return fallback
    joint_reactions = None
    if with_reactions:
        joint_reactions = JointReactions(*outputs)
    elif reactions:  # Lagrange's reactions: the reference's, beside the kernel's forces
        joint_reactions = _reference(model, method, limits, p, v, a, time, True, None).reactions
    return InverseDynamicsResult(
        method=method,
        time=time,
        position=p,
        velocity=v,
        acceleration=a,
        joint_position=joint_position,
        joint_velocity=joint_velocity,
        joint_acceleration=joint_acceleration,
        force=force,
        reactions=joint_reactions,
        multipliers=multipliers,
    )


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
) -> InverseDynamicsResult:
    """:func:`upu3.inverse_dynamics` of a built-in method by the compiled kernel, the
    joint limits checked (a warning instead of the error with ``allow_limits``)."""
    packed = packed_model(model, limits)
    return solve_batch(
        packed, method, position, velocity, acceleration, time, reactions, threads, stacklevel,
        allow_limits,
    )  # fmt: skip
