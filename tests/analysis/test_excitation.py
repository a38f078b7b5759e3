"""Exciting trajectories: at rest at the central pose at both ends, within every limit
when solved afterwards, and better conditioned than the paper's combined motion."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.analysis.excitation import base_condition
from upu3.errors import MotionError


def test_excitation_beats_the_paper_within_its_limits(capsys, tmp_path):
    m = upu3.Manipulator()
    design = upu3.exciting_trajectory(
        m,
        duration=4.0,
        harmonics=3,
        speed_limit=0.15,
        force_limit=45.0,
        iterations=60,
        rate=50.0,
    )
    motion = design.motion
    np.testing.assert_allclose(motion.position[[0, -1]], [m.central_position] * 2, atol=1e-12)
    np.testing.assert_allclose(motion.velocity[[0, -1]], 0.0, atol=1e-12)
    base = upu3.base_parameters(m)
    paper = upu3.paper_motion("combined", m)
    s = paper.evaluate(np.linspace(0.0, paper.duration, 48))
    assert design.condition < base_condition(m, s.position, s.velocity, s.acceleration, base)
    # Solved afterwards, as every command takes it: within the joint limits and the speed.
    result = upu3.solve_motion(m, motion, motion.time, reactions=False)
    assert np.max(np.abs(result.joint_velocity[:, :, 2])) <= 0.15
    assert np.max(np.abs(result.force)) <= 45.0
    # The command, with a limit per actuator that the same design without them breaks
    # (|f_C| 29.19 N, |v32_B| 0.0775 m/s), writes a table that `upu3 solve` takes, and
    # solved there it keeps them.
    out = tmp_path / "excite.csv"
    argv = ["--duration", "2", "--harmonics", "2", "--iterations", "5", "--rate", "50"]
    limits = ["--speed-limit", "0.06", "--force-limit", "40,40,29"]
    status, text, err = run(capsys, "excite", *argv, *limits, "-o", str(out))
    assert status == 0, err
    assert "paper's combined motion" in text
    columns = "f_A,f_B,f_C,v32_A,v32_B,v32_C"
    status, text, err = run(capsys, "solve", "--trajectory", str(out), "--columns", columns)
    assert status == 0, err
    solved = np.loadtxt(text.splitlines()[1:], delimiter=",")
    assert np.all(np.abs(solved[:, :3]) <= [40.0, 40.0, 29.0]), np.abs(solved).max(0)
    assert np.all(np.abs(solved[:, 3:]) <= 0.06)
    status, text, err = run(capsys, "excite", *argv, "--force-limit", "40,40", "-o", str(out))
    one_line_error(status, text, err)
    assert "--force-limit '40,40': expected one number or three" in err


@pytest.mark.parametrize(
    ("options", "words"),
    [
        ({"duration": 3.0, "period": 2.0}, "whole number of periods"),
        ({"duration": 3.0, "harmonics": 1}, "harmonics = 1"),
        ({"duration": -1.0}, "duration = -1.0"),
    ],
)
def test_bad_excitation_options(options, words):
    with pytest.raises(MotionError, match=words):
        upu3.exciting_trajectory(upu3.Manipulator(), **options)


def test_cli_refuses_a_bad_duration(capsys, tmp_path):
    status, out, err = run(capsys, "excite", "--duration", "0", "-o", str(tmp_path / "x.csv"))
    one_line_error(status, out, err)
    assert not (tmp_path / "x.csv").exists()


def test_excitation_keeps_the_legs_clearance(capsys, tmp_path):
    """With [collision] and a margin of 0.22 m (0.237 m at the central pose), the designed
    motion keeps every pair of legs that far apart at every row, which the same design
    without [collision] does not, and `upu3 excite --config` writes a table that
    `upu3 solve` (which refuses a clearance below the margin) takes."""
    from upu3.analysis.clearance import leg_clearance

    sections = {"collision": {"cylinder_radius": 0.03, "piston_radius": 0.015}}
    free = upu3.Manipulator.from_mapping(sections, "free.toml")
    held = upu3.Manipulator.from_mapping(
        {"collision": {**sections["collision"], "margin": 0.22}}, "held.toml"
    )
    options = {"duration": 2.0, "harmonics": 2, "iterations": 30, "rate": 50.0}
    loose = upu3.exciting_trajectory(free, **options).motion
    assert np.min(leg_clearance(free, loose.position)) < 0.22  # the margin binds
    kept = upu3.exciting_trajectory(held, **options).motion
    assert np.min(leg_clearance(held, kept.position)) >= 0.22
    config = tmp_path / "held.toml"
    config.write_text("[collision]\ncylinder_radius = 0.03\npiston_radius = 0.015\nmargin = 0.22\n")
    out = tmp_path / "excite.csv"
    argv = ["--duration", "2", "--harmonics", "2", "--iterations", "30", "--rate", "50"]
    status, text, err = run(capsys, "excite", "--config", str(config), *argv, "-o", str(out))
    assert status == 0, err
    status, text, err = run(capsys, "solve", "--config", str(config), "--trajectory", str(out))
    assert status == 0, err
