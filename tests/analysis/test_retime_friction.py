"""Retiming with the actuators' Coulomb friction and the file's force limit (issue 23):
the coefficients against the inverse dynamics with friction (both engines), the retimed
and the uniformly scaled motions against the force limit when solved with friction,
viscous friction refused, and ``[limits] force`` as the default of ``force_limit``."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import one_line_error, run
from test_retime import FORCE, _check_retimed

import upu3
from upu3.analysis.retime import path_dynamics, retime, uniform_duration
from upu3.errors import MotionError
from upu3.motion.path_curve import path_from

COULOMB = (3.0, 5.0, 4.0)  # N, actuators A, B, C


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
            result = upu3.inverse_dynamics(
                rubbing,
                at.position,
                at.tangent * speed[:, None],
                at.curvature * speed[:, None] ** 2 + at.tangent * acceleration[:, None],
                reactions=False,
                engine=engine,
            )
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


def test_the_uniform_scaling_with_coulomb_friction_just_meets_the_limit(rubbing):
    """At the uniform duration, the motion's own timing law scaled (velocities / k,
    accelerations / k^2) needs exactly the force limit somewhere, friction included."""
    motion = upu3.paper_motion("vertical", rubbing)
    duration = uniform_duration(rubbing, motion, force_limit=FORCE, samples=200)
    k = duration / motion.duration
    state = motion.evaluate(np.linspace(0.0, motion.duration, 200))
    result = upu3.inverse_dynamics(
        rubbing, state.position, state.velocity / k, state.acceleration / k**2, reactions=False
    )
    assert np.max(np.abs(result.force)) == pytest.approx(FORCE, rel=1e-9)


def test_viscous_friction_is_refused_naming_it():
    wet = upu3.Manipulator(viscous_friction=2.0, coulomb_friction=1.0)
    motion = upu3.paper_motion("vertical", wet)
    with pytest.raises(MotionError, match=r"actuators.viscous = 2.0 N s/m: retime takes Coulomb"):
        retime(wet, motion, force_limit=FORCE)
    with pytest.raises(MotionError, match=r"actuators.viscous"):
        uniform_duration(wet, motion, force_limit=FORCE)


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
