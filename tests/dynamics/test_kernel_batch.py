"""The compiled kernel's batch work: Lagrange's joint reactions in the kernel, the checks the
kernel makes in its threads (non-finite samples, forces beyond the limit), and how threads
share a batch (blocks taken in turn, reports merged in order)."""

from __future__ import annotations

import threading
import time
import warnings

import numpy as np
import pytest
from test_kernel import kernel_count, reference_inverse_dynamics

import upu3
from upu3.conditioning import actuation_condition
from upu3.dynamics import FORCE_LIMIT, batch, core, kernel, lagrange
from upu3.dynamics import samples as checked_samples
from upu3.dynamics import threads as kernel_threads

REACTIONS = (
    "base_force", "base_moment", "slider_force", "slider_moment", "platform_force",
    "platform_moment", "couple", "holding_moment",
)  # fmt: skip


def _combined(m, n):
    motion = upu3.paper_motion("combined", m)
    times = upu3.uniform_times(motion.duration, n)
    return times, motion.evaluate(times)


# ---------------------------------------------------------------------------- Lagrange's reactions
def test_lagrange_reactions_are_computed_by_the_kernel(paper_manipulator, monkeypatch):
    m = paper_manipulator
    times, s = _combined(m, 301)
    args = (m, s.position, s.velocity, s.acceleration)
    expected = reference_inverse_dynamics(*args, method="lagrange", times=times)

    def refuse(*_args, **_kwargs):
        raise AssertionError("the NumPy reactions were called")

    monkeypatch.setattr(lagrange, "_reactions", refuse)
    got = upu3.inverse_dynamics(*args, method="lagrange", times=times, reactions=True)
    scale = np.abs(expected.reactions.platform_force).max(axis=(1, 2))
    for name in REACTIONS:
        value, reference = getattr(got.reactions, name), getattr(expected.reactions, name)
        shape = (-1,) + (1,) * (reference.ndim - 1)
        assert np.all(np.abs(value - reference) <= 1e-12 * scale.reshape(shape)), name
    # The vertical case's yaw moment at t = 0 (docs/theory.md#reference-values: +6.100 N m), by the
    # kernel.
    vertical = upu3.solve_motion(m, upu3.paper_motion("vertical", m), [0.0], method="lagrange")
    np.testing.assert_allclose(vertical.yaw_moment, [6.100], atol=5e-4)


def test_lagrange_reactions_are_counted(paper_manipulator):
    forces = kernel_count.count_operations(paper_manipulator, "lagrange")
    every = kernel_count.count_operations(paper_manipulator, "lagrange", reactions=True)
    # The momentum rates of the two bodies of three legs: more trigonometry and products.
    assert every["total"] > forces["total"] + 1000
    assert every["sin"] > forces["sin"] and every["mul"] > forces["mul"]


# ---------------------------------------------------------------------------- checks in the kernel
@pytest.mark.parametrize("method", ["recursive", "lagrange"])
def test_kernel_flags_forces_beyond_the_limit(paper_manipulator, method):
    m = paper_manipulator
    n = 12 * kernel_threads.MIN_SAMPLES_PER_THREAD
    _, s = _combined(m, n)
    acceleration = s.acceleration.copy()
    late = n - 100  # in the last block of a shared batch
    acceleration[late, 2] = 10.0 * FORCE_LIMIT / m.platform_mass
    acceleration[late + 5, 2] = 1e300  # forces overflow to inf later: the first is named
    packed = batch.packed_model(m.model, upu3.ConditionLimits())
    for threads in (1, 2, 3):
        prepared = upu3.Solver(m, method=method, threads=threads)
        forces = prepared.forces(s.position, s.velocity, acceleration)  # not refused here
        assert abs(forces[late]).max() > FORCE_LIMIT
        result, within = batch.solve_batch(
            packed, method, s.position, s.velocity, acceleration, threads=threads
        )
        assert not within and np.array_equal(result.force, forces)
        _, within = batch.solve_batch(
            packed, method, s.position, s.velocity, s.acceleration, threads=threads
        )
        assert within
        outputs = [np.empty((n, 3, 3)) for _ in range(3)] + [np.empty((n, 3))]
        extra = (np.empty((n, 9)),) if method == "lagrange" else ()
        before = (packed.array, s.position, s.velocity, acceleration, *outputs, *extra,
                  *batch._UNUSED_REACTIONS)  # fmt: skip
        entry = kernel.compiled()[method]
        report = kernel_threads.run_batch(
            entry, before, (True, False), n, threads, kernel.new_report()
        )
        assert report[kernel.R_FORCE] == late
        assert report[kernel.R_ANY] == 0.0  # not a check the prepared solver refuses


def test_inverse_dynamics_leaves_the_sample_scans_to_the_kernel(paper_manipulator, monkeypatch):
    m = paper_manipulator
    times, s = _combined(m, 200)
    calls = []

    def counted(function):
        def wrapper(*args, **kwargs):
            calls.append(function.__name__)
            return function(*args, **kwargs)

        return wrapper

    monkeypatch.setattr(checked_samples, "as_samples", counted(checked_samples.as_samples))
    monkeypatch.setattr(core, "checked_batch", counted(core.checked_batch))
    for method in ("recursive", "lagrange"):
        upu3.inverse_dynamics(m, s.position, s.velocity, s.acceleration, method=method, times=times)
    assert calls == []
    position = s.position.copy()
    position[150, 1] = np.nan
    with pytest.raises(upu3.MotionError, match=r"position\[150, 1\] = nan: must be finite"):
        upu3.inverse_dynamics(m, position, s.velocity, s.acceleration, times=times)


def test_faults_are_named_in_the_reference_order(paper_manipulator):
    # The kernel path defers the finiteness scan of float64 samples; whatever else is
    # wrong, the first fault named is the one the reference names.
    m = paper_manipulator
    times, s = _combined(m, 40)
    p, v, a = s.position.copy(), s.velocity.copy(), s.acceleration.copy()
    p[30, 0] = np.nan
    bad_time = times.copy()
    bad_time[3] = np.inf
    for method in ("recursive", "lagrange"):
        cases = (
            ((p, v, a), {"times": times}),
            ((p, v[:20], a), {}),
            ((p, v, a[:, :2]), {}),
            ((p, v, a), {"times": times[:10]}),
            ((p, v, a), {"times": bad_time}),
            ((p, v, a), {"condition_limits": 1e3}),
            ((p, v.tolist(), a), {}),
            ((p[:, 0], v, a), {}),
            ((s.position, v, a), {"times": bad_time}),
            ((s.position, v[:5], a), {"times": bad_time}),
            ((s.position, v, a), {"condition_limits": "tight"}),
        )
        for samples, options in cases:
            messages = []
            for function in (reference_inverse_dynamics, upu3.inverse_dynamics):
                with pytest.raises(upu3.MotionError) as raised:
                    function(m, *samples, method=method, reactions=False, **options)
                messages.append(str(raised.value))
            assert messages[0] == messages[1]


# ---------------------------------------------------------------------------- threads
def test_a_busy_thread_takes_fewer_blocks(paper_manipulator, monkeypatch):
    m = paper_manipulator
    n = 16 * kernel_threads.MIN_SAMPLES_PER_THREAD
    _, s = _combined(m, n)
    args = (m, s.position, s.velocity, s.acceleration)
    one = upu3.inverse_dynamics(*args, reactions=True, threads=1)
    entries = kernel.compiled()
    batch = entries["recursive"]
    done: dict[int, int] = {}
    main = threading.get_ident()

    def slowed(*args):
        start, stop = args[-4], args[-3]  # (..., report, start, stop, joints, reactions)
        if threading.get_ident() == main and not done.get(main):
            time.sleep(0.5)  # the calling thread's core is busy with something else
        done[threading.get_ident()] = done.get(threading.get_ident(), 0) + stop - start
        return batch(*args)

    monkeypatch.setitem(entries, "recursive", slowed)
    two = upu3.inverse_dynamics(*args, reactions=True, threads=2)
    assert sum(done.values()) == n and len(done) == 2
    assert done[main] <= n // 4  # the other thread took the blocks it could not
    for name in ("force", "joint_position", "joint_velocity", "joint_acceleration"):
        assert np.array_equal(getattr(one, name), getattr(two, name)), name
    for name in REACTIONS:
        assert np.array_equal(getattr(one.reactions, name), getattr(two.reactions, name)), name


@pytest.mark.parametrize("method", ["recursive", "lagrange"])
def test_warnings_merged_over_blocks_are_the_one_threads(paper_manipulator, method):
    # A warning level that about half the samples exceed, spread over every block: the
    # first sample named and the count are those of one thread, and the reference's. The
    # fewest samples that give three threads all their blocks (BLOCKS_PER_THREAD each).
    m = paper_manipulator
    n = 3 * kernel_threads.BLOCKS_PER_THREAD * kernel_threads.MIN_SAMPLES_PER_THREAD
    times, s = _combined(m, n)
    legs = s.position[:, None, :] + m.platform_joint_offsets - m.base_joints  # A1A4, frame 0
    units = legs / np.linalg.norm(legs, axis=-1, keepdims=True)
    conditions = actuation_condition(units)
    limits = upu3.ConditionLimits(warning=float(np.median(conditions)))
    beyond = int(np.count_nonzero(conditions > limits.warning))
    assert n // 3 < beyond < 2 * n // 3
    args = (m, s.position, s.velocity, s.acceleration)
    options = {"method": method, "times": times, "reactions": True, "condition_limits": limits}
    caught = []
    for function, threads in (
        (reference_inverse_dynamics, None),
        (upu3.inverse_dynamics, 1),
        (upu3.inverse_dynamics, 2),
        (upu3.inverse_dynamics, 3),
    ):
        with warnings.catch_warnings(record=True) as record:
            warnings.simplefilter("always")
            if threads is None:
                function(*args, **options)
            else:
                function(*args, **options, threads=threads)
        caught.append([_said(w.message) for w in record])
    assert all(messages == caught[0] for messages in caught)
    assert len(caught[0]) == 1 and f"; {beyond} sample(s) beyond the limit" in caught[0][0]


def _said(warning: Warning) -> str:
    """A warning's full sentence: a near-singular pose's detail, else its message."""
    return getattr(warning, "detail", None) or str(warning)
