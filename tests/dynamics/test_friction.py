"""The actuators' friction: the energy balance with the dissipation, the two engines and
the two methods agree, the file's keys read, written and refused."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import one_line_error, run
from physics import energy_rate, leg_geometry

import upu3
from upu3.analysis.sampling import random_manipulator, random_motion

VISCOUS = (400.0, 250.0, 600.0)  # N s/m
COULOMB = (30.0, 75.0, 15.0)  # N


def _rubbing(seed: int, axis: str = "vertical") -> tuple[upu3.Manipulator, upu3.CosineMotion]:
    rng = np.random.default_rng(seed)
    m = random_manipulator(rng, axis)
    m = dataclasses.replace(m, viscous_friction=VISCOUS, coulomb_friction=COULOMB)
    return m, random_motion(rng, m)


@pytest.mark.parametrize("engine", upu3.ENGINES)
@pytest.mark.parametrize("method", upu3.METHODS)
@pytest.mark.parametrize(("seed", "axis"), [(3, "vertical"), (4, "tangent")])
def test_power_is_energy_rate_plus_dissipation(method, engine, seed, axis):
    """sum_i f_i v32_i = dE/dt + sum_i (viscous_i v32_i^2 + coulomb_i |v32_i|): the
    actuators' power goes into the bodies' energy and into the heat of their friction."""
    m, motion = _rubbing(seed, axis)
    t = np.linspace(0.0, motion.duration, 21)
    result = upu3.solve_motion(m, motion, t, method=method, engine=engine)
    samples = motion.evaluate(t)
    _, d_dot, e, _, _ = leg_geometry(m, samples.position, samples.velocity)
    v32 = np.sum(e * d_dot, -1)  # the legs lengthen at the slider's rate
    heat = np.sum(np.array(VISCOUS) * v32**2 + np.array(COULOMB) * np.abs(v32), 1)
    assert np.max(heat) > 1.0  # the friction matters at this motion's speeds
    np.testing.assert_allclose(
        result.power.sum(1), energy_rate(m, motion, t) + heat, rtol=0, atol=1e-7
    )
    np.testing.assert_allclose(result.power, result.force * result.joint_velocity[:, :, 2])


@pytest.mark.parametrize("method", upu3.METHODS)
def test_engines_agree_and_reactions_stay_the_rigid_bodies(method):
    m, motion = _rubbing(5, "random")
    rigid = dataclasses.replace(m, viscous_friction=0.0, coulomb_friction=0.0)
    t = np.linspace(0.0, motion.duration, 15)
    compiled = upu3.solve_motion(m, motion, t, method=method, engine="compiled")
    reference = upu3.solve_motion(m, motion, t, method=method, engine="reference")
    np.testing.assert_allclose(compiled.force, reference.force, rtol=1e-12, atol=1e-10)
    without = upu3.solve_motion(rigid, motion, t, method=method, engine="compiled")
    v32 = without.joint_velocity[:, :, 2]
    expected = without.force + np.array(VISCOUS) * v32 + np.array(COULOMB) * np.sign(v32)
    np.testing.assert_allclose(compiled.force, expected, rtol=1e-13, atol=1e-11)
    # The friction acts between cylinder and piston: the joints carry the rigid bodies'.
    np.testing.assert_allclose(
        compiled.reactions.base_force, without.reactions.base_force, rtol=1e-13, atol=1e-11
    )
    # At rest, sign(0) = 0: no friction.
    at_rest = np.zeros((1, 3))
    pose = m.central_position[None]
    for engine in upu3.ENGINES:
        static = upu3.inverse_dynamics(m, pose, at_rest, at_rest, method=method, engine=engine)
        alone = upu3.inverse_dynamics(rigid, pose, at_rest, at_rest, method=method, engine=engine)
        np.testing.assert_array_equal(static.force, alone.force)


def test_sizing_and_solver_include_friction():
    m, motion = _rubbing(6)
    t = np.linspace(0.0, motion.duration, 11)
    result = upu3.solve_motion(m, motion, t)
    rigid = dataclasses.replace(m, viscous_friction=0.0, coulomb_friction=0.0)
    assert not np.allclose(result.force, upu3.solve_motion(rigid, motion, t).force)
    sizing = result.summary()
    for k, leg in enumerate(upu3.LEG_NAMES):
        assert sizing[leg].peak_force == np.max(np.abs(result.force[:, k]))
    samples = motion.evaluate(t)
    solver = upu3.Solver(m)
    np.testing.assert_allclose(
        solver.forces(samples.position, samples.velocity, samples.acceleration),
        result.force, rtol=1e-13, atol=1e-11,
    )  # fmt: skip
    one = solver.forces(samples.position[4], samples.velocity[4], samples.acceleration[4])
    np.testing.assert_allclose(one, result.force[4], rtol=1e-13, atol=1e-11)


def test_friction_keys_read_written_and_refused(capsys, tmp_path):
    m = upu3.Manipulator.from_mapping({"actuators": {"viscous": [1.0, 2.0, 3.0], "coulomb": 4}})
    assert m.viscous_friction == (1.0, 2.0, 3.0) and m.coulomb_friction == 4.0
    np.testing.assert_array_equal(m.model.coulomb_friction, [4.0, 4.0, 4.0])
    again = upu3.Manipulator.from_mapping(__import__("tomllib").loads(m.to_toml()))
    assert again.viscous_friction == m.viscous_friction
    assert again.coulomb_friction == m.coulomb_friction
    assert not upu3.Manipulator().model.has_friction
    for text, words in (
        ("coulomb = -1.0", "actuators.coulomb = -1.0: must be >= 0"),
        ("viscous = [1.0, 2.0]", "expected one number or three"),
        ('viscous = "high"', "expected a number"),
        ("visous = 1.0", "did you mean 'viscous'"),
    ):
        path = tmp_path / "m.toml"
        path.write_text(f"[actuators]\n{text}\n")
        status, out, err = run(capsys, "config", "--config", str(path))
        one_line_error(status, out, err)
        assert words in err, err


def test_verify_counts_the_heat_of_friction():
    """upu3 verify's energy balance holds with friction: the heat is not a disagreement."""
    from upu3.analysis.verify import ENERGY_TOLERANCE, energy_residual

    m, motion = _rubbing(7)
    t = np.linspace(0.0, motion.duration, 9)
    assert np.max(np.abs(energy_residual(m, motion, t, "recursive"))) < ENERGY_TOLERANCE


def test_forward_simulation_takes_viscous_friction_and_refuses_coulomb():
    """The forces of a motion with viscous friction, simulated forward with it, give the
    motion back; Coulomb friction is refused in one line (its jumps stall the integrator)."""
    from upu3.simulation.forces import ForceTable

    m = dataclasses.replace(upu3.Manipulator(base_axis="tangent"), viscous_friction=20.0)
    motion = upu3.paper_motion("combined", m)
    t = np.linspace(0.0, 0.5, 51)
    prescribed = upu3.solve_motion(m, motion, t, reactions=False)
    simulated = upu3.simulate(m, ForceTable(t, prescribed.force), times=t[::10], rtol=1e-9,
                              atol=1e-10)  # fmt: skip
    np.testing.assert_allclose(simulated.position, prescribed.position[::10], atol=1e-8)
    rigid = dataclasses.replace(m, viscous_friction=0.0)
    drifted = upu3.simulate(rigid, ForceTable(t, prescribed.force), times=t[-1:], rtol=1e-9,
                            atol=1e-10)  # fmt: skip
    assert np.max(np.abs(drifted.position[-1] - prescribed.position[-1])) > 1e-6
    with pytest.raises(upu3.ConfigError, match="actuators.coulomb .* does not take Coulomb"):
        upu3.simulate(dataclasses.replace(m, coulomb_friction=1.0), ForceTable(t, prescribed.force))
