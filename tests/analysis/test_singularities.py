"""Free rotations, constraint and parallel singularities: one definition, every method.

The reference values come from tests/physics.py (geometry, couples and energies
written from first principles) and from virtual work computed here by finite
differences of the potential energy, never from upu3's own output.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
from conftest import one_line_error, run
from physics import base_axes, leg_geometry, mechanical_energy
from scipy.integrate import simpson
from scipy.interpolate import CubicSpline
from scipy.optimize import fsolve

import upu3
from upu3.analysis.mobility import mobility
from upu3.conditioning import ConditionLimits
from upu3.simulation.forces import ForceTable
from upu3.simulation.forward import SimulationError, free_axis, simulate

METHODS = list(upu3.METHODS)
TILTED = [[0.3, 0.0, -1.0]] * 3  # the example: three parallel, tilted base axes
T = np.linspace(0.0, 3.0, 301)
ALPHA = np.array([0.0, 2 * np.pi / 3, -2 * np.pi / 3])


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _radially_tilted(eps: float) -> upu3.Manipulator:
    """Base axes tilted by ``eps`` rad from the vertical, each towards its own leg: no
    longer parallel, so the legs hold the orientation, with couples of order 1 / eps."""
    radial = np.stack([np.cos(ALPHA), np.sin(ALPHA), np.zeros(3)], -1)
    axes = np.array([0.0, 0.0, -1.0]) * np.cos(eps) + radial * np.sin(eps)
    return upu3.Manipulator(base_axis=[tuple(a) for a in axes])


def _couple_condition(m: upu3.Manipulator, poses: np.ndarray) -> np.ndarray:
    """Frobenius condition number ``||C||_F ||C^-1||_F`` of the unit couples
    c_i ~ a (a.e) - e (tests/physics.py): the library's definition (docs/theory.md,
    reachability and singularities)."""
    _, _, e, _, _ = leg_geometry(m, poses, np.zeros_like(poses))
    a = base_axes(m)
    c = a * np.sum(a * e, -1, keepdims=True) - e
    c /= np.linalg.norm(c, axis=-1, keepdims=True)
    return np.linalg.cond(c, "fro")


def _held_potential(m, pose, axis, psi):
    """Potential energy with every slider held at its length at ``pose`` and the platform
    turned by each ``psi`` about ``axis`` through G (G found by a solve written here)."""
    _, _, _, _, held = leg_geometry(m, pose[None], np.zeros((1, 3)))
    energies = []
    for angle in psi:

        def gap(g, angle=angle):
            _, _, _, _, length = leg_geometry(
                m, g[None], np.zeros((1, 3)), np.array([angle]), np.zeros(1), axis
            )
            return length[0] - held[0]

        g = fsolve(gap, pose, xtol=1e-12)
        energies.append(
            mechanical_energy(m, g[None], np.zeros((1, 3)), np.array([angle]), np.zeros(1), axis)[0]
        )
    return np.array(energies)


# ---- item 10: the free rotation about the actual axis -------------------------------------


@pytest.mark.parametrize("base", ["vertical", "tilted"])
def test_parallel_base_axes_leave_their_common_axis_free_at_every_pose(base):
    m = upu3.Manipulator(base_axis="vertical" if base == "vertical" else TILTED)
    expected = _unit([0.0, 0.0, 1.0] if base == "vertical" else [-0.3, 0.0, 1.0])
    np.testing.assert_allclose(free_axis(m), expected, atol=1e-15)
    poses = m.central_position + np.random.default_rng(3).uniform(-0.05, 0.05, (20, 3))
    report = mobility(m, poses)
    assert np.all(report.constraint_rank == 2)
    for axes in report.free_rotation_axes:
        np.testing.assert_allclose(axes, [expected], atol=1e-12)
    # Every couple c_i ~ a (a.e) - e is normal to the common axis a.
    _, _, e, _, _ = leg_geometry(m, poses, np.zeros_like(poses))
    a = base_axes(m)
    couples = a * np.sum(a * e, -1, keepdims=True) - e
    np.testing.assert_allclose(couples @ expected, 0.0, atol=1e-15)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("base", ["vertical", "tilted"])
def test_holding_moment_is_about_the_free_axis_and_equals_virtual_work(method, base):
    """At rest the moment that holds the platform about the free axis a is the derivative
    of the potential energy along the motion that turns it about a with the sliders held:
    M da = dV. It lies along a (the couples carry every other component)."""
    m = upu3.Manipulator(base_axis="vertical" if base == "vertical" else TILTED)
    axis = _unit([0.0, 0.0, 1.0] if base == "vertical" else [-0.3, 0.0, 1.0])
    pose = m.central_position + np.array([0.02, -0.01, 0.03])
    h = 1e-4
    v = _held_potential(m, pose, axis, h * np.array([-2.0, -1.0, 1.0, 2.0]))
    expected = (v[0] - 8 * v[1] + 8 * v[2] - v[3]) / (12 * h)
    result = upu3.inverse_dynamics(m, pose, np.zeros(3), np.zeros(3), method=method)
    holding = result.holding_moment[0]
    np.testing.assert_allclose(holding @ axis, expected, rtol=1e-8)
    np.testing.assert_allclose(np.cross(holding, axis), 0.0, atol=1e-12)
    assert abs(expected) > 1.0  # the twisted legs do try to turn the platform


@pytest.mark.slow
def test_tilted_parallel_axes_simulate_the_rotation_about_their_axis():
    m = upu3.Manipulator(base_axis=TILTED)
    axis = _unit([-0.3, 0.0, 1.0])
    prescribed = upu3.solve_motion(m, upu3.paper_motion("combined", m), T)
    table = ForceTable(T, prescribed.force)
    holding = CubicSpline(T, prescribed.holding_moment @ axis)
    held = simulate(m, table, times=T, yaw_moment=lambda t: float(holding(t)))
    assert held.yaw_free
    np.testing.assert_allclose(held.free_axis, axis, atol=1e-15)
    np.testing.assert_allclose(held.position, prescribed.position, rtol=0, atol=1e-8)
    np.testing.assert_allclose(held.rotation, 0.0, atol=1e-8)
    free = simulate(m, table, (0.0, 2.0), times=np.linspace(0.0, 2.0, 21))
    assert np.max(np.abs(free.rotation)) > np.radians(30)  # without it, it turns, and far
    assert np.max(np.linalg.norm(free.position - prescribed.position[:201:10], axis=1)) > 0.01


@pytest.mark.slow
def test_energy_balance_turning_about_a_tilted_axis_under_an_applied_moment():
    """sum f_i v32_i + M psi' = d/dt (T + V), energies from tests/physics.py, with a platform
    whose inertia about the tilted axis, a^T I a, differs from its moment about z0."""
    m = upu3.Manipulator(base_axis=TILTED, platform_inertia=(0.1, 0.15, 0.2))
    prescribed = upu3.solve_motion(m, upu3.paper_motion("combined", m), T)
    t = np.linspace(0.0, 1.5, 3001)
    sim = simulate(
        m, ForceTable(T, prescribed.force), (0.0, 1.5), times=t, yaw_moment=lambda t: -2.0
    )
    axis = sim.free_axis
    np.testing.assert_allclose(sim.applied_moment, -2.0)
    energy = mechanical_energy(m, sim.position, sim.velocity, sim.rotation, sim.rotation_rate, axis)
    power = np.sum(sim.force * sim.slider_velocity, axis=1) + sim.applied_moment * sim.rotation_rate
    np.testing.assert_allclose(energy[-1] - energy[0], simpson(power, x=t), rtol=0, atol=1e-8)
    assert np.max(np.abs(sim.rotation)) > np.radians(30)
    _, d_dot, e, _, _ = leg_geometry(
        m, sim.position, sim.velocity, sim.rotation, sim.rotation_rate, axis
    )
    np.testing.assert_allclose(sim.slider_velocity, np.sum(e * d_dot, -1), atol=1e-12)


# ---- item 11: conditioning of the constraint couples ---------------------------------------


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("engine", upu3.ENGINES)
def test_nearly_vertical_axes_warn_and_the_couples_carry_the_moment(method, engine):
    """Tilted 1e-6 rad apart the legs hold the orientation, with couples of order 1e6 N m;
    the total moment they apply about z0 is the holding moment of the vertical case."""
    m = _radially_tilted(1e-6)
    pose = m.central_position
    condition = _couple_condition(m, pose[None])[0]
    assert 1e5 < condition < 1e7
    with pytest.warns(upu3.NearSingularWarning, match="constraint singularity") as record:
        result = upu3.inverse_dynamics(
            m, pose, np.zeros(3), np.zeros(3), method=method, engine=engine
        )
    assert f"condition number {condition:.3g}" in record[0].message.detail
    r = result.reactions
    np.testing.assert_allclose(r.holding_moment, 0.0, atol=0)
    assert np.max(np.abs(r.couple)) > 1e6
    vertical = upu3.inverse_dynamics(upu3.Manipulator.paper(), pose, np.zeros(3), np.zeros(3))
    carried = -r.platform_moment.sum(1)[0]  # the legs' couples on the platform
    np.testing.assert_allclose(carried[2], vertical.yaw_moment[0], rtol=1e-6)
    np.testing.assert_allclose(result.force, vertical.force, rtol=1e-9)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("eps", [1e-11, 3e-12])
@pytest.mark.parametrize("engine", upu3.ENGINES)
def test_axes_tilted_between_round_off_and_the_error_limit_are_refused(method, eps, engine):
    m = _radially_tilted(eps)
    assert _couple_condition(m, m.central_position[None])[0] > upu3.ConditionLimits().error
    with pytest.raises(upu3.SingularPoseError, match=r"sample 0: .*constraint singularity"):
        upu3.inverse_dynamics(
            m, m.central_position, np.zeros(3), np.zeros(3), method=method, engine=engine
        )
    with pytest.raises(SimulationError, match="initial_state: .*constraint singularity"):
        simulate(m, lambda t: np.zeros(3), (0.0, 1.0))


@pytest.mark.parametrize("method", METHODS)
def test_axes_parallel_to_round_off_are_free_and_held_from_outside(method):
    vertical = upu3.inverse_dynamics(
        upu3.Manipulator.paper(),
        upu3.Manipulator.paper().central_position,
        np.zeros(3),
        np.zeros(3),
    )
    m = _radially_tilted(1e-14)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = upu3.inverse_dynamics(
            m, m.central_position, np.zeros(3), np.zeros(3), method=method
        )
    np.testing.assert_allclose(
        result.holding_moment, vertical.holding_moment, rtol=1e-9, atol=1e-12
    )
    assert np.max(np.abs(result.reactions.couple)) < 1e3


@pytest.mark.slow
def test_simulation_stops_where_the_couples_reach_the_error_limit():
    m = _radially_tilted(1e-4)
    motion = upu3.CosineMotion(
        start=tuple(m.central_position), amplitude=(0.05, 0.05, -0.025), duration=3.0
    )
    samples = motion.evaluate(T)
    condition = _couple_condition(m, samples.position)
    limit = 0.5 * (condition[0] + condition.max())
    crossing = T[np.argmax(condition > limit)]
    loose = upu3.ConditionLimits(warning=1e6, error=1e6)
    prescribed = upu3.solve_motion(m, motion, T, condition_limits=loose)
    table = ForceTable(T, prescribed.force)
    with pytest.raises(SimulationError, match=r"at t = .*constraint singularity") as caught:
        simulate(m, table, condition_limits=upu3.ConditionLimits(warning=limit, error=limit))
    stopped = float(str(caught.value).split("at t = ")[1].split(" s")[0])
    assert crossing - 0.2 < stopped <= crossing  # the last accepted step before it
    with pytest.warns(upu3.NearSingularWarning, match="constraint singularity") as record:
        sim = simulate(
            m, table, times=T, condition_limits=upu3.ConditionLimits(warning=limit, error=1e6)
        )
    assert f"at t = {float(crossing)!r} s" in record[0].message.detail  # the first sample beyond
    np.testing.assert_allclose(sim.position, prescribed.position, atol=1e-8)


# ---- item 12: one parallel-singularity test, honoured by every method ----------------------


def _flat_manipulator():
    # Short pistons let the platform rise to the base plane, where the legs are coplanar.
    return upu3.Manipulator(piston_length=0.2, piston_com=0.1, piston_inertia=(0.02, 0.02, 0.001))


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("engine", upu3.ENGINES)
def test_parallel_singularity_limits_are_the_callers_for_every_method(method, engine):
    m = _flat_manipulator()
    pose = np.array([[0.0, 0.0, 1e-11]])
    _, _, e, _, _ = leg_geometry(m, pose, np.zeros((1, 3)))
    condition = np.linalg.cond(e[0], "fro")  # the library's definition
    assert condition > 1e10  # beyond the default error limit
    with pytest.raises(upu3.SingularPoseError, match=r"parallel singularity.*limit 1e\+10"):
        upu3.inverse_dynamics(m, pose, np.zeros(3), np.zeros(3), method=method, engine=engine)
    loose = upu3.ConditionLimits(warning=10 * condition, error=10 * condition)
    result = upu3.inverse_dynamics(
        m, pose, np.zeros(3), np.zeros(3), method=method, engine=engine, condition_limits=loose
    )
    other = upu3.inverse_dynamics(
        m,
        pose,
        np.zeros(3),
        np.zeros(3),
        method=[k for k in METHODS if k != method][0],
        condition_limits=loose,
        engine=engine,
    )
    np.testing.assert_allclose(result.force, other.force, rtol=1e-5)
    strict = upu3.ConditionLimits(warning=1e3, error=1e4)
    near = np.array([[0.0, 0.0, 3e-5]])  # condition about 1e5
    _, _, e, _, _ = leg_geometry(m, near, np.zeros((1, 3)))
    assert 1e4 < np.linalg.cond(e[0], "fro") < 1e6
    with pytest.raises(upu3.SingularPoseError, match=r"parallel singularity.*limit 1e\+04"):
        upu3.inverse_dynamics(
            m, near, np.zeros(3), np.zeros(3), method=method, engine=engine, condition_limits=strict
        )


def test_mobility_calls_a_parallel_singularity_what_inverse_dynamics_refuses():
    m = _flat_manipulator()
    poses = np.array([[0.0, 0.0, 1e-10], [0.0, 0.0, 1e-11]])  # condition ~3e9 and ~3e10
    report = mobility(m, poses, np.array([0.0, 1.0]))
    assert "parallel singularity at 1 of 2 samples, first at t = 1 s" in report.verdict()
    with pytest.warns(upu3.NearSingularWarning, match="coplanar"):
        upu3.inverse_dynamics(m, poses[:1], np.zeros(3), np.zeros(3))
    with pytest.raises(upu3.SingularPoseError, match="parallel singularity"):
        upu3.inverse_dynamics(m, poses[1:], np.zeros(3), np.zeros(3))


def test_condition_numbers_are_the_frobenius_ones_of_the_docs(rng):
    # Actuation and constraint conditions: ||M||_F ||M^-1||_F, from NumPy's inverse here.
    from upu3.conditioning import actuation_condition, constraint_condition, free_rotations

    rows = rng.normal(size=(50, 3, 3))
    rows /= np.linalg.norm(rows, axis=-1, keepdims=True)
    expected = np.linalg.cond(rows, "fro")
    np.testing.assert_allclose(actuation_condition(rows), expected, rtol=1e-10)
    np.testing.assert_allclose(constraint_condition(rows), expected, rtol=1e-10)
    assert np.all(np.linalg.cond(rows) <= expected * (1 + 1e-12))
    assert np.all(expected <= 3 * np.linalg.cond(rows) * (1 + 1e-12))
    # Three horizontal couples (vertical axes): z0 is free, and the condition is that of
    # the two held directions, (s1^2 + s2^2) / (s1 s2) of the singular values.
    flat = rows.copy()
    flat[..., 2] = 0.0
    flat /= np.linalg.norm(flat, axis=-1, keepdims=True)
    directions, free = free_rotations(flat)
    assert np.all(free[:, 2]) and not np.any(free[:, :2])
    np.testing.assert_allclose(np.abs(directions[:, 2, 2]), 1.0)
    s = np.linalg.svd(flat, compute_uv=False)
    held = (s[:, 0] ** 2 + s[:, 1] ** 2) / (s[:, 0] * s[:, 1])
    np.testing.assert_allclose(constraint_condition(flat), held, rtol=1e-10)
    coplanar = np.array([[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.6, 0.8, 0.0]]])
    assert actuation_condition(coplanar)[0] == np.inf


# --- check calls a pose singular where solve refuses it -----------------------------------


ALMOST_VERTICAL = "[joints]\nbase_axis = [[1e-11, 0, -1], [0, 0, -1], [0, 0, -1]]\n"


@pytest.mark.slow
def test_check_calls_a_constraint_singularity_singular_and_strict_fails(capsys, tmp_path):
    config = tmp_path / "axe.toml"
    config.write_text(ALMOST_VERTICAL)
    status, _, err = run(capsys, "solve", "--config", str(config), "--samples", "3")
    one_line_error(status, "", err)
    assert "constraint singularity" in err
    status, out, err = run(capsys, "check", "--config", str(config), "--samples", "3")
    assert status == 0, err
    verdict = out.split("verdict:")[1]
    assert "singular pose at 3 of 3 samples, first at t = 0 s: constraint singularity" in verdict
    assert "beyond the error limit 1e+10" in verdict
    assert "hold the platform's orientation at every pose" not in verdict
    status, _, err = run(capsys, "check", "--config", str(config), "--samples", "3", "--strict")
    assert status == 1
    assert "the platform is at a singular pose at 3 of 3 samples" in err


def test_mobility_singular_mask_follows_the_three_condition_numbers(tmp_path):
    from upu3.analysis.mobility import CONDITION_KINDS, mobility

    config = tmp_path / "axe.toml"
    config.write_text(ALMOST_VERTICAL)
    m = upu3.Manipulator.from_toml(config)
    report = mobility(m, np.array([[0.0, 0.0, 0.8]]))
    kind = CONDITION_KINDS.index("constraint singularity")
    assert report.singular[0].tolist() == [k == kind for k in range(3)]
    # Hand calculation of the gimbal condition: 1 / sine of the angle between leg and
    # base axis; at the central pose of the paper's platform each leg is in the plane of
    # its (vertical) axis, tilted by atan(rho / h) from it.
    paper = upu3.Manipulator.paper()
    central = mobility(paper, paper.central_position[None])
    rho = np.linalg.norm((paper.platform_joint_offsets - paper.base_joints)[:, :2], axis=1)
    depth = paper.central_position[2] - paper.base_joints[:, 2]
    expected = np.max(np.hypot(rho, depth) / rho)
    np.testing.assert_allclose(central.condition[0, 0], expected, rtol=1e-12)
    assert not central.singular.any()


def test_check_prints_one_free_axis_for_parallel_tilted_axes(capsys, tmp_path):
    config = tmp_path / "tilted.toml"
    config.write_text("[joints]\nbase_axis = [[0.3, 0, -1], [0.3, 0, -1], [0.3, 0, -1]]\n")
    status, out, err = run(capsys, "check", "--config", str(config))
    assert status == 0, err
    line = next(line for line in out.splitlines() if "can rotate about" in line)
    assert "can rotate about (-0.2873, 0, 0.9578) at every pose" in line, line


# --- a lower error limit lowers the warning -----------------------------------------------


def test_error_below_the_default_warning_lowers_it():
    limits = ConditionLimits(error=2.0)
    assert limits.warning == 2.0 and limits.error == 2.0
    assert ConditionLimits(error=1e6).warning == 1e3
    assert ConditionLimits().warning == 1e3


def test_explicit_warning_above_error_is_still_refused():
    with pytest.raises(upu3.MotionError, match="warning = 5.0: must not exceed error = 2.0"):
        ConditionLimits(warning=5.0, error=2.0)


# --- near-singular and singular poses, gimbal lock ----------------------------------------


def _near_singular_manipulator():
    # Short pistons let the platform rise to the base plane, where the legs are coplanar.
    return upu3.Manipulator(
        base_axis="tangent", piston_length=0.2, piston_com=0.1, piston_inertia=(0.02, 0.02, 0.001)
    )


def test_near_singular_pose_warns_with_condition_number_and_time():
    m = _near_singular_manipulator()
    pose = np.array([[0.0, 0.0, 0.8], [0.0, 0.0, 1e-4]])
    with pytest.warns(upu3.NearSingularWarning, match=r"parallel singularity") as said:
        upu3.inverse_dynamics(m, pose, np.zeros((2, 3)), np.zeros((2, 3)), times=[0.0, 2.0])
    assert re.search(r"t = 2\.0 s.*coplanar.*condition number", said[0].message.detail)
    assert (said[0].message.time, said[0].message.sample) == (2.0, 1)
    # The threshold is the user's: a stricter one warns at the central pose already.
    with pytest.warns(upu3.NearSingularWarning) as said:
        upu3.inverse_dynamics(
            m,
            pose[:1],
            np.zeros(3),
            np.zeros(3),
            condition_limits=upu3.ConditionLimits(warning=2.0),
        )
    assert said[0].message.sample == 0 and "sample 0" in said[0].message.detail
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        upu3.inverse_dynamics(m, pose[:1], np.zeros(3), np.zeros(3))  # no warning


def test_singular_pose_is_an_error_naming_the_time():
    m = _near_singular_manipulator()
    pose = np.array([[0.0, 0.0, 0.8], [0.0, 0.0, 0.0]])
    for method in upu3.METHODS:
        with pytest.raises(upu3.SingularPoseError, match=r"t = 1\.5 s.*parallel singularity"):
            upu3.inverse_dynamics(
                m, pose, np.zeros((2, 3)), np.zeros((2, 3)), method=method, times=[0.0, 1.5]
            )


def test_gimbal_lock_is_an_error_naming_the_leg():
    m = upu3.Manipulator.paper()
    # Put G so that A4 of leg A is straight below A1: the leg along its vertical base axis.
    pose = m.base_joints[0] - m.platform_joint_offsets[0] + np.array([0.0, 0.0, 0.8])
    with pytest.raises(upu3.SingularPoseError, match="leg A lies along the first axis"):
        upu3.inverse_dynamics(m, pose, np.zeros(3), np.zeros(3))
