"""Compiled kernel of inverse dynamics: one fused loop over the samples, for both methods.

The readable NumPy implementation (:mod:`upu3.kinematics`, :mod:`upu3.dynamics.recursive`,
:mod:`upu3.dynamics.lagrange`) is the reference; the kernel computes the same numbers (to
about 1e-13 relative) sample by sample, without temporary (N, 3, 3, 3) arrays. Per sample
and leg it does the inverse kinematics (eqs. 1-4), every check of the reference (finite
input, gimbal lock, slider in ``[0, l2]``, actuation and constraint conditioning, from
the same definitions in :mod:`upu3.conditioning`, and the joint limits), the
connectivity velocities and accelerations (eqs. 5-11) and then the recursive method
(:mod:`.kernel_recursive`) or Lagrange's equations (:mod:`.kernel_lagrange`), each with
the joint reactions and the holding moment when asked, and the test of the forces
against the force limit. The model is packed once (:class:`.kernel_algebra.PackedModel`).

The per-sample functions are plain Python on floats and tuples, compiled by numba with
``nogil=True`` (threads share a batch) and ``cache=True``; numba is imported on the
first call that needs the kernel, so ``import upu3`` stays light.
:func:`upu3.dynamics.kernel_count.count_operations` runs the same functions uncompiled on
counting numbers.

The status of a batch is a report of :data:`REPORT_SIZE` numbers
(:mod:`.kernel_report`, re-exported here): what the checks found and where.
"""

from __future__ import annotations

import math
import os
import threading
import types
from pathlib import Path

from . import _lagrange_generated as generated
from . import kernel_algebra, kernel_lagrange, kernel_limits, kernel_recursive, kernel_report
from .kernel_lagrange import lagrange_reactions, lagrange_sample
from .kernel_limits import _lagrange_limits, _recursive_limits
from .kernel_recursive import recursive_reactions, recursive_sample
from .kernel_report import (  # noqa: F401  (the report's layout, for the callers)
    COUNTS,
    FIRST_INDICES,
    R_ABOVE,
    R_ACTUATION,
    R_ACTUATION_COUNT,
    R_ACTUATION_VALUE,
    R_ACTUATION_WARNING,
    R_ANY,
    R_BELOW,
    R_CONSTRAINT,
    R_CONSTRAINT_COUNT,
    R_CONSTRAINT_VALUE,
    R_CONSTRAINT_WARNING,
    R_FALLBACK,
    R_FORCE,
    R_GIMBAL,
    R_GIMBAL_COUNT,
    R_GIMBAL_LEG,
    R_GIMBAL_VALUE,
    R_GIMBAL_WARNING,
    R_LIMIT,
    R_LIMIT_COUNT,
    R_LIMIT_JOINT,
    R_LIMIT_LEG,
    R_LIMIT_VALUE,
    R_NONFINITE,
    R_VIRTUAL,
    REPORT_SIZE,
    WARNINGS,
    _check,
    _check_force,
    _finish,
    _flag_nonfinite,
    _reset,
    merge_reports,
    new_report,
)


# ---------------------------------------------------------------------------- batch loops
def _inputs(report, position, velocity, acceleration, n):
    px, py, pz = position[n, 0], position[n, 1], position[n, 2]
    vx, vy, vz = velocity[n, 0], velocity[n, 1], velocity[n, 2]
    ax, ay, az = acceleration[n, 0], acceleration[n, 1], acceleration[n, 2]
    _flag_nonfinite(report, n, px, py, pz, vx, vy, vz, ax, ay, az)
    return px, py, pz, vx, vy, vz, ax, ay, az


def _store(out, n, leg, v):
    out[n, leg, 0] = v[0]
    out[n, leg, 1] = v[1]
    out[n, leg, 2] = v[2]


def _store_leg(out, n, leg, a, b, c):
    out[n, leg, 0] = a
    out[n, leg, 1] = b
    out[n, leg, 2] = c


def _store_reactions(
    base_force, base_moment, slider_force, slider_moment, platform_force, platform_moment,
    couple, holding, n, legs, magnitude, moment,
):  # fmt: skip
    for leg in range(3):
        r = legs[leg]
        _store(base_force, n, leg, r[0])
        _store(base_moment, n, leg, r[1])
        _store(slider_force, n, leg, r[2])
        _store(slider_moment, n, leg, r[3])
        _store(platform_force, n, leg, r[4])
        _store(platform_moment, n, leg, r[5])
        couple[n, leg] = magnitude[leg]
        holding[n, leg] = moment[leg]


def recursive_batch(
    model, position, velocity, acceleration, joint_position, joint_velocity, joint_acceleration,
    force, base_force, base_moment, slider_force, slider_moment, platform_force, platform_moment,
    couple, holding, report, start, stop, joints, reactions,
):  # fmt: skip
    """Samples ``start:stop`` of the recursive method into the preallocated outputs;
    ``joints=False`` writes the forces alone, ``reactions=True`` the reactions too.
    ``report`` is reset first; returns whether it found anything (``R_ANY``)."""
    _reset(report)
    for n in range(start, stop):
        px, py, pz, vx, vy, vz, ax, ay, az = _inputs(report, position, velocity, acceleration, n)
        legs, angles, f, checks, statics = recursive_sample(
            model, px, py, pz, vx, vy, vz, ax, ay, az
        )
        _check(model, report, n, checks)
        _recursive_limits(model, report, n, angles, checks)
        _check_force(model, report, n, f)
        force[n, 0], force[n, 1], force[n, 2] = f[0], f[1], f[2]
        if joints:
            for leg in range(3):
                slider, omega10, omega21, v32, eps10, eps21, gamma32 = legs[leg]
                phi10, phi21 = _joint_angles(model, leg, angles[leg])
                _store_leg(joint_position, n, leg, phi10, phi21, slider)
                _store_leg(joint_velocity, n, leg, omega10, omega21, v32)
                _store_leg(joint_acceleration, n, leg, eps10, eps21, gamma32)
        if reactions:
            if not (checks[7] < math.inf) and report[R_FALLBACK] < 0.0:
                report[R_FALLBACK] = n  # fewer than two directions held: the reference's
            per_leg, magnitude, moment = recursive_reactions(model, f, statics)
            _store_reactions(
                base_force, base_moment, slider_force, slider_moment, platform_force,
                platform_moment, couple, holding, n, per_leg, magnitude, moment,
            )  # fmt: skip
    _finish(report)
    return report[R_ANY] > 0.0


def lagrange_batch(
    model, position, velocity, acceleration, joint_position, joint_velocity, joint_acceleration,
    force, multipliers, base_force, base_moment, slider_force, slider_moment, platform_force,
    platform_moment, couple, holding, report, start, stop, joints, reactions,
):  # fmt: skip
    """Samples ``start:stop`` of Lagrange's method into the preallocated outputs, as
    :func:`recursive_batch` (``joints`` writes the joints and the multipliers)."""
    _reset(report)
    for n in range(start, stop):
        px, py, pz, vx, vy, vz, ax, ay, az = _inputs(report, position, velocity, acceleration, n)
        legs, f, lam, checks, statics = lagrange_sample(model, px, py, pz, vx, vy, vz, ax, ay, az)
        _check(model, report, n, checks)
        _lagrange_limits(model, report, n, legs)
        _check_force(model, report, n, f)
        force[n, 0], force[n, 1], force[n, 2] = f[0], f[1], f[2]
        if joints:
            for leg in range(3):
                q0, q1, q2, dq0, dq1, dq2, ddq0, ddq1, ddq2 = legs[leg]
                _store_leg(joint_position, n, leg, q0, q1, q2)
                _store_leg(joint_velocity, n, leg, dq0, dq1, dq2)
                _store_leg(joint_acceleration, n, leg, ddq0, ddq1, ddq2)
            for s in range(9):
                multipliers[n, s] = lam[s]
        if reactions:
            if not (checks[7] < math.inf) and report[R_FALLBACK] < 0.0:
                report[R_FALLBACK] = n  # fewer than two directions held: the reference's
            per_leg, magnitude, moment = lagrange_reactions(model, legs, lam, statics)
            _store_reactions(
                base_force, base_moment, slider_force, slider_moment, platform_force,
                platform_moment, couple, holding, n, per_leg, magnitude, moment,
            )  # fmt: skip
    _finish(report)
    return report[R_ANY] > 0.0


def recursive_one(model, position, velocity, acceleration, force, report):
    """One sample, shapes (3,), forces alone (the control-loop call); returns whether
    the report found anything."""
    _reset(report)
    px, py, pz = position[0], position[1], position[2]
    vx, vy, vz = velocity[0], velocity[1], velocity[2]
    ax, ay, az = acceleration[0], acceleration[1], acceleration[2]
    _flag_nonfinite(report, 0, px, py, pz, vx, vy, vz, ax, ay, az)
    _, angles, f, checks, _ = recursive_sample(model, px, py, pz, vx, vy, vz, ax, ay, az)
    _check(model, report, 0, checks)
    _recursive_limits(model, report, 0, angles, checks)
    force[0], force[1], force[2] = f
    _finish(report)
    return report[R_ANY] > 0.0


def lagrange_one(model, position, velocity, acceleration, force, report):
    """As :func:`recursive_one`, by Lagrange's method."""
    _reset(report)
    px, py, pz = position[0], position[1], position[2]
    vx, vy, vz = velocity[0], velocity[1], velocity[2]
    ax, ay, az = acceleration[0], acceleration[1], acceleration[2]
    _flag_nonfinite(report, 0, px, py, pz, vx, vy, vz, ax, ay, az)
    legs, f, _, checks, _ = lagrange_sample(model, px, py, pz, vx, vy, vz, ax, ay, az)
    _check(model, report, 0, checks)
    _lagrange_limits(model, report, 0, legs)
    force[0], force[1], force[2] = f
    _finish(report)
    return report[R_ANY] > 0.0


_joint_angles = kernel_algebra._joint_angles

# ---------------------------------------------------------------------------- compilation
_MODULES = (kernel_algebra, kernel_report, kernel_limits, kernel_recursive, kernel_lagrange)
_BATCH = ("recursive_batch", "lagrange_batch", "recursive_one", "lagrange_one")
_compiled: dict[str, object] = {}
_lock = threading.Lock()


def _per_sample() -> dict[str, types.FunctionType]:
    """Every per-sample function of the kernel modules (and this one's helpers), by name."""
    functions = {}
    for module in (*_MODULES, None):
        namespace = globals() if module is None else vars(module)
        for name, value in namespace.items():
            if (
                isinstance(value, types.FunctionType)
                and value.__module__ == (__name__ if module is None else module.__name__)
                and name not in _BATCH
                and name not in ("compiled", "new_report", "merge_reports", "_empty_report")
                and name not in ("_per_sample", "_rebind")
            ):
                functions[name] = value
    return functions


def compiled() -> dict[str, object]:
    """The numba-compiled entry points: the batch loops ``{"recursive": ...,
    "lagrange": ...}`` and the single-sample ones ``{"recursive_one": ..., "lagrange_one": ...}``.

    Compiles on first use (numba caches the machine code next to these modules, so later
    processes only load it).
    """
    if _compiled:
        return _compiled
    with _lock:
        if _compiled:
            return _compiled
        import numba

        _stamp_entry_file()
        options = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}
        jitted = {}
        for name in kernel_lagrange.GENERATED:
            # A copy bound in kernel_lagrange, so that numba resolves cos, sin there;
            # inlined, so that the compiler computes each sine and cosine of the four
            # functions once.
            function = _rebind(getattr(generated, name), vars(kernel_lagrange))
            jitted[name] = numba.njit(inline="always", **options)(function)
        for name, function in PER_SAMPLE.items():
            jitted[name] = numba.njit(inline="always", **options)(function)
        for name in _BATCH:
            jitted[name] = numba.njit(**options)(globals()[name])
        # Every module sees the compiled versions of the names it uses.
        for namespace in (*(vars(m) for m in _MODULES), globals()):
            for name in list(namespace):
                if name in jitted:
                    namespace[name] = jitted[name]
        entries = {
            "recursive": jitted["recursive_batch"],
            "lagrange": jitted["lagrange_batch"],
            "recursive_one": jitted["recursive_one"],
            "lagrange_one": jitted["lagrange_one"],
        }
        _compiled.update(entries)  # at once: other threads test _compiled unlocked
    return _compiled


def _stamp_entry_file() -> None:
    """Give this file the newest modification time of the kernel's sources.

    numba's cache is keyed on the file of each compiled entry point (the batch loops,
    here) alone, while they inline the per-sample functions of the other kernel modules:
    without this, a changed per-sample function would be served from a stale cache. An
    installed package whose files cannot be touched keeps its (consistent) times.
    """
    sources = [Path(m.__file__) for m in (*_MODULES, generated)]
    newest = max(path.stat().st_mtime for path in sources)
    entry = Path(__file__)
    if entry.stat().st_mtime < newest:
        try:
            os.utime(entry, (newest, newest))
        except OSError:
            pass


def _rebind(function, namespace):
    """``function`` with its global names looked up in ``namespace``."""
    return types.FunctionType(
        function.__code__, namespace, function.__name__, function.__defaults__
    )


# The plain Python functions, taken before compiled() rebinds their names.
PER_SAMPLE = _per_sample()
