"""The rows of a sweep: each design solved along the trajectory with the compiled kernel,
and its sizing metrics.

:func:`evaluate_designs` computes a block of designs. A design whose numbers are plainly
valid takes the fast path (its model from :func:`~upu3.analysis.sweep_models.stacked_models`,
the kernel called directly on its samples). A pose the kernel refuses (unreachable or
singular) gets the error the ordinary path raises for it, worded from the kernel's report
(:func:`~upu3.dynamics.report_words.pose_errors`, as the compiled solve words it); any
other design, and any design for which the kernel reports something else (a pose it
leaves to the reference, the joint limits, a force out of bounds), takes the ordinary
path: :meth:`~upu3.model.manipulator.Manipulator.from_mapping` and
:func:`~upu3.solve_motion`, whose error becomes the row's ``error``. Both paths give the
same numbers and messages, bit for bit (``tests/sweep/test_sweep.py``), so that a row does
not depend on the block it was computed in.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Sequence
from types import SimpleNamespace
from typing import Any

import numpy as np

from ..conditioning import DEFAULT_LIMITS
from ..dynamics import FORCE_LIMIT, kernel, solve_motion
from ..dynamics.kernel import algebra as ka
from ..dynamics.numba_start import ready_numba
from ..dynamics.report_words import pose_errors
from ..dynamics.sizing import interpolant_integrals
from ..errors import (
    LimitWarning,
    NearSingularWarning,
    Upu3Error,
)
from ..model.declaration import SECTIONS
from ..model.manipulator import Manipulator
from ..motion.cosine import CosineMotion
from .structure_motion import structural_columns, structure_summary
from .sweep import METRICS, SweepSpec
from .sweep_condition import leg_condition
from .sweep_models import SCALARS, stacked_models


def design_metrics(
    time: np.ndarray,
    force: np.ndarray,
    slider_position: np.ndarray,
    slider_velocity: np.ndarray,
    holding_moment: np.ndarray,
    condition: np.ndarray,
) -> dict[str, np.ndarray]:
    """The sizing metrics of D designs from their results along the trajectory, as
    :meth:`~upu3.dynamics.result.InverseDynamicsResult.summary` sizes one run (its RMS
    force: the time integral of the samples' piecewise-quadratic interpolant,
    :mod:`upu3.dynamics.sizing`), overall the largest actuator's.

    Parameters
    ----------
    time : ndarray, shape (S,)
        The samples' times, s, increasing.
    force : ndarray, shape (D, S, 3)
        Actuator forces ``f_A, f_B, f_C`` at the S samples, N.
    slider_position, slider_velocity : ndarray, shape (D, S, 3)
        ``lambda32`` (m) and ``v32`` (m/s) of each leg.
    holding_moment : ndarray, shape (D, S, 3)
        Moment about G that must hold the platform's orientation, N m.
    condition : ndarray, shape (D, S)
        Condition number of the actuation matrix (unit legs as rows).

    Returns
    -------
    dict of str to ndarray, shape (D,)
        ``peak_force_A/B/C`` (max |f_i|, N) and ``peak_force`` (the largest); ``rms_force``
        (the largest actuator's RMS force over the run, N); ``peak_power`` (max
        |f_i v32_i| over actuators and samples, W); ``stroke_min`` and ``stroke_max``
        (extreme slider positions over the legs, m); ``worst_condition``;
        ``peak_holding_moment`` (max |M|, N m).
    """
    count, samples = force.shape[:2]
    peak = np.max(np.abs(force), axis=1)  # (D, 3)
    # Every actuator of every design as a column of one (S, 3 D) signal: the sizing's
    # integral column by column. (Its first argument, the signal whose positive and
    # negative parts are integrated, is not needed here: one column of it.)
    columns = np.ascontiguousarray(force.transpose(1, 0, 2).reshape(samples, 3 * count))
    _, _, square = interpolant_integrals(time, columns[:, :1], columns)
    rms = np.sqrt(square / float(time[-1] - time[0])).reshape(count, 3)
    return {
        "peak_force": np.max(peak, axis=1),
        "peak_force_A": peak[:, 0],
        "peak_force_B": peak[:, 1],
        "peak_force_C": peak[:, 2],
        "rms_force": np.max(rms, axis=1),
        "peak_power": np.max(np.abs(force * slider_velocity), axis=(1, 2)),
        "stroke_min": np.min(slider_position, axis=(1, 2)),
        "stroke_max": np.max(slider_position, axis=(1, 2)),
        "worst_condition": np.max(condition, axis=1),
        "peak_holding_moment": np.max(np.linalg.norm(holding_moment, axis=2), axis=1),
    }


def limit_samples(joint_position: np.ndarray, ranges: np.ndarray) -> np.ndarray:
    """The samples of D designs beyond their joint limits, as
    :func:`~upu3.kinematics.limits.first_violation` counts them: ``joint_position``
    (D, S, 3 legs, 3 joints) against each design's ``ranges`` (D, 3 joints, 2), an absent
    limit ``(-inf, inf)``; shape (D,), as floats."""
    if np.all(np.isinf(ranges[:, :2])):  # no angle limited: the sliders alone
        ranges, joint_position = ranges[:, 2:], joint_position[..., 2:]
    low, high = ranges[:, None, None, :, 0], ranges[:, None, None, :, 1]
    beyond = (joint_position < low) | (joint_position > high)
    return np.count_nonzero(np.any(beyond, axis=(2, 3)), axis=1).astype(float)


def _attribute(key: str) -> str:
    section, name = key.split(".")
    return SECTIONS[section][name].attribute


def fast_path_applies(spec: SweepSpec) -> bool:
    """Whether the designs' models can be stacked: every swept key a scalar of
    :data:`~upu3.analysis.sweep_models.SCALARS`, inertia given about the joints."""
    inertia = spec.model_data.get("inertia", {})
    return inertia.get("reference", "joint") == "joint" and all(
        _attribute(key) in SCALARS for key in spec.keys
    )


class _Block:
    """The arrays of D designs x S samples that the metrics are computed from."""

    def __init__(self, count: int, samples: int) -> None:
        self.position = np.zeros((count, samples, 3))
        self.force = np.zeros((count, samples, 3))
        self.joint_position = np.zeros((count, samples, 3, 3))
        self.joint_velocity = np.zeros((count, samples, 3, 3))
        self.holding = np.zeros((count, samples, 3))
        # A design that errs keeps legs of nonzero length here (its metrics become NaN).
        self.base_joints = np.zeros((count, 3, 3))
        self.offsets = np.ones((count, 3, 3))
        # Each design's joint ranges (Limits.ranges(): phi10, phi21 rad, lambda32 m).
        self.ranges = np.tile([-np.inf, np.inf], (count, 3, 1))


def _ordinary(spec: SweepSpec, design: int, values: dict[str, Any], times, block, d,
              allow_limits: bool = False) -> None:  # fmt: skip
    """Design ``design`` the ordinary way, into row ``d`` of ``block``; raises its error."""
    manipulator = Manipulator.from_mapping(spec.design_data(values), f"design {design}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NearSingularWarning)  # the condition is a metric
        warnings.simplefilter("ignore", LimitWarning)  # counted: limit_samples
        result = solve_motion(
            manipulator, spec.motion(manipulator), times, allow_limits=allow_limits
        )
    block.position[d] = result.position
    block.force[d] = result.force
    block.joint_position[d] = result.joint_position
    block.joint_velocity[d] = result.joint_velocity
    block.holding[d] = result.holding_moment
    block.base_joints[d] = manipulator.model.base_joints
    block.offsets[d] = manipulator.model.platform_joint_offsets
    block.ranges[d] = manipulator.model.joint_limits.ranges()


# The kernel's reports of a refused pose, in the order the reference checks them
# (:func:`upu3.dynamics.report_words.settle_report`): the inverse kinematics' checks.
_POSE_CHECKS = (kernel.R_GIMBAL, kernel.R_BELOW, kernel.R_ABOVE, kernel.R_ACTUATION,
                kernel.R_CONSTRAINT)  # fmt: skip
# Reports the fast path leaves to the ordinary one (the dynamics' own refusals, a pose the
# kernel leaves to the reference).
# The joint limits and the force limit, too: their refusal or warning in its own words.
_OTHER_CHECKS = (
    kernel.R_NONFINITE, kernel.R_VIRTUAL, kernel.R_FALLBACK, kernel.R_LIMIT, kernel.R_FORCE,
)  # fmt: skip


def _kernel_runs(stacked, block, velocity, acceleration, clear, others=_OTHER_CHECKS):
    """Run the kernel on every clear design into ``block``; a design it refuses, or
    leaves to the reference, is no longer clear. Returns the kernel's report of each
    design refused at a pose."""
    samples = velocity.shape[0]
    ready_numba()  # numba's target loaded without scipy.linalg
    batch = kernel.compiled()["recursive"]
    scratch = [np.empty((samples, 3, 3)) for _ in range(6)] + [np.empty((samples, 3))]
    joint_acceleration = np.empty((samples, 3, 3))
    report = kernel.new_report()
    failures = {}
    for d in np.flatnonzero(clear):
        found = batch(
            stacked.packed[d], block.position[d], velocity, acceleration,
            block.joint_position[d], block.joint_velocity[d], joint_acceleration,
            block.force[d], *scratch[:6], scratch[6], block.holding[d],
            report, 0, samples, True, True,
        )  # fmt: skip
        if not found:
            continue  # nothing to say
        pose = any(report[k] >= 0.0 for k in _POSE_CHECKS)
        if pose:
            failures[int(d)] = report.copy()  # worded after the kernel's calls
        if pose or any(report[k] >= 0.0 for k in others):
            clear[d] = False
        # else warnings alone: the kernel's results stand (the condition is a metric)
    return failures


def _check_waypoints(stacked, points: np.ndarray, clear: np.ndarray) -> None:
    """Leave to the ordinary path (where the waypoints are checked against each design,
    :func:`~upu3.motion.waypoints.check_reachable`) every clear design whose kernel has
    anything to say about a pose of the waypoints ``points`` (K, 3), m, at rest."""
    count = len(points)
    ready_numba()  # numba's target loaded without scipy.linalg
    batch = kernel.compiled()["recursive"]
    points = np.ascontiguousarray(points)
    rest = np.zeros((count, 3))
    outputs = [np.empty((count, 3, 3)) for _ in range(3)] + [np.empty((count, 3))]
    scratch = [np.empty((count, 3, 3)) for _ in range(6)] + [np.empty((count, 3))]
    report = kernel.new_report()
    for d in np.flatnonzero(clear):
        found = batch(
            stacked.packed[d], points, rest, rest, *outputs, *scratch[:6], scratch[6],
            np.empty((count, 3)), report, 0, count, True, False,
        )  # fmt: skip
        if found and any(report[k] >= 0.0 for k in _POSE_CHECKS):
            clear[d] = False


def _pose_error(stacked, d: int, report: np.ndarray, position: np.ndarray, times) -> str:
    """The words of the pose the kernel refused in design ``d``'s ``report``: the error the
    ordinary path raises for it (:func:`~upu3.dynamics.report_words.pose_errors`, the first
    in the reference's order of checks), built from the report alone."""
    # The words read the model for a slider's bound alone: the design's cylinder length,
    # which is the base's unless the sweep varies it (then its own model, a slow build).
    model = stacked.base.model
    if stacked.parameters["cylinder_length"][d] != model.cylinder_length:
        model = stacked.constants(d)
    errors = pose_errors(report, model, "recursive", DEFAULT_LIMITS, position, times)
    return str(next(iter(errors.values())))


def evaluate_designs(
    spec: SweepSpec,
    ids: Sequence[int],
    columns: dict[str, list],
    fast: bool = True,
    clock: dict[str, float] | None = None,
    allow_limits: bool = False,
) -> dict[str, list]:
    """The metrics of the designs numbered ``ids``, whose swept values are ``columns``.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    ids : sequence of int
        The designs' numbers (named in their error messages).
    columns : dict of str to list
        ``section.key`` -> the values of the D designs
        (:func:`~upu3.analysis.sweep_designs.design_table`).
    fast : bool
        Take the fast path where it applies (default); ``False`` solves every design the
        ordinary way (the reference the fast path is tested against).
    clock : dict, optional
        Gets ``"kernel"``: the seconds spent in the compiled kernel's calls of the fast
        path (the benchmark's kernel share), added to what it holds.
    allow_limits : bool
        A design beyond its joint limits is solved all the same (``solve_motion``'s
        ``allow_limits``): a row with its metrics and ``limit_samples`` > 0, not an error.

    Returns
    -------
    dict of str to list
        The columns of :data:`~upu3.analysis.sweep.METRICS`, D values each: ``reachable``
        (bool), ``error`` (the first violation's message, ``""`` when none), the metrics
        (floats, NaN when the design errs), ``limit_samples`` the samples beyond the
        joint limits (0 without ``allow_limits``: such a design errs).
    """
    count = len(ids)
    times = spec.times()
    samples = len(times)
    block = _Block(count, samples)
    error = [""] * count
    solved = np.zeros(count, dtype=bool)
    if spec.relative:
        # The motion from the origin: each design's samples are its central position plus
        # these, as CosineMotion.evaluate adds them.
        trajectory = spec.trajectory
        unit = CosineMotion((0.0, 0.0, 0.0), trajectory["amplitude"], trajectory["duration"])
        shape = unit.evaluate(times)
    else:  # absolute positions, the same for every design (waypoints: reach checked below)
        shape = spec.template.evaluate(times)
    velocity = np.ascontiguousarray(shape.velocity)
    acceleration = np.ascontiguousarray(shape.acceleration)
    base = spec.base_manipulator()
    handled = np.zeros(count, dtype=bool)
    if fast and fast_path_applies(spec):
        values = {_attribute(key): np.asarray(columns[key], dtype=float) for key in spec.keys}
        stacked = stacked_models(base, values, DEFAULT_LIMITS)
        clear = stacked.clear
        block.base_joints[:] = stacked.base_joints
        block.offsets[:] = stacked.platform_joint_offsets
        block.ranges[:] = stacked.packed[:, ka.C_JOINT_LIMITS : ka.C_JOINT_LIMITS + 6].reshape(
            count, 3, 2
        )
        if spec.relative:
            # shape.position is exactly 0 + displacement: start + displacement, as evaluate.
            block.position[:] = stacked.central_position[:, None, :] + shape.position
        else:
            block.position[:] = shape.position
        started = time.perf_counter()
        if spec.trajectory["kind"] == "waypoints":
            _check_waypoints(stacked, np.array(spec.trajectory["points"], dtype=float), clear)
        others = tuple(k for k in _OTHER_CHECKS if not (allow_limits and k == kernel.R_LIMIT))
        failures = _kernel_runs(stacked, block, velocity, acceleration, clear, others)
        if clock is not None:
            clock["kernel"] = clock.get("kernel", 0.0) + time.perf_counter() - started
        for d, report in failures.items():
            error[d] = _pose_error(stacked, d, report, block.position[d], times)
        solved[:] = clear & np.all(np.abs(block.force) <= FORCE_LIMIT, axis=(1, 2))
        handled = solved | np.array([bool(text) for text in error])
    for d in np.flatnonzero(~handled):
        design = int(ids[d])
        values = {key: columns[key][d] for key in spec.keys}
        try:
            _ordinary(spec, design, values, times, block, d, allow_limits)
            solved[d] = True
        except Upu3Error as failure:
            error[d] = str(failure)
    metrics = design_metrics(
        times,
        block.force,
        block.joint_position[..., 2],
        block.joint_velocity[..., 2],
        block.holding,
        leg_condition(block.position, block.base_joints, block.offsets),
    )
    metrics["limit_samples"] = limit_samples(block.joint_position, block.ranges)
    rows: dict[str, list] = {"reachable": solved.tolist(), "error": error}
    for name in METRICS:
        if name not in rows:
            rows[name] = np.where(solved, metrics[name], np.nan).tolist()
    extra = [name for name in spec.metrics if name not in METRICS]
    if extra:  # the structural sections: each design's extremes over the motion
        structural = {name: [math.nan] * count for name in extra}
        for d in np.flatnonzero(solved):
            values = {key: columns[key][d] for key in spec.keys}
            design = Manipulator.from_mapping(spec.design_data(values), f"design {ids[d]}")
            piece = SimpleNamespace(
                position=block.position[d], velocity=velocity, acceleration=acceleration,
                force=block.force[d], time=times,
            )  # fmt: skip
            summary = structure_summary(design, structural_columns(design, piece), times)
            for name in extra:
                value = summary[name]["value"]
                structural[name][d] = math.inf if value is None else value  # None: no push
        rows.update(structural)
    return rows
