"""A NearSingularWarning's message names the kind of singularity, not the pose (issue 25,
item 7): Python's default filter then shows it once per call site, and the pose, sample,
time and condition number are the warning's attributes."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import upu3

# The actuation condition number ||E||_F ||E^-1||_F is about 4.3 around the paper's
# central pose (3 at best): a warning limit of 4 makes every pose there "near-singular".
LOW = upu3.ConditionLimits(warning=4.0)


def _circle(m, count):
    """``count`` distinct poses on a 2 cm circle about the central pose, m."""
    angle = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
    ring = np.stack([np.cos(angle), np.sin(angle), np.zeros(count)], axis=1)
    return m.central_position + 0.02 * ring


def _actuation_by_hand(m, pose):
    legs = pose + m.model.platform_joint_offsets - m.model.base_joints  # A1A4, rows
    rows = legs / np.linalg.norm(legs, axis=1, keepdims=True)
    return np.linalg.norm(rows) * np.linalg.norm(np.linalg.inv(rows))  # Frobenius


@pytest.mark.parametrize("engine", upu3.ENGINES)
def test_a_loop_of_distinct_near_singular_poses_warns_once(paper_manipulator, engine):
    m = paper_manipulator
    solver = upu3.Solver(m, condition_limits=LOW, engine=engine)
    zero = np.zeros(3)
    with warnings.catch_warnings(record=True) as caught:
        warnings.resetwarnings()
        warnings.simplefilter("default")  # Python's default action: once per call site
        for pose in _circle(m, 200):
            solver.forces(pose, zero, zero)
    said = [w for w in caught if issubclass(w.category, upu3.NearSingularWarning)]
    assert len(said) == 1, [str(w.message) for w in said[:3]]


@pytest.mark.parametrize("engine", upu3.ENGINES)
def test_the_warning_carries_the_pose(paper_manipulator, engine):
    m = paper_manipulator
    poses = _circle(m, 4)[1:]
    zero = np.zeros((3, 3))
    with pytest.warns(upu3.NearSingularWarning, match="parallel singularity") as caught:
        upu3.inverse_dynamics(
            m, poses, zero, zero, times=[0.5, 1.0, 1.5], condition_limits=LOW, engine=engine
        )
    (warning,) = [w.message for w in caught if w.category is upu3.NearSingularWarning]
    assert "0.02" not in str(warning) and "sample" not in str(warning).split("(")[0]
    np.testing.assert_array_equal(warning.position, poses[0])
    assert (warning.sample, warning.time, warning.leg, warning.count) == (0, 0.5, None, 3)
    assert warning.condition == pytest.approx(_actuation_by_hand(m, poses[0]), rel=1e-9)
    assert warning.limit == 4.0
    assert warning.detail.startswith("position[0] = ") and "t = 0.5 s" in warning.detail


def test_the_command_line_prints_the_pose_once(capsys):
    from conftest import run

    # Every sample of the vertical case beyond a warning limit of 3.01: one line, the
    # first pose with its time, condition number and count (the warning's detail).
    status, out, err = run(
        capsys, "solve", "--case", "vertical", "--samples", "5", "--condition-limit", "3.01",
        "--engine", "reference",
    )  # fmt: skip
    said = [line for line in err.splitlines() if line.startswith("upu3: warning: ")]
    assert status == 0 and len(said) == 1, err
    assert said[0].startswith("upu3: warning: position[0] = [")
    assert "at t = 0.0 s (sample 0)" in said[0] and "5 sample(s) beyond the limit" in said[0]


@pytest.mark.parametrize("engine", upu3.ENGINES)
def test_the_warning_names_the_callers_line(paper_manipulator, engine):
    # The default filter keys a warning on its call site: it must be the line that called
    # upu3, whatever the engine (the reference's Solver.forces pointed inside upu3).
    m = paper_manipulator
    solver = upu3.Solver(m, condition_limits=LOW, engine=engine)
    pose = _circle(m, 2)
    zero = np.zeros((2, 3))
    calls = {
        "forces": lambda: solver.forces(pose[0], zero[0], zero[0]),
        "forces out=": lambda: solver.forces(pose[0], zero[0], zero[0], out=np.empty(3)),
        "forces (N, 3)": lambda: solver.forces(pose, zero, zero),
        "solve": lambda: solver.solve(pose, zero, zero),
        "inverse_dynamics": lambda: upu3.inverse_dynamics(
            m, pose, zero, zero, condition_limits=LOW, engine=engine
        ),
    }
    for name, call in calls.items():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            call()
        sites = {w.filename for w in caught if w.category is upu3.NearSingularWarning}
        assert sites == {__file__}, (name, sites)
