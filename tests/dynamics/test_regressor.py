"""The regressor: ``Y @ theta`` is the inverse dynamics of both methods and both engines,
and the base parameters reproduce the forces of states they were not drawn from."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import upu3
from upu3.analysis.sampling import random_manipulator


def _random_case(seed: int, axis: str, n: int = 12):
    rng = np.random.default_rng(seed)
    m = random_manipulator(rng, axis)
    m = dataclasses.replace(
        m,
        viscous_friction=tuple(rng.uniform(5.0, 80.0, 3)),
        coulomb_friction=tuple(rng.uniform(0.5, 20.0, 3)),
    )
    position = m.central_position + rng.uniform(-0.02, 0.02, (n, 3))
    velocity = rng.normal(0.0, 0.3, (n, 3))
    acceleration = rng.normal(0.0, 3.0, (n, 3))
    return m, position, velocity, acceleration


@pytest.mark.parametrize("engine", upu3.ENGINES)
@pytest.mark.parametrize("method", upu3.METHODS)
@pytest.mark.parametrize(("seed", "axis"), [(1, "vertical"), (2, "tangent"), (3, "random")])
def test_regressor_times_parameters_is_the_inverse_dynamics(method, engine, seed, axis):
    m, p, v, a = _random_case(seed, axis)
    y, names = upu3.regressor(m, p, v, a, method=method, engine=engine)
    theta, theta_names = upu3.parameters(m)
    assert names == theta_names and y.shape == (len(p), 3, len(theta))
    force = upu3.inverse_dynamics(m, p, v, a, method=method, engine=engine).force
    scale = np.max(np.abs(force))
    np.testing.assert_allclose(y @ theta, force, rtol=0, atol=1e-12 * scale)
    # The other method's forces too (one Y, whichever method builds it).
    other = "lagrange" if method == "recursive" else "recursive"
    force = upu3.inverse_dynamics(m, p, v, a, method=other, engine=engine).force
    np.testing.assert_allclose(y @ theta, force, rtol=0, atol=1e-12 * scale)


def test_parameters_are_named_as_the_file_and_read_back():
    m, *_ = _random_case(4, "vertical")
    theta, names = upu3.parameters(m)
    assert names[:2] == ("mass.cylinder", "mass.cylinder * mass.cylinder_com")
    assert "actuators.coulomb[C]" in names and "mass.platform" in names
    assert theta[1] == m.cylinder_mass * m.cylinder_com
    from upu3.dynamics.regressor import manipulator_with

    again = manipulator_with(upu3.Manipulator(), theta)
    np.testing.assert_allclose(upu3.parameters(again)[0], theta, rtol=1e-15)


@pytest.mark.parametrize("axis", ["vertical", "tangent"])
def test_base_parameters_reproduce_forces_of_other_states(axis):
    m, p, v, a = _random_case(5, axis, n=40)
    base = upu3.base_parameters(m, seed=1)
    theta, names = upu3.parameters(m)
    y, _ = upu3.regressor(m, p, v, a)
    w = y.reshape(-1, len(theta))
    # The forces are the independent columns times the base parameters, at states the
    # base parameters were not computed from.
    np.testing.assert_allclose(
        w[:, base.independent] @ (base.matrix @ theta), w @ theta, rtol=0,
        atol=1e-10 * np.max(np.abs(w @ theta)),
    )  # fmt: skip
    assert np.linalg.matrix_rank(w[:, base.independent]) == base.rank < len(theta)
    # The cylinder turns about its fixed joint A2: its mass alone does no work.
    assert not base.identifiable[names.index("mass.cylinder")]
    assert all(base.identifiable[names.index(f"actuators.viscous[{leg}]")] for leg in "ABC")
    assert len(set(base.names)) == base.rank
