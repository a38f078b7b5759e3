"""The compiled kernel prepared once for repeated calls (control loops, large batches), as
Pinocchio separates the constant Model from per-call Data: ``upu3.Solver``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..conditioning import DEFAULT_LIMITS, ConditionLimits
from ..errors import MotionError, show
from ..model.constants import Model, as_model
from ..model.manipulator import Manipulator  # at run time: typing.get_type_hints resolves it
from . import kernel
from .batch import machine_code, packed_model
from .core import METHODS, EngineName, MethodName, array_pieces, check_engine, options, solve_pieces
from .numba_start import ready_numba
from .report_words import settle_report
from .result import Gathered, InverseDynamicsResult
from .samples import FLOAT64, checked_samples, matching_count
from .threads import check_threads, run_batch


class Solver:
    """Inverse dynamics of one manipulator, prepared once, for repeated calls.

    ``Solver(manipulator, method)`` packs the constant model; each call then runs the
    compiled kernel (:mod:`upu3.dynamics.kernel`) on the samples given. The first
    solver of a process compiles the kernel (a minute or more with a cold cache), or
    loads it from numba's cache (``NUMBA_CACHE_DIR``, by default ``__pycache__`` beside
    the kernel's sources); with ``warmup`` (default) the constructor does it, so that
    the first call of a control loop costs what the others cost.

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism.
    method : str
        ``"recursive"`` (eqs. 12-17) or ``"lagrange"`` (eqs. 18-23).
    condition_limits : ConditionLimits
        When to warn about, and when to refuse, poses near a singularity.
    threads : int
        Threads sharing a batch (default 1); the results do not depend on it.
    allow_limits : bool
        A pose beyond the manipulator's joint limits (``manipulator.limits``) gives a
        :class:`~upu3.errors.LimitWarning` instead of a :class:`~upu3.errors.LimitError`
        (default False); the compiled kernel checks them on every call.
    engine : str
        ``"compiled"`` (default) or ``"reference"`` (the NumPy code).
    warmup : bool
        Compile (or load) and run once, at the central configuration at rest, the
        kernel's entry points this solver calls (default True; no effect with the
        reference engine). False leaves it to the first call.

    Notes
    -----
    A solver keeps a small work array: share one solver between threads only with
    ``threads`` doing the sharing, or give each thread its own solver.

    Examples
    --------
    >>> import numpy as np, upu3
    >>> m = upu3.Manipulator.paper()
    >>> solver = upu3.Solver(m)
    >>> out = np.empty(3)
    >>> force = solver.forces(m.central_position, np.zeros(3), np.zeros(3), out=out)
    >>> force is out, force.shape
    (True, (3,))
    """

    def __init__(
        self,
        manipulator: Manipulator | Model,
        *,
        method: MethodName = "recursive",
        condition_limits: ConditionLimits = DEFAULT_LIMITS,
        threads: int = 1,
        allow_limits: bool = False,
        engine: EngineName = "compiled",
        warmup: bool = True,
    ) -> None:
        model = getattr(manipulator, "model", manipulator)
        if not isinstance(model, Model):
            raise MotionError(
                f"manipulator: expected a upu3.Manipulator, got {type(manipulator).__name__}"
            )
        if method not in METHODS:
            raise MotionError(f"method = {show(method)}: must be one of {', '.join(METHODS)}")
        if not isinstance(condition_limits, ConditionLimits):
            raise MotionError(
                "condition_limits: expected a upu3.ConditionLimits, got "
                f"{type(condition_limits).__name__}"
            )
        self.model = as_model(model)
        self.method = method
        self.condition_limits = condition_limits
        self.threads = check_threads(threads)
        self.allow_limits = bool(allow_limits)
        self.engine = check_engine(engine)
        self.packed = packed_model(self.model, condition_limits)
        self._array = self.packed.array
        self._report = kernel.new_report()
        if self.engine == "compiled":
            ready_numba()  # numba's target loaded without scipy.linalg
            entries = kernel.compiled()
            self._batch = entries[METHODS[method].compiled]
            self._one = entries[f"{METHODS[method].compiled}_one"]
        # Joints (multipliers) and reactions are not written when only forces are.
        unused = np.empty((1, 3, 3))
        reactions = (unused,) * 6 + (np.empty((1, 3)),) * 2
        if method == "recursive":
            self._outputs = (unused,) * 3 + reactions
        else:
            self._outputs = (unused,) * 3 + (np.empty((1, 9)), *reactions)
        self._after = (False, False)
        self._one_code = None  # the single-sample kernel's machine code, once looked up
        self._looked_up = False
        if warmup and self.engine == "compiled":
            self._warm_up()

    def _warm_up(self) -> None:
        """Run the single-sample and the batch entry points once, on the central
        configuration at rest, with arguments of the types every later call passes (so
        numba compiles, or loads, the one specialisation each call uses). A scratch report
        is given and never read: nothing is raised or warned here."""
        self._warm_up_one()
        centre = np.ascontiguousarray(self.model.central_position, dtype=np.float64)
        p, v, a = centre[None].copy(), np.zeros((1, 3)), np.zeros((1, 3))
        outputs = self._outputs
        before = (self._array, p, v, a, outputs[0], outputs[1], outputs[2], np.empty((1, 3)))
        self._batch(*before, *outputs[3:], kernel.new_report(), 0, 1, *self._after)

    def _warm_up_one(self) -> None:
        """Run the single-sample entry point once (a scratch report, never read) on fresh
        arrays of shape (3,), and keep its machine code for such arrays (writeable,
        aligned, C-contiguous float64; :func:`~.batch.machine_code`): what :meth:`forces`
        calls on them, without numba's dispatcher."""
        self._looked_up = True
        centre = np.array(self.model.central_position, dtype=np.float64)
        rest, report = np.zeros(3), kernel.new_report()
        arguments = (self._array, centre, rest, rest, np.empty(3), report)
        self._one(*arguments)
        code = machine_code(self._one, arguments)
        self._one_code = None if code is self._one else code

    def __repr__(self) -> str:
        return (
            f"Solver(method={self.method!r}, threads={self.threads}, "
            f"condition_limits={self.condition_limits!r}, "
            f"engine={self.engine!r})"
        )

    def forces(
        self,
        position: ArrayLike,
        velocity: ArrayLike,
        acceleration: ArrayLike,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """Actuator forces ``f_A, f_B, f_C`` along the legs, N.

        Parameters
        ----------
        position, velocity, acceleration : array_like, shape (3,) or (N, 3)
            Of G in frame 0; m, m/s, m/s^2.
        out : ndarray, optional
            Float64, C-contiguous, of the shape of the result: written in place and
            returned (no allocation). Without it the result is a new array, computed
            alike (one sample by the single-sample kernel in both cases).

        Returns
        -------
        ndarray, shape (3,) or (N, 3)
            Shape (3,) when ``position`` has shape (3,).
        """
        ndarray, float64 = np.ndarray, FLOAT64
        code = self._one_code
        if (
            code is not None
            and type(position) is ndarray
            and type(velocity) is ndarray
            and type(acceleration) is ndarray
            and position.shape == velocity.shape == acceleration.shape == (3,)
            and position.dtype is float64
            and velocity.dtype is float64
            and acceleration.dtype is float64
            and position.flags.carray
            and velocity.flags.carray
            and acceleration.flags.carray
        ):  # the control-loop call: the kernel's machine code on the arrays as they are
            if out is None:
                result = np.empty(3)
            elif (
                type(out) is ndarray
                and out.shape == (3,)
                and out.dtype is float64
                and out.flags.carray
            ):
                result = out
            else:
                result = None  # checked, and refused or taken, below
            if result is not None:
                if code(self._array, position, velocity, acceleration, result, self._report):
                    self._settle_forces(
                        self._report, position[None], velocity[None], acceleration[None],
                        result[None], 4,
                    )  # fmt: skip
                return result
        if self.engine == "reference":
            return self._reference_forces(position, velocity, acceleration, out)
        if (
            type(position) is ndarray
            and type(velocity) is ndarray
            and type(acceleration) is ndarray
            and position.shape == velocity.shape == acceleration.shape == (3,)
            and position.dtype == velocity.dtype == acceleration.dtype == float64
        ):  # one sample, no copies, through numba's dispatcher (read-only or unaligned
            # arrays, a dtype equal to float64 but another object, before any warm-up)
            if out is None:
                return self._forces_one(position, velocity, acceleration, np.empty(3))
            if (
                type(out) is ndarray
                and out.shape == (3,)
                and out.dtype == float64
                and out.flags.writeable
                and out.flags.c_contiguous
            ):
                return self._forces_one(position, velocity, acceleration, out)
        single = (position.ndim if type(position) is ndarray else np.ndim(position)) == 1
        p = checked_samples(position, "position")
        v = checked_samples(velocity, "velocity")
        a = checked_samples(acceleration, "acceleration")
        n = matching_count(p, v, a)
        expected = (3,) if single else (n, 3)
        if out is None:
            result = np.empty(expected)
        else:
            if (
                type(out) is not np.ndarray
                or out.dtype != np.float64
                or out.shape != expected
                or not out.flags.c_contiguous
                or not out.flags.writeable
            ):
                raise MotionError(
                    f"out: expected a writeable C-contiguous float64 array of shape {expected}, "
                    f"got {getattr(out, 'dtype', type(out).__name__)} of shape {np.shape(out)}"
                )
            result = out
        if single:  # one sample: the single-sample kernel, as above
            return self._forces_one(p[0], v[0], a[0], result)
        force = result
        outputs = self._outputs
        before = (self._array, p, v, a, outputs[0], outputs[1], outputs[2], force, *outputs[3:])
        report = run_batch(self._batch, before, self._after, n, self.threads, self._report)
        if report[kernel.R_ANY]:
            self._settle_forces(report, p, v, a, force)
        return result

    def _forces_one(self, position, velocity, acceleration, out):
        """One sample, shapes (3,), float64 (``out`` C-contiguous and writeable), by the
        single-sample kernel: numba dispatches its six arguments faster than the batch
        loop's twenty."""
        if not self._looked_up:
            self._warm_up_one()  # the first call of a solver made with warmup=False
        if self._one(self._array, position, velocity, acceleration, out, self._report):
            self._settle_forces(
                self._report, position[None], velocity[None], acceleration[None], out[None], 5
            )
        return out

    def _settle_forces(self, report, p, v, a, force, stacklevel: int = 4) -> None:
        fallback = settle_report(
            report, self.model, self.method, self.condition_limits, p, v, a, None, False,
            stacklevel, self.allow_limits,
        )  # fmt: skip
        if fallback is not None:
            force[...] = fallback.force

    def _reference_forces(self, position, velocity, acceleration, out):
        """:meth:`forces` by the NumPy reference (``engine="reference"``); its warnings
        name the line that called :meth:`forces`, as the compiled engine's do."""
        single = np.ndim(position) == 1
        force = self._solve(position, velocity, acceleration, None, False, 5).force
        force = force[0] if single else force
        if out is None:
            return force
        if type(out) is not np.ndarray or out.shape != force.shape or out.dtype != np.float64:
            raise MotionError(
                f"out: expected a writeable C-contiguous float64 array of shape {force.shape}, "
                f"got {getattr(out, 'dtype', type(out).__name__)} of shape {np.shape(out)}"
            )
        out[...] = force
        return out

    def solve(
        self,
        position: ArrayLike,
        velocity: ArrayLike,
        acceleration: ArrayLike,
        *,
        times: ArrayLike | None = None,
        reactions: bool = True,
    ) -> InverseDynamicsResult:
        """The full result: joint motion, forces, multipliers for Lagrange, and with
        ``reactions=True`` the joint reactions and the holding moment.

        Parameters
        ----------
        position, velocity, acceleration : array_like, shape (3,) or (N, 3)
            Of G in frame 0; m, m/s, m/s^2.
        times : array_like, shape (N,), optional
            Times of the samples, s; carried into the result (``result.time``) and error
            messages.
        reactions : bool
            Also the joint reactions (default True, as :func:`upu3.inverse_dynamics`;
            False skips them, a little faster).

        Returns
        -------
        InverseDynamicsResult
            Batch first (N = 1 for a single sample). Forces beyond the force limit are
            not refused here (:func:`upu3.inverse_dynamics` refuses them).
        """
        return self._solve(position, velocity, acceleration, times, reactions, 4)

    def _solve(self, position, velocity, acceleration, times, reactions, stacklevel):
        """:meth:`solve`, its warnings' ``stacklevel`` counted as :func:`solve_pieces`
        counts it (4: the caller of :meth:`solve`; 5: the caller of :meth:`forces`)."""
        settings = self._options(reactions)
        pieces, n = array_pieces(
            position, velocity, acceleration, times, settings.chunk, self.engine
        )
        gathered = Gathered(n)
        run = solve_pieces(self.model, pieces, settings, refuse_forces=False, stacklevel=stacklevel)
        for piece in run:
            gathered.add(piece)
        return gathered.result

    def _options(self, reactions: bool):
        return options(
            method=self.method, engine=self.engine, reactions=reactions,
            condition_limits=self.condition_limits, threads=self.threads,
            allow_limits=self.allow_limits, chunk=None,
        )  # fmt: skip
