"""A Solver ready at once: the constructor runs the kernel's entry points it will call, so
the first tick of a control loop compiles nothing (issue 25, item 7)."""

from __future__ import annotations

import numpy as np
import pytest

import upu3
from upu3.dynamics import compiled as compiled_module
from upu3.dynamics import kernel


@pytest.mark.parametrize("warmup", [True, False])
def test_the_constructor_runs_each_entry_point_once(monkeypatch, warmup):
    calls: list[str] = []
    entries = kernel.compiled()

    def counted(name):
        def call(*args):
            calls.append(name)
            return entries[name](*args)

        return call

    monkeypatch.setattr(
        compiled_module.kernel, "compiled", lambda: {name: counted(name) for name in entries}
    )
    m = upu3.Manipulator.paper()
    solver = upu3.Solver(m, warmup=warmup)
    assert calls == (["recursive_one", "recursive"] if warmup else [])
    # The warm-up left nothing behind: the solver's first answers are the usual ones.
    force = solver.forces(m.central_position, np.zeros(3), np.zeros(3))
    static = upu3.inverse_dynamics(m, m.central_position, np.zeros(3), np.zeros(3))
    np.testing.assert_array_equal(force, static.force[0])
    batch = solver.forces(np.tile(m.central_position, (2, 1)), np.zeros((2, 3)), np.zeros((2, 3)))
    np.testing.assert_array_equal(batch, static.force[[0, 0]])


def test_a_solver_whose_centre_breaks_its_limits_still_builds():
    # The warm-up pose is outside these limits: it is computed, never refused.
    m = upu3.Manipulator(limits={"stroke": [0.5, 0.9]})
    solver = upu3.Solver(m)
    with pytest.raises(upu3.LimitError):
        solver.forces(m.central_position, np.zeros(3), np.zeros(3))
