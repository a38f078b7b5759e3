"""Mobility: which motions the three legs leave free, checked with screw geometry written here."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import run
from physics import base_axes, leg_geometry

import upu3
from upu3.analysis.mobility import mobility
from upu3.analysis.sampling import random_manipulator
from upu3.app.arguments import STRICT_FAILURE


def _couples(m, poses):
    """c_i ~ a x (a x e) = a (a.e) - e: normal to both axes of each universal joint."""
    _, _, e, _, _ = leg_geometry(m, poses, np.zeros_like(poses))
    a = base_axes(m)
    c = a * np.sum(a * e, -1, keepdims=True) - e
    return c / np.linalg.norm(c, axis=-1, keepdims=True), e


@pytest.mark.parametrize("seed", range(3))
def test_vertical_axes_leave_the_rotation_about_z0_free_everywhere(seed):
    rng = np.random.default_rng(seed)
    m = upu3.Manipulator.paper() if seed == 0 else random_manipulator(rng)
    poses = m.central_position + rng.uniform(-0.06, 0.06, size=(25, 3))
    report = mobility(m, poses)
    couples, e = _couples(m, poses)
    assert np.all(np.abs(couples[..., 2]) < 1e-12)  # every couple horizontal
    assert np.all(report.constraint_rank == 2)
    assert np.all(report.rotation_about_vertical_free)
    for axes in report.free_rotation_axes:
        np.testing.assert_allclose(axes, [[0.0, 0.0, 1.0]], atol=1e-12)
    # With the actuators held the platform still moves: one twist (omega, v) is free, and
    # it does no work against any couple (c . omega = 0) or leg force (e . v_A4 = 0).
    assert np.all(report.locked_rank == 5)
    for n, twists in enumerate(report.locked_free_twists):
        omega, v = twists[0, :3], twists[0, 3:]
        np.testing.assert_allclose(couples[n] @ omega, 0.0, atol=1e-12)
        velocity_a4 = v + np.cross(omega, m.platform_joint_offsets)
        np.testing.assert_allclose(np.sum(e[n] * velocity_a4, -1), 0.0, atol=1e-12)
        assert abs(omega[2]) > 0.1  # the free motion turns the platform about z0
    assert "can rotate about z0" in report.verdict()
    assert "three actuators cannot hold its orientation" in report.verdict()


@pytest.mark.parametrize("seed", range(3))
def test_tangent_axes_leave_no_motion_free_away_from_singularities(seed):
    rng = np.random.default_rng(seed)
    m = upu3.Manipulator(base_axis="tangent") if seed == 0 else random_manipulator(rng, "tangent")
    poses = m.central_position + rng.uniform(-0.06, 0.06, size=(25, 3))
    report = mobility(m, poses)
    couples, _ = _couples(m, poses)
    assert np.all(np.linalg.matrix_rank(couples) == 3)
    assert np.all(report.constraint_rank == 3)
    assert np.all(report.locked_rank == 6)
    assert all(axes.shape == (0, 3) for axes in report.free_rotation_axes)
    assert np.all(report.condition[:, 2] < 60.0)  # Frobenius, at most 3x the 2-norm's 20
    assert "hold the platform's orientation" in report.verdict()


def test_singular_pose_of_tangent_axes_is_detected():
    """With the platform in the base plane every leg is horizontal: the couples
    c_i ~ a (a.e) - e are horizontal too (rank 2, the rotation about z0 comes back) and
    the legs' directions are coplanar (parallel singularity). A short piston lets the
    legs reach that pose."""
    m = upu3.Manipulator(
        base_axis="tangent", piston_length=0.2, piston_com=0.1, piston_inertia=(0.02, 0.02, 0.001)
    )
    times = np.array([0.0, 1.0, 2.0])
    poses = np.array([m.central_position, [0.0, 0.0, 0.4], [0.0, 0.0, 0.0]])
    report = mobility(m, poses, times)
    assert report.constraint_rank.tolist() == [3, 3, 2]
    np.testing.assert_allclose(report.free_rotation_axes[2], [[0.0, 0.0, 1.0]], atol=1e-12)
    assert report.condition[2, 1] > 1e12
    # The old reciprocal names still answer, deprecated (the documented API had them).
    with pytest.warns(DeprecationWarning, match=r"condition\[:, 1\]"):
        np.testing.assert_allclose(report.actuation_conditioning, 1.0 / report.condition[:, 1])
    with pytest.warns(DeprecationWarning, match=r"condition\[:, 2\]"):
        assert report.constraint_conditioning[2] < 1e-12
    verdict = report.verdict()
    assert "constraint singularity at 1 of 3 samples, first at t = 2 s" in verdict
    assert "parallel singularity" in verdict


def test_check_command_reports_the_verdict(capsys):
    from upu3.app.cli import main

    assert main(["check", "--case", "horizontal"]) == 0
    out = capsys.readouterr().out
    assert "rank of the three legs' constraint couples: 2" in out
    assert "can rotate about z0" in out
    assert main(["check", "--base-axis", "tangent", "--samples", "7"]) == 0
    out = capsys.readouterr().out
    assert "base joint axes: tangent" in out and "hold the platform's orientation" in out


# --- check counts, warns as solve does, and --strict --------------------------------------


def test_check_counts_one_sample(capsys):
    status, out, _ = run(capsys, "check", "--times", "0")
    assert status == 0
    assert "1 sample at t = 0 s" in out and "1 samples" not in out
    status, out, _ = run(capsys, "check", "--samples", "3")
    assert "3 samples over [0, 3] s" in out


def test_check_gives_the_warnings_of_solve(capsys):
    options = ("--amplitude", "0.1,0,0", "--times", "0,1.5", "--condition-limit", "2.01")
    status, _, solve_err = run(capsys, "solve", *options)
    assert status == 0
    assert "gimbal lock" in solve_err
    status, _, check_err = run(capsys, "check", *options)
    assert status == 0
    assert check_err == solve_err


def test_check_strict_fails_when_the_platform_is_free(capsys):
    status, out, err = run(capsys, "check", "--times", "0,1", "--strict")
    assert status == STRICT_FAILURE != 0
    assert "rotate about z0" in out
    assert err.strip() == (
        "upu3: check --strict: the platform has a free motion at 2 of 2 samples, first at t = 0 s"
    )
    status, out, err = run(capsys, "check", "--times", "0,1")
    assert status == 0 and err == ""
    status, out, err = run(capsys, "check", "--base-axis", "tangent", "--samples", "5", "--strict")
    assert status == 0 and err == "", err
