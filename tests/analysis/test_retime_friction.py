"""Retiming with the actuators' Coulomb and viscous friction and the file's force limit
(issue 23): the coefficients against the inverse dynamics with friction (both engines),
the retimed and the uniformly scaled motions against the force limit when solved with
friction, and ``[limits] force`` as the default of ``force_limit``."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import one_line_error, run
from test_retime import FORCE, _check_retimed, along_path

import upu3
from upu3.analysis.retime import path_dynamics, retime, uniform_duration
from upu3.errors import MotionError
from upu3.motion.path_curve import path_from

COULOMB = (3.0, 5.0, 4.0)  # N, actuators A, B, C
VISCOUS = (40.0, 60.0, 30.0)  # N s/m, actuators A, B, C


@pytest.fixture(scope="module")
def rubbing():
    return upu3.Manipulator(coulomb_friction=COULOMB)


def test_coulomb_friction_is_in_the_static_force(rubbing, rng):
    """f = a s'' + b s'^2 + c for every s' > 0, the solver adding coulomb sign(v32) on its
    own: c holds coulomb sign(w), b none of it (the frictionless b)."""
    helix = upu3.HelixMotion((0.0, 0.0, 1.1), 0.05, 0.75, 0.03, 2.0)
    path = path_from(helix)
    s = np.linspace(0.0, path.length, 9)
    dynamics = path_dynamics(rubbing, path, s)
    plain = path_dynamics(upu3.Manipulator(), path, s)
    np.testing.assert_allclose(dynamics.force_speed, plain.force_speed, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(
        dynamics.static_force - plain.static_force, np.sign(plain.slider_rate) * COULOMB
    )
    at = path.evaluate(s)
    for speed in (rng.uniform(0.05, 0.8, s.size), np.full(s.size, 1e-3)):
        acceleration = rng.uniform(-3.0, 3.0, s.size)
        for engine in ("compiled", "reference"):
            result = along_path(rubbing, at, speed, acceleration, engine)
            force = (
                dynamics.force_acceleration * acceleration[:, None]
                + dynamics.force_speed * speed[:, None] ** 2
                + dynamics.static_force
            )
            np.testing.assert_allclose(result.force, force, rtol=1e-11, atol=1e-11 * FORCE)


def test_retimed_with_coulomb_friction_meets_the_limit_solved_with_it(rubbing):
    """Solved afterwards with the friction, the retimed table stays within the force limit
    with a limit active almost everywhere; the friction costs time."""
    combined = upu3.paper_motion("combined", rubbing)
    table, _ = _check_retimed(rubbing, combined, FORCE, speed=0.3)
    plain = retime(upu3.Manipulator(), combined, force_limit=FORCE, speed_limit=0.3, gridpoints=80)
    assert table.duration > plain.duration
    with pytest.raises(MotionError, match="below its static force with its Coulomb friction"):
        retime(rubbing, combined, force_limit=43.5, gridpoints=40)  # above the bodies' 43.4 N


@pytest.mark.parametrize("viscous", [0.0, VISCOUS])
def test_at_a_sharp_corner_the_stop_meets_the_limit_without_friction(viscous):
    """At a corner G stops: the row there has the braking acceleration and no friction
    (sign(0) = 0), so the limit holds for the rigid bodies' force alone (it was held with
    the friction, which helped the braking: 61.46 N for a limit of 60 N)."""
    m = upu3.Manipulator(coulomb_friction=COULOMB, viscous_friction=viscous)
    corners = upu3.WaypointMotion([[0, 0, 1.1], [0.05, 0, 1.1], [0.05, 0.05, 1.1]], [1.0, 1.0])
    _check_retimed(m, corners, FORCE, speed=0.3, gridpoints=60)


def _scaled_peak_force(manipulator, motion, duration):
    """The largest |f| of ``motion``'s own timing law scaled to ``duration`` (velocities /
    k, accelerations / k^2, k = duration / motion.duration), N, on 200 samples."""
    k = duration / motion.duration
    state = motion.evaluate(np.linspace(0.0, motion.duration, 200))
    result = upu3.inverse_dynamics(
        manipulator, state.position, state.velocity / k, state.acceleration / k**2,
        reactions=False,
    )  # fmt: skip
    return np.max(np.abs(result.force))


def test_the_uniform_scaling_with_coulomb_friction_just_meets_the_limit(rubbing):
    """At the uniform duration, the motion's own timing law scaled (velocities / k,
    accelerations / k^2) needs exactly the force limit somewhere, friction included."""
    motion = upu3.paper_motion("vertical", rubbing)
    duration = uniform_duration(rubbing, motion, force_limit=FORCE, samples=200)
    assert _scaled_peak_force(rubbing, motion, duration) == pytest.approx(FORCE, rel=1e-9)


@pytest.fixture(scope="module")
def wet():
    return upu3.Manipulator(viscous_friction=VISCOUS, coulomb_friction=COULOMB)


def test_viscous_friction_is_the_term_in_the_path_speed(wet, rng):
    """f = a s'' + b s'^2 + c + d s' with d = viscous w: against the inverse dynamics
    with both frictions (both engines) at three speeds a grid point."""
    helix = upu3.HelixMotion((0.0, 0.0, 1.1), 0.05, 0.75, 0.03, 2.0)
    path = path_from(helix)
    s = np.linspace(0.0, path.length, 9)
    dynamics = path_dynamics(wet, path, s)
    np.testing.assert_allclose(dynamics.viscous_force, np.array(VISCOUS) * dynamics.slider_rate)
    at = path.evaluate(s)
    acceleration = rng.uniform(-3.0, 3.0, s.size)
    for speed in (np.full(s.size, 1e-3), rng.uniform(0.05, 0.3, s.size), np.full(s.size, 0.8)):
        for engine in ("compiled", "reference"):
            result = along_path(wet, at, speed, acceleration, engine)
            force = (
                dynamics.force_acceleration * acceleration[:, None]
                + dynamics.force_speed * speed[:, None] ** 2
                + dynamics.static_force
                + dynamics.viscous_force * speed[:, None]
            )
            np.testing.assert_allclose(result.force, force, rtol=1e-11, atol=1e-11 * FORCE)


def test_retimed_with_viscous_friction_meets_the_limits_solved_with_it(wet, rubbing):
    """Solved afterwards with both frictions (both engines), the retimed table stays
    within the limits with one active almost everywhere, below the uniform scaling's
    duration; the viscous friction costs time over the Coulomb friction alone."""
    combined = upu3.paper_motion("combined", wet)
    table, _ = _check_retimed(wet, combined, FORCE, speed=0.3, gridpoints=50)
    dry = retime(rubbing, combined, force_limit=FORCE, speed_limit=0.3, gridpoints=50)
    assert table.duration > dry.duration


def test_the_uniform_scaling_with_viscous_friction_just_meets_the_limit(wet):
    """At the uniform duration the scaled motion (velocities / k, accelerations / k^2,
    the viscous force with the velocities) needs exactly the force limit somewhere."""
    motion = upu3.paper_motion("vertical", wet)
    duration = uniform_duration(wet, motion, force_limit=FORCE, samples=200)
    assert _scaled_peak_force(wet, motion, duration) == pytest.approx(FORCE, rel=1e-9)
    assert duration > uniform_duration(upu3.Manipulator(coulomb_friction=COULOMB), motion,
                                       force_limit=FORCE, samples=200)  # fmt: skip


@pytest.mark.slow
def test_with_viscous_friction_the_duration_is_the_best_an_exhaustive_search_finds(wet):
    from test_retime import assert_best_of_an_exhaustive_search

    assert_best_of_an_exhaustive_search(wet, upu3.paper_motion("combined", wet))


def test_the_files_force_limit_is_the_default(capsys, tmp_path):
    """[limits] force of the file: the limit retime, uniform_duration and `upu3 retime`
    use when none is given (the same numbers as given explicitly); with neither, refused."""
    limited = upu3.Manipulator(limits={"force": [FORCE, FORCE, 70.0]})
    motion = upu3.paper_motion("vertical", limited)
    explicit = retime(limited, motion, force_limit=[FORCE, FORCE, 70.0], gridpoints=40)
    assert retime(limited, motion, gridpoints=40).duration == explicit.duration
    assert uniform_duration(limited, motion) == uniform_duration(
        limited, motion, force_limit=[FORCE, FORCE, 70.0]
    )
    with pytest.raises(MotionError, match=r"force_limit: required .*\[limits\] force"):
        retime(upu3.Manipulator(), motion, gridpoints=40)
    config = tmp_path / "m.toml"
    config.write_text(f"[limits]\nforce = [{FORCE}, {FORCE}, 70.0]\n")
    argv = ["retime", "--case", "vertical", "--gridpoints", "40", "--format", "json"]
    status, by_file, err = run(capsys, *argv, "--config", str(config))
    assert status == 0, err
    status, given, err = run(capsys, *argv, "--force-limit", f"{FORCE},{FORCE},70")
    assert status == 0, err
    assert by_file == given
    status, out, err = run(capsys, *argv)
    one_line_error(status, out, err)
    assert "--force-limit: required" in err and "[limits] force" in err


def test_the_files_force_limit_bounds_the_excitation():
    """exciting_trajectory without force_limit keeps the file's [limits] force, which the
    same design without it breaks."""
    options = {"duration": 2.0, "harmonics": 2, "iterations": 30, "rate": 50.0}
    free = upu3.Manipulator()
    loose = upu3.exciting_trajectory(free, **options).motion
    peak = np.max(np.abs(upu3.solve_motion(free, loose, loose.time, reactions=False).force))
    limit = 0.97 * peak
    held = upu3.Manipulator(limits={"force": limit})
    kept = upu3.exciting_trajectory(held, **options).motion
    result = upu3.solve_motion(held, kept, kept.time, reactions=False)
    assert np.max(np.abs(result.force)) <= limit


def test_the_command_retimes_a_file_with_viscous_friction(capsys, tmp_path):
    """`upu3 retime --config` with `[actuators] viscous`: retimed (it was refused), slower
    than without the friction."""
    config = tmp_path / "wet.toml"
    config.write_text(f"[actuators]\nviscous = {list(VISCOUS)}\n")
    argv = ["retime", "--case", "vertical", "--force-limit", "60", "--gridpoints", "30"]
    status, wet, err = run(capsys, *argv, "--config", str(config), "--format", "json")
    assert status == 0, err
    status, dry, err = run(capsys, *argv, "--format", "json")
    assert status == 0, err
    assert json.loads(wet)["duration"] > json.loads(dry)["duration"]
