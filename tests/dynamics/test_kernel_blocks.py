"""The recursive kernel by blocks of samples (:mod:`upu3.dynamics.kernel.blocks`): the same
numbers, bit for bit, as one sample at a time whatever the block boundaries; a block in
which a check would record anything computed again sample by sample, so that the report
is the per-sample one; and within 1e-12 of the NumPy reference."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_kernel import reference_inverse_dynamics

import upu3
from upu3.conditioning import actuation_condition
from upu3.dynamics import kernel
from upu3.dynamics.kernel import MODULES, PER_SAMPLE, blocks, rebind


def _combined(m, n):
    motion = upu3.paper_motion("combined", m)
    times = upu3.uniform_times(motion.duration, n)
    return times, motion.evaluate(times)


def _run(packed, p, v, a, start, stop, reactions):
    """The recursive batch entry on samples start:stop: reactions=False runs the blocks,
    reactions=True every sample one at a time (the blocks' fallback)."""
    n = len(p)
    outputs = [np.full((n, 3, 3), -7.0) for _ in range(3)] + [np.full((n, 3), -7.0)]
    legs = [np.empty((n if reactions else 1, 3, 3)) for _ in range(6)]
    extra = (*legs, np.empty((n if reactions else 1, 3)), np.empty((n if reactions else 1, 3)))
    report = kernel.new_report()
    kernel.compiled()["recursive"](
        packed.array, p, v, a, *outputs, *extra, report, start, stop, True, reactions
    )
    return outputs, report


def _cases(m, n):
    """(name, model, condition limits, position, velocity, acceleration): a clean motion,
    and one for each check a block must leave to the per-sample path."""
    _, s = _combined(m, n)
    p, v, a = np.ascontiguousarray(s.position), s.velocity, s.acceleration
    per_sample, _ = _run(kernel.PackedModel.from_model(m.model), p, v, a, 0, n, True)
    phi10 = np.degrees(per_sample[0][:, :, 0])
    stroke = per_sample[0][:, :, 2]
    legs = p[:, None, :] + m.platform_joint_offsets - m.base_joints
    conditions = actuation_condition(legs / np.linalg.norm(legs, axis=-1, keepdims=True))
    limits = upu3.ConditionLimits()
    friction = dataclasses.replace(
        m, viscous_friction=(400.0, 250.0, 600.0), coulomb_friction=(30.0, 75.0, 15.0)
    )
    angles = dataclasses.replace(
        m, limits=dataclasses.replace(m.limits, phi10_deg=tuple(np.quantile(phi10, [0.1, 0.9])))
    )
    strokes = dataclasses.replace(
        m, limits=dataclasses.replace(m.limits, stroke=tuple(np.quantile(stroke, [0.05, 0.95])))
    )
    warned = upu3.ConditionLimits(warning=float(np.median(conditions)))
    bad_p, bad_a = p.copy(), a.copy()
    bad_p[n // 2, 1] = np.nan
    bad_a[n // 2 + 20, 0] = np.inf
    bad_a[n // 3, 2] = 1e300  # forces beyond the force limit
    return [
        ("clean", m, limits, p, v, a),
        ("friction", friction, limits, p, v, a),
        ("angle limits", angles, limits, p, v, a),
        ("stroke limits", strokes, limits, p, v, a),
        ("warnings", m, warned, p, v, a),
        ("not finite, beyond the force limit", m, limits, bad_p, v, bad_a),
    ]


def test_blocks_give_the_per_sample_numbers_whatever_the_boundaries(paper_manipulator):
    n = 9 * blocks.BLOCK + 5
    for name, m, limits, p, v, a in _cases(paper_manipulator, n):
        packed = kernel.PackedModel.from_model(m.model, limits)
        expected, expected_report = _run(packed, p, v, a, 0, n, True)
        # Reactions add a fallback for a pose without two held directions (nan here).
        expected_report[kernel.R_FALLBACK] = -1.0
        for start in range(blocks.BLOCK):  # every placement of the block boundaries
            stop = n - start // 2
            got, report = _run(packed, p, v, a, start, stop, False)
            for value, reference in zip(got, expected, strict=True):
                assert np.array_equal(value[start:stop], reference[start:stop], equal_nan=True)
                assert np.all(value[:start] == -7.0) and np.all(value[stop:] == -7.0)
            if start == 0 and stop == n:
                assert np.array_equal(report, expected_report, equal_nan=True), name
            assert report[kernel.R_ANY] == (name != "clean" and name != "friction"), name
        if name != "clean" and name != "friction":  # something found, as one sample at a time
            found = expected_report[[kernel.R_NONFINITE, kernel.R_LIMIT, kernel.R_FORCE]]
            found = np.append(found, expected_report[kernel.R_ACTUATION_WARNING])
            assert found.max() >= 0.0, name


def test_blocks_are_the_reference_within_1e_12(paper_manipulator):
    m = dataclasses.replace(
        paper_manipulator, viscous_friction=(400.0, 250.0, 600.0), coulomb_friction=30.0
    )
    times, s = _combined(m, 12 * blocks.BLOCK + 3)
    args = (m, s.position, s.velocity, s.acceleration)
    got = upu3.inverse_dynamics(*args, times=times, reactions=False)
    expected = reference_inverse_dynamics(*args, times=times, reactions=False)
    for name in ("force", "joint_position", "joint_velocity", "joint_acceleration"):
        value, reference = getattr(got, name), getattr(expected, name)
        scale = np.abs(reference).max(axis=tuple(range(1, reference.ndim)), keepdims=True)
        assert np.all(np.abs(value - reference) <= 1e-12 * scale), name


def _plain(name):
    """A block function as plain Python (its callees too), on the arrays given."""
    namespace = {}
    for module in MODULES:
        namespace.update(vars(module))
    for key, function in PER_SAMPLE.items():
        namespace[key] = rebind(getattr(function, "py_func", function), namespace)
    return namespace[name]


def test_a_block_is_clean_unless_a_check_would_record_something(paper_manipulator):
    m = paper_manipulator
    _, s = _combined(m, blocks.BLOCK)
    p, v, a = np.ascontiguousarray(s.position), s.velocity, s.acceleration
    inputs, arithmetic, clean = (
        _plain("_block_inputs"), _plain("_recursive_block"), _plain("_block_clean")
    )  # fmt: skip
    legs = p[:, None, :] + m.platform_joint_offsets - m.base_joints
    conditions = actuation_condition(legs / np.linalg.norm(legs, axis=-1, keepdims=True))
    for limits, expected in (
        (upu3.ConditionLimits(), True),
        (upu3.ConditionLimits(warning=float(conditions.max()) * (1 - 1e-9)), False),
    ):
        block = blocks.new_block()
        inputs(p, v, a, 0, block)
        arithmetic(kernel.PackedModel.from_model(m.model, limits).array, block)
        assert bool(clean(block)) is expected
    for array, index in ((p, (3, 0)), (v, (5, 2)), (a, (7, 1))):
        bad = array.copy()
        bad[index] = np.inf
        block = blocks.new_block()
        inputs(*[bad if x is array else x for x in (p, v, a)], 0, block)
        with np.errstate(invalid="ignore"):  # numpy's scalars warn of inf - inf
            arithmetic(kernel.PackedModel.from_model(m.model).array, block)
        assert not clean(block)


@pytest.mark.parametrize("threads", [2, 3])
def test_threads_give_the_blocks_numbers(paper_manipulator, threads):
    m = paper_manipulator
    times, s = _combined(m, 5 * 2048 + 3)
    args = (m, s.position, s.velocity, s.acceleration)
    one = upu3.inverse_dynamics(*args, times=times, reactions=False)
    more = upu3.inverse_dynamics(*args, times=times, reactions=False, threads=threads)
    for name in ("force", "joint_position", "joint_velocity", "joint_acceleration"):
        assert np.array_equal(getattr(one, name), getattr(more, name)), name


def test_a_changed_block_size_compiles_anew(monkeypatch):
    # numba freezes a module's constants into the machine code: the cache key holds them.
    key = kernel.source_key()
    monkeypatch.setattr(blocks, "BLOCK", 2 * blocks.BLOCK)
    assert kernel.source_key() != key
