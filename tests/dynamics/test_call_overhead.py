"""The Python around the kernel, cut for one-sample calls (issue 24: ``Solver.forces`` and
``inverse_dynamics`` of one sample): the kernel's machine code called without numba's
dispatcher where the arrays are of the types it was compiled for, the dispatcher
otherwise, with the same results bit for bit (the speed itself is measured in
benchmarks/bench_kernel.py, never here)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import upu3
from upu3.dynamics import batch, kernel
from upu3.dynamics.result import InverseDynamicsResult, assembled

METHODS = tuple(upu3.METHODS)


def _samples(m, n):
    motion = upu3.paper_motion("combined", m)
    s = motion.evaluate(np.linspace(0.0, motion.duration, n))
    return s.position, s.velocity, s.acceleration


@pytest.mark.parametrize("method", METHODS)
def test_solver_forces_by_machine_code_are_the_dispatcher_s(paper_manipulator, method):
    p, v, a = _samples(paper_manipulator, 7)
    fast = upu3.Solver(paper_manipulator, method=method)
    assert fast._one_code is not None  # found, and taken for plain float64 arrays
    dispatched = upu3.Solver(paper_manipulator, method=method)
    dispatched._one_code = None  # every call through numba's dispatcher
    late = upu3.Solver(paper_manipulator, method=method, warmup=False)
    for i in range(7):
        expected = dispatched.forces(p[i], v[i], a[i])
        out = np.empty(3)
        assert fast.forces(p[i], v[i], a[i], out=out) is out
        np.testing.assert_array_equal(out, expected)
        np.testing.assert_array_equal(fast.forces(p[i], v[i], a[i]), expected)
        np.testing.assert_array_equal(late.forces(p[i], v[i], a[i]), expected)
    assert late._one_code is not None  # looked up at its first call
    with pytest.raises(upu3.MotionError, match="out: expected"):  # still refused
        fast.forces(p[0], v[0], a[0], out=np.empty(3, dtype=np.float32))


def test_a_refused_pose_is_refused_alike_by_machine_code(paper_manipulator):
    solver = upu3.Solver(paper_manipulator)
    with pytest.raises(upu3.MotionError, match="position") as fast:
        solver.forces(np.array([np.nan, 0.0, 0.5]), np.zeros(3), np.zeros(3))
    solver._one_code = None
    with pytest.raises(upu3.MotionError, match="position") as dispatched:
        solver.forces(np.array([np.nan, 0.0, 0.5]), np.zeros(3), np.zeros(3))
    assert str(fast.value) == str(dispatched.value)


@pytest.mark.parametrize("method", METHODS)
def test_the_batch_loop_by_machine_code_is_the_dispatcher_s(paper_manipulator, method, monkeypatch):
    p, v, a = _samples(paper_manipulator, 5)
    monkeypatch.setattr(batch, "_MACHINE_CODE", {})
    first = upu3.inverse_dynamics(paper_manipulator, p, v, a, method=method)  # dispatcher
    entry, code = batch._MACHINE_CODE[method]
    assert entry is kernel.compiled()[method] and code is not entry
    again = upu3.inverse_dynamics(paper_manipulator, p, v, a, method=method)  # machine code
    for field in ("force", "joint_position", "joint_velocity", "joint_acceleration"):
        np.testing.assert_array_equal(getattr(again, field), getattr(first, field))
    np.testing.assert_array_equal(again.reactions.holding_moment, first.reactions.holding_moment)


def test_a_kernel_entry_put_in_place_is_called(paper_manipulator, monkeypatch):
    # A benchmark times the batch loop by putting a wrapper in the kernel's entries: the
    # machine code found for the dispatcher before must not bypass it.
    p, v, a = _samples(paper_manipulator, 3)
    upu3.inverse_dynamics(paper_manipulator, p, v, a)
    entries, calls = kernel.compiled(), []
    dispatcher = entries["recursive"]

    def timed(*args):
        calls.append(len(args))
        return dispatcher(*args)

    monkeypatch.setitem(entries, "recursive", timed)
    upu3.inverse_dynamics(paper_manipulator, p, v, a)
    upu3.inverse_dynamics(paper_manipulator, p, v, a)
    assert len(calls) == 2


def test_a_result_assembled_is_the_dataclass_s(paper_manipulator):
    p, v, a = _samples(paper_manipulator, 3)
    result = upu3.inverse_dynamics(paper_manipulator, p, v, a, method="lagrange")
    fields = {f.name: getattr(result, f.name) for f in dataclasses.fields(result)}
    made = InverseDynamicsResult(**fields)
    assert type(result) is InverseDynamicsResult and vars(result).keys() == vars(made).keys()
    assert result.model is paper_manipulator.model and result.multipliers is not None
    del fields["model"]
    with pytest.raises(TypeError, match="InverseDynamicsResult"):
        assembled(InverseDynamicsResult, fields)


def _fields(result):
    return {f.name: getattr(result, f.name) for f in dataclasses.fields(result)}


@pytest.mark.parametrize("method", METHODS)
def test_a_plain_call_skips_the_pieces_with_the_same_result(paper_manipulator, method, monkeypatch):
    # A call of one piece, no times, by the kernel with a clean report is its result: the
    # generator of pieces (solve_pieces) is not run, and the numbers are those it gives.
    from upu3.dynamics import api

    p, v, a = _samples(paper_manipulator, 4)
    for reactions in (False, True):
        for arrays in ((p, v, a), (p[1], v[1], a[1])):
            ordinary = upu3.inverse_dynamics(  # chunk given: the ordinary path
                paper_manipulator, *arrays, method=method, reactions=reactions, chunk=1 << 20
            )
            with monkeypatch.context() as patch:
                patch.setattr(api, "solve_pieces", None)  # would fail if called
                plain = upu3.inverse_dynamics(
                    paper_manipulator, *arrays, method=method, reactions=reactions
                )
            assert plain.model is paper_manipulator.model and len(plain) == len(ordinary)
            for name, value in _fields(ordinary).items():
                if isinstance(value, np.ndarray):
                    np.testing.assert_array_equal(_fields(plain)[name], value, err_msg=name)
                elif name == "reactions" and value is not None:
                    for part, values in vars(value).items():
                        np.testing.assert_array_equal(getattr(plain.reactions, part), values)
                else:
                    assert _fields(plain)[name] == value, name


def test_a_call_with_something_to_say_takes_the_ordinary_path(paper_manipulator):
    # A pose beyond the joint limits, a near-singular one and a force beyond the limit are
    # worded by the ordinary path (the plain one gives way), in its words.
    p, v, a = _samples(paper_manipulator, 2)
    strict = upu3.ConditionLimits(warning=1.0)  # every pose warns
    with pytest.warns(upu3.NearSingularWarning) as caught:
        upu3.inverse_dynamics(paper_manipulator, p, v, a, condition_limits=strict)
    assert caught[0].filename == __file__  # the caller's line, as before
    with pytest.raises(upu3.MotionError, match="force f_"):
        upu3.inverse_dynamics(paper_manipulator, p, v, a * 1e15)
