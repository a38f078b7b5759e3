"""Retiming (issue 23, item 2): the time-optimal motion along a path under the limits.

The coefficients ``a, b, c`` are held against the inverse dynamics at other speeds and
accelerations (exact: the forces are affine in ``s_ddot`` and ``s_dot^2``); the retimed
table, solved afterwards by both engines, against every limit; its duration against the
uniform time scaling's and (slow) against an exhaustive search on a coarse grid."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import upu3
from upu3.analysis.retime import path_dynamics, retime, uniform_duration
from upu3.errors import MotionError
from upu3.motion.path import LinePath
from upu3.motion.path_curve import path_from

FORCE = 60.0  # N, above the static forces of the combined motion's path (43.4 N at most)


@pytest.fixture(scope="module")
def manipulator():
    return upu3.Manipulator.paper()


@pytest.fixture(scope="module")
def combined(manipulator):
    return upu3.paper_motion("combined", manipulator)


@pytest.fixture(scope="module")
def helix():
    return upu3.HelixMotion((0.0, 0.0, 1.1), 0.05, 0.75, 0.03, 2.0)


def along_path(manipulator, at, speed, acceleration, engine):
    """The inverse dynamics of G on the path's points ``at`` moving at the path speed
    ``speed`` (m/s) with the path acceleration ``acceleration`` (m/s^2), each (N,):
    velocity ``t s'``, acceleration ``k s'^2 + t s''`` (tangent t, curvature vector k)."""
    return upu3.inverse_dynamics(
        manipulator,
        at.position,
        at.tangent * speed[:, None],
        at.curvature * speed[:, None] ** 2 + at.tangent * acceleration[:, None],
        reactions=False,
        engine=engine,
    )


def test_coefficients_give_the_forces_at_any_speed_and_acceleration(manipulator, helix, rng):
    path = path_from(helix)
    s = np.linspace(0.0, path.length, 9)
    dynamics = path_dynamics(manipulator, path, s)
    speed = rng.uniform(0.1, 0.8, s.size)
    at = path.evaluate(s)
    # Three accelerations at each grid point (braking, coasting, speeding up), both engines.
    for engine, acceleration in itertools.product(
        ("compiled", "reference"),
        (rng.uniform(-3.0, -0.5, s.size), 0.0 * s, rng.uniform(0.5, 3.0, s.size)),
    ):
        result = along_path(manipulator, at, speed, acceleration, engine)
        u, x = acceleration[:, None], speed[:, None] ** 2
        force = dynamics.force_acceleration * u + dynamics.force_speed * x + dynamics.static_force
        np.testing.assert_allclose(result.force, force, rtol=1e-11, atol=1e-11 * FORCE)
        np.testing.assert_allclose(
            result.slider_velocity, dynamics.slider_rate * speed[:, None], atol=1e-13
        )
        gamma = dynamics.slider_acceleration_gain * u + dynamics.slider_speed_gain * x
        np.testing.assert_allclose(result.slider_acceleration, gamma, atol=1e-12)


def _check_retimed(manipulator, motion, force, speed=None, acceleration=None, gridpoints=80):
    table = retime(
        manipulator,
        motion,
        force_limit=force,
        speed_limit=speed,
        acceleration_limit=acceleration,
        gridpoints=gridpoints,
    )
    path = path_from(motion)
    np.testing.assert_allclose(table.position[[0, -1]], path.evaluate([0, path.length]).position)
    assert np.all(table.velocity[[0, -1]] == 0.0)
    for engine in ("compiled", "reference"):
        result = upu3.solve_motion(manipulator, table, table.time, reactions=False, engine=engine)
        ratios = [np.abs(result.force) / force]
        if speed is not None:
            ratios.append(np.abs(result.slider_velocity) / speed)
        if acceleration is not None:
            ratios.append(np.abs(result.slider_acceleration) / acceleration)
        ratios = np.concatenate(ratios, axis=1)
        assert ratios.max() <= 1.0 + 1e-6
    active = (ratios >= 0.99).any(axis=1).mean()
    assert active >= 0.95  # bang-bang: some limit active almost everywhere
    uniform = uniform_duration(
        manipulator, motion, force_limit=force, speed_limit=speed, acceleration_limit=acceleration
    )
    assert table.duration < uniform
    return table, uniform


def test_retimed_line_meets_the_force_and_speed_limits(manipulator, combined):
    table, uniform = _check_retimed(manipulator, combined, FORCE, speed=0.3)
    assert table.duration < 0.9 * uniform


def test_retimed_helix_meets_per_actuator_force_limits(manipulator, helix):
    _check_retimed(manipulator, helix, np.array([70.0, 65.0, 75.0]), gridpoints=150)


def test_sharp_corners_are_stops(manipulator):
    m = manipulator
    corners = upu3.WaypointMotion([[0, 0, 1.1], [0.05, 0, 1.1], [0.05, 0.05, 1.1]], [1.0, 1.0])
    table = retime(m, corners, force_limit=FORCE, speed_limit=0.3, gridpoints=40)
    at_corner = np.flatnonzero(np.all(np.isclose(table.position, [0.05, 0, 1.1]), axis=1))
    assert at_corner.size == 1 and np.all(table.velocity[at_corner] == 0.0)
    blended = retime(m, path_from(corners, blend_radius=0.01), force_limit=FORCE, speed_limit=0.3)
    assert blended.duration < table.duration  # no stop at a rounded corner
    assert np.all(np.linalg.norm(blended.velocity[1:-1], axis=1) > 0.0)


@pytest.mark.parametrize(
    "options, words",
    [
        ({"force_limit": 30.0}, "force_limit = 30.0 N for actuator A: below its static force"),
        ({"force_limit": 0.0}, "force_limit = 0.0: must be a finite number > 0 N"),
        ({"force_limit": [60, -1, 60]}, "force_limit[1] = -1: must be a finite number > 0 N"),
        ({"force_limit": 60, "speed_limit": 0}, "speed_limit = 0: must be a finite number > 0"),
        ({"force_limit": 60, "acceleration_limit": -2.0}, "acceleration_limit = -2.0: must be"),
        ({"force_limit": 60, "gridpoints": 1}, "gridpoints = 1: must be >= 3"),
    ],
)
def test_bad_limits_are_refused_naming_them(manipulator, combined, options, words):
    with pytest.raises(MotionError) as error:
        retime(manipulator, combined, **options)
    assert words in str(error.value)


def test_a_path_out_of_reach_is_refused_with_its_arc_length(manipulator):
    with pytest.raises(MotionError, match=r"path at s = [0-9.e-]+ m \(G at \[0.0, 0.0, "):
        retime(manipulator, LinePath((0, 0, 1.1), (0, 0, 3.0)), force_limit=FORCE)


def test_a_path_through_a_singular_pose_is_refused_with_its_arc_length():
    # Short pistons let the platform rise to the base plane, where the legs are coplanar.
    flat = upu3.Manipulator(piston_length=0.2, piston_com=0.1, piston_inertia=(0.02, 0.02, 0.001))
    with pytest.raises(MotionError, match=r"path at s = 0.3 m \(G at \[0.0, 0.0, 0.0\]\): .*paral"):
        retime(flat, LinePath((0, 0, 0.3), (0, 0, 0.0)), force_limit=200.0, gridpoints=11)


def test_a_path_of_one_point_is_refused(manipulator):
    still = upu3.TableMotion([0.0, 1.0], [[0, 0, 1.1]] * 2, [[0] * 3] * 2, [[0] * 3] * 2)
    with pytest.raises(MotionError, match="a path of one point"):
        retime(manipulator, still, force_limit=FORCE)


def _exhaustive_duration(dynamics, grid, force, speed, levels):
    """The fastest timing on ``grid`` over every sequence of squared speeds ``x_i`` taken
    from ``levels`` values (dynamic programming over all of them; piecewise-constant
    ``s_ddot`` on each interval, the limits held at both its ends, as TOPP-RA does)."""
    top = np.min((speed / np.abs(dynamics.slider_rate)) ** 2, axis=1)
    values = np.linspace(0.0, top.max(), levels)
    best = np.where(values == 0.0, 0.0, np.inf)
    a, b, c = dynamics.force_acceleration, dynamics.force_speed, dynamics.static_force
    for i in range(grid.size - 1):
        step = grid[i + 1] - grid[i]
        x, x_next = values[:, None], values[None, :]
        u = (x_next - x) / (2 * step)
        ok = (x <= top[i]) & (x_next <= top[i + 1])
        for end, state in ((i, x), (i + 1, x_next)):
            for j in range(3):
                f = a[end, j] * u + b[end, j] * state + c[end, j]
                f = f + dynamics.viscous_force[end, j] * np.sqrt(state)
                ok &= np.abs(f) <= force
        with np.errstate(divide="ignore"):
            cost = np.where(ok, 2 * step / (np.sqrt(x) + np.sqrt(x_next)), np.inf)
        best = np.min(best[:, None] + cost, axis=0)
    return best[0]


def assert_best_of_an_exhaustive_search(manipulator, motion):
    """The retimed duration of ``motion``'s path (13 grid points, |f| <= FORCE, |v32| <=
    0.3 m/s) is no longer than, and within 1 % of, the exhaustive search's."""
    path = path_from(motion)
    grid = np.linspace(0.0, path.length, 13)
    dynamics = path_dynamics(manipulator, path, grid)
    table = retime(manipulator, path, force_limit=FORCE, speed_limit=0.3, gridpoints=13)
    searched = _exhaustive_duration(dynamics, grid, FORCE, 0.3, levels=1500)
    assert table.duration <= searched * (1 + 1e-9)
    assert searched <= table.duration * 1.01


@pytest.mark.slow
def test_duration_is_the_best_an_exhaustive_search_finds(manipulator, combined):
    assert_best_of_an_exhaustive_search(manipulator, combined)
