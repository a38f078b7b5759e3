"""Compiled kernel of inverse dynamics: one fused loop over the samples, for both methods.

The readable NumPy implementation (:mod:`upu3.kinematics`, :mod:`upu3.dynamics.recursive`,
:mod:`upu3.dynamics.lagrange`) is the reference; the kernel computes the same numbers (to
about 1e-13 relative) sample by sample, without temporary (N, 3, 3, 3) arrays. Per sample
and leg it does the inverse kinematics (eqs. 1-4), every check of the reference (finite
input, gimbal lock, slider in ``[0, l2]``, actuation and constraint conditioning, from
the same definitions in :mod:`upu3.conditioning`, and the joint limits), the
connectivity velocities and accelerations (eqs. 5-11) and then the recursive method
(:mod:`.recursive`) or Lagrange's equations (:mod:`.lagrange`), each with the joint
reactions and the holding moment when asked, and the test of the forces against the force
limit. The model is packed once (:class:`.algebra.PackedModel`).

The per-sample functions are plain Python on floats and tuples, compiled by numba with
``nogil=True`` (threads share a batch) and ``cache=True``; numba is imported on the
first call that needs the kernel, so ``import upu3`` stays light. The loops over the
samples are in :mod:`.loops`, the checks and the status report they fill (what the checks
found and where, :data:`REPORT_SIZE` numbers) in :mod:`.checks`.
"""

from __future__ import annotations

import hashlib
import inspect
import threading
import types

from .. import _lagrange_generated as generated
from . import algebra, blocks, checks, lagrange, loops, recursive
from .algebra import FORCE_LIMIT, PackedModel
from .checks import (
    R_ABOVE,
    R_ABOVE_LEG,
    R_ABOVE_VALUE,
    R_ACTUATION,
    R_ACTUATION_COUNT,
    R_ACTUATION_ERROR_VALUE,
    R_ACTUATION_VALUE,
    R_ACTUATION_WARNING,
    R_ANY,
    R_BELOW,
    R_BELOW_LEG,
    R_BELOW_VALUE,
    R_CONSTRAINT,
    R_CONSTRAINT_COUNT,
    R_CONSTRAINT_ERROR_VALUE,
    R_CONSTRAINT_VALUE,
    R_CONSTRAINT_WARNING,
    R_FALLBACK,
    R_FORCE,
    R_GIMBAL,
    R_GIMBAL_COUNT,
    R_GIMBAL_ERROR_LEG,
    R_GIMBAL_ERROR_VALUE,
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
    merge_reports,
    new_report,
)

__all__ = [
    "FORCE_LIMIT",
    "MODULES",
    "PER_SAMPLE",
    "REPORT_SIZE",
    "R_ABOVE",
    "R_ABOVE_LEG",
    "R_ABOVE_VALUE",
    "R_ACTUATION",
    "R_ACTUATION_COUNT",
    "R_ACTUATION_ERROR_VALUE",
    "R_ACTUATION_VALUE",
    "R_ACTUATION_WARNING",
    "R_ANY",
    "R_BELOW",
    "R_BELOW_LEG",
    "R_BELOW_VALUE",
    "R_CONSTRAINT",
    "R_CONSTRAINT_COUNT",
    "R_CONSTRAINT_ERROR_VALUE",
    "R_CONSTRAINT_VALUE",
    "R_CONSTRAINT_WARNING",
    "R_FALLBACK",
    "R_FORCE",
    "R_GIMBAL",
    "R_GIMBAL_COUNT",
    "R_GIMBAL_ERROR_LEG",
    "R_GIMBAL_ERROR_VALUE",
    "R_GIMBAL_LEG",
    "R_GIMBAL_VALUE",
    "R_GIMBAL_WARNING",
    "R_LIMIT",
    "R_LIMIT_COUNT",
    "R_LIMIT_JOINT",
    "R_LIMIT_LEG",
    "R_LIMIT_VALUE",
    "R_NONFINITE",
    "R_VIRTUAL",
    "PackedModel",
    "compiled",
    "merge_reports",
    "new_report",
    "rebind",
    "source_key",
]

# The modules of per-sample functions, compiled inlined into the loops of .loops.
MODULES = (algebra, checks, recursive, blocks, lagrange, loops)
_compiled: dict[str, object] = {}
_lock = threading.Lock()


def _per_sample() -> dict[str, types.FunctionType]:
    """Every per-sample function of :data:`MODULES`, by name (not the entry points' factory)."""
    functions = {}
    for module in MODULES:
        for name, value in vars(module).items():
            if (
                isinstance(value, types.FunctionType)
                and value.__module__ == module.__name__
                and name not in ("entry_points", "new_report", "merge_reports", "_empty_report")
            ):
                functions[name] = value
    return functions


# The plain Python functions, taken before compiled() rebinds their names.
PER_SAMPLE = _per_sample()


def source_key() -> int:
    """A hash of the sources of every function the entry points inline (the per-sample
    functions and the generated Lagrange expressions) and of the modules' constants (the
    packed model's layout, the block size), as a 60-bit integer.

    The entry points read it (:func:`.loops.entry_points`), so numba's cache, keyed on an
    entry point's bytecode and closure, holds it: a changed per-sample function is
    compiled anew, with no file of the package touched.
    """
    digest = hashlib.sha256()
    for module in MODULES:  # the constants the functions read (numba freezes them in)
        for name, value in sorted(vars(module).items()):
            if name.isupper() and type(value) in (int, float, tuple):
                digest.update(f"{module.__name__}.{name} = {value!r}\n".encode())
    functions = dict(PER_SAMPLE)
    functions.update({name: getattr(generated, name) for name in lagrange.GENERATED})
    for name in sorted(functions):
        function = functions[name]
        digest.update(f"{function.__module__}.{name}\n".encode())
        digest.update(inspect.getsource(getattr(function, "py_func", function)).encode())
    return int(digest.hexdigest()[:15], 16)


def compiled() -> dict[str, object]:
    """The numba-compiled entry points: the batch loops ``{"recursive": ...,
    "lagrange": ...}``, the single-sample ones ``{"recursive_one": ..., "lagrange_one": ...}``
    and ``"recursive_samples"``, the recursive batch one sample at a time (the blocks'
    comparison, :mod:`.blocks`).

    Compiles on first use (numba caches the machine code, keyed on the kernel's sources
    (:func:`source_key`), so later processes only load it).
    """
    if _compiled:
        return _compiled
    with _lock:
        if _compiled:
            return _compiled
        import numba

        options = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}
        jitted = {}
        for name in lagrange.GENERATED:
            # A copy bound in .lagrange, so that numba resolves cos, sin there; inlined, so
            # that the compiler computes each sine and cosine of the four functions once.
            function = rebind(getattr(generated, name), vars(lagrange))
            jitted[name] = numba.njit(inline="always", **options)(function)
        for name, function in PER_SAMPLE.items():
            jitted[name] = numba.njit(inline="always", **options)(function)
        for name, function in loops.entry_points(source_key()).items():
            jitted[name] = numba.njit(**options)(function)
        # Every module sees the compiled versions of the names it uses.
        for module in MODULES:
            namespace = vars(module)
            for name in list(namespace):
                if name in jitted and name != "entry_points":
                    namespace[name] = jitted[name]
        entries = {
            "recursive": jitted["recursive_batch"],
            "lagrange": jitted["lagrange_batch"],
            "recursive_one": jitted["recursive_one"],
            "lagrange_one": jitted["lagrange_one"],
            "recursive_samples": jitted["recursive_samples"],
        }
        _compiled.update(entries)  # at once: other threads test _compiled unlocked
    return _compiled


def rebind(function: types.FunctionType, namespace: dict) -> types.FunctionType:
    """``function`` with its global names looked up in ``namespace`` (its closure kept)."""
    return types.FunctionType(
        function.__code__, namespace, function.__name__, function.__defaults__,
        function.__closure__,
    )  # fmt: skip
