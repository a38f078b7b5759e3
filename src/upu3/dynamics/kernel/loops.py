"""The compiled kernel's loops over the samples, for both methods: the batch loops that
fill preallocated outputs, and the single-sample calls of the control loop.

Per sample they run :func:`.recursive.recursive_sample` or
:func:`.lagrange.lagrange_sample` (inverse kinematics, every check of the reference, the
method), record the checks in the report (:mod:`.checks`) and store the outputs.
:func:`entry_points` makes them for :func:`upu3.dynamics.kernel.compiled` (and, uncompiled,
for the operation counter of ``tools/kernel_count.py``).
"""

from __future__ import annotations

import math

from .algebra import _friction, _joint_angles
from .blocks import BLOCK, _block_clean, _block_inputs, _recursive_block, _store_block, new_block
from .checks import (
    R_ANY,
    R_FALLBACK,
    _check,
    _check_force,
    _finish,
    _flag_nonfinite,
    _lagrange_limits,
    _recursive_limits,
    _reset,
)
from .lagrange import lagrange_reactions, lagrange_sample
from .recursive import recursive_reactions, recursive_sample

ENTRY_POINTS = (
    "recursive_batch", "lagrange_batch", "recursive_one", "lagrange_one", "recursive_samples",
)  # fmt: skip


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


def _recursive_range(
    model, position, velocity, acceleration, joint_position, joint_velocity,
    joint_acceleration, force, base_force, base_moment, slider_force, slider_moment,
    platform_force, platform_moment, couple, holding, report, start, stop, joints, reactions,
):  # fmt: skip
    """Samples ``start:stop`` of the recursive method, one at a time, into the outputs,
    their checks recorded in ``report`` (not reset)."""
    for n in range(start, stop):
        px, py, pz, vx, vy, vz, ax, ay, az = _inputs(report, position, velocity, acceleration, n)
        legs, angles, rigid, checks, statics = recursive_sample(
            model, px, py, pz, vx, vy, vz, ax, ay, az
        )
        f = _friction(model, rigid, legs[0][3], legs[1][3], legs[2][3])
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
            per_leg, magnitude, moment = recursive_reactions(model, rigid, statics)
            _store_reactions(
                base_force, base_moment, slider_force, slider_moment, platform_force,
                platform_moment, couple, holding, n, per_leg, magnitude, moment,
            )  # fmt: skip


def entry_points(source_key: int) -> dict[str, object]:
    """The loops, by name (:data:`ENTRY_POINTS`), as plain Python functions.

    Each reads ``source_key`` (a closure variable): numba keys its cache of an entry point
    on the entry's bytecode and closure, not on the functions it calls, so the key
    (:func:`upu3.dynamics.kernel.source_key`, a hash of the per-sample functions'
    sources) makes a changed per-sample function compile anew.
    """

    def recursive_batch(
        model, position, velocity, acceleration, joint_position, joint_velocity,
        joint_acceleration, force, base_force, base_moment, slider_force, slider_moment,
        platform_force, platform_moment, couple, holding, report, start, stop, joints, reactions,
    ):  # fmt: skip
        """Samples ``start:stop`` of the recursive method into the preallocated outputs;
        ``joints=False`` writes the forces alone, ``reactions=True`` the reactions too.
        ``report`` is reset first; returns whether it found anything (``R_ANY``).

        Without the reactions, by blocks of ``BLOCK`` samples (:mod:`.blocks`); a block
        in which a check would record anything, the reactions and the last samples short
        of a block, sample by sample (:func:`_recursive_range`)."""
        source_key  # noqa: B018  (read: numba's cache key holds it)
        _reset(report)
        block = new_block()
        n = start
        while n < stop:
            end = min(n + BLOCK, stop)
            if not reactions and end - n == BLOCK:
                _block_inputs(position, velocity, acceleration, n, block)
                _recursive_block(model, block)
                if _block_clean(block) and _store_block(
                    model, block, n, joint_position, joint_velocity, joint_acceleration,
                    force, joints,
                ):  # fmt: skip
                    n = end
                    continue
            _recursive_range(
                model, position, velocity, acceleration, joint_position, joint_velocity,
                joint_acceleration, force, base_force, base_moment, slider_force,
                slider_moment, platform_force, platform_moment, couple, holding, report, n,
                end, joints, reactions,
            )  # fmt: skip
            n = end
        _finish(report)
        return report[R_ANY] > 0.0

    def recursive_samples(
        model, position, velocity, acceleration, joint_position, joint_velocity,
        joint_acceleration, force, base_force, base_moment, slider_force, slider_moment,
        platform_force, platform_moment, couple, holding, report, start, stop, joints, reactions,
    ):  # fmt: skip
        """As :func:`recursive_batch`, every sample one at a time (the per-sample path
        alone: the benchmark's and the tests' comparison; compiled only when called)."""
        source_key  # noqa: B018  (read: numba's cache key holds it)
        _reset(report)
        _recursive_range(
            model, position, velocity, acceleration, joint_position, joint_velocity,
            joint_acceleration, force, base_force, base_moment, slider_force, slider_moment,
            platform_force, platform_moment, couple, holding, report, start, stop, joints,
            reactions,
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
        source_key  # noqa: B018  (read: numba's cache key holds it)
        _reset(report)
        for n in range(start, stop):
            px, py, pz, vx, vy, vz, ax, ay, az = _inputs(
                report, position, velocity, acceleration, n
            )
            legs, rigid, lam, checks, statics = lagrange_sample(
                model, px, py, pz, vx, vy, vz, ax, ay, az
            )
            f = _friction(model, rigid, legs[0][5], legs[1][5], legs[2][5])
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
        source_key  # noqa: B018  (read: numba's cache key holds it)
        _reset(report)
        px, py, pz = position[0], position[1], position[2]
        vx, vy, vz = velocity[0], velocity[1], velocity[2]
        ax, ay, az = acceleration[0], acceleration[1], acceleration[2]
        _flag_nonfinite(report, 0, px, py, pz, vx, vy, vz, ax, ay, az)
        legs, angles, rigid, checks, _ = recursive_sample(model, px, py, pz, vx, vy, vz, ax, ay, az)
        f = _friction(model, rigid, legs[0][3], legs[1][3], legs[2][3])
        _check(model, report, 0, checks)
        _recursive_limits(model, report, 0, angles, checks)
        force[0], force[1], force[2] = f
        _finish(report)
        return report[R_ANY] > 0.0

    def lagrange_one(model, position, velocity, acceleration, force, report):
        """As :func:`recursive_one`, by Lagrange's method."""
        source_key  # noqa: B018  (read: numba's cache key holds it)
        _reset(report)
        px, py, pz = position[0], position[1], position[2]
        vx, vy, vz = velocity[0], velocity[1], velocity[2]
        ax, ay, az = acceleration[0], acceleration[1], acceleration[2]
        _flag_nonfinite(report, 0, px, py, pz, vx, vy, vz, ax, ay, az)
        legs, rigid, _, checks, _ = lagrange_sample(model, px, py, pz, vx, vy, vz, ax, ay, az)
        f = _friction(model, rigid, legs[0][5], legs[1][5], legs[2][5])
        _check(model, report, 0, checks)
        _lagrange_limits(model, report, 0, legs)
        force[0], force[1], force[2] = f
        _finish(report)
        return report[R_ANY] > 0.0

    return {name: value for name, value in locals().items() if name in ENTRY_POINTS}
