"""Kinematics (eqs. 1-11) against geometry and finite differences, never against itself."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from physics import across_ends
from scipy.optimize import fsolve
from strategies import SETTINGS, cases

import upu3
from upu3.analysis.sampling import random_manipulator, random_motion
from upu3.kinematics.inverse import inverse_kinematics, leg_end_points
from upu3.kinematics.velocity import connectivity_matrix, solve_kinematics
from upu3.kinematics.virtual import virtual_velocities

CASES = list(upu3.PAPER_CASES)


def _fd_weights(h: float) -> tuple[np.ndarray, np.ndarray]:
    """Offsets and weights of the fourth-order central first derivative."""
    return np.array([-2, -1, 1, 2]) * h, np.array([1, -8, 8, -1]) / (12 * h)


def _finite_differences(m, motion, t, h=1e-3):
    """Fourth-order central differences in time of the joint positions and velocities."""
    offsets, weights = _fd_weights(h)
    fd_velocity = fd_acceleration = 0.0
    for w, o in zip(weights, offsets, strict=True):
        s = across_ends(motion, t + o)
        k = solve_kinematics(m, s.position, s.velocity, s.acceleration)
        fd_velocity = fd_velocity + w * k.configuration.joint_position
        fd_acceleration = fd_acceleration + w * k.joint_velocity
    return fd_velocity, fd_acceleration


def test_central_configuration_matches_eq1(paper_manipulator):
    # Eq. (1) by hand: tan(delta) = r sin(nu) / (l0 - r cos(nu)),
    # tan(beta) = h sin(delta) / (r sin(nu))
    m = paper_manipulator
    delta = np.arctan(0.2 * 0.5 / (0.6 - 0.2 * np.cos(np.pi / 6)))
    beta = np.arctan(0.8 * np.sin(delta) / (0.2 * 0.5))
    assert m.delta == pytest.approx(delta, rel=1e-14)
    assert m.beta == pytest.approx(beta, rel=1e-14)
    assert m.initial_slider == pytest.approx(0.8 / np.sin(beta) - 0.6, rel=1e-14)
    config = inverse_kinematics(m, m.central_position)
    np.testing.assert_allclose(config.joint_position[0, :, :2], 0.0, atol=1e-14)
    np.testing.assert_allclose(config.slider_position[0], m.initial_slider, rtol=1e-14)


def test_joint_axes_follow_model_md(paper_manipulator, rng):
    m = paper_manipulator
    g = m.central_position + rng.uniform(-0.1, 0.1, size=(20, 3))
    config = inverse_kinematics(m, g)
    z1 = config.p10[..., 2, :]  # rows of p_k0 are the axes of frame k in frame 0
    z2 = config.p20[..., 2, :]
    x2 = config.p20[..., 0, :]
    z3 = config.p30[..., 2, :]
    np.testing.assert_allclose(z1, np.broadcast_to([0.0, 0.0, -1.0], z1.shape), atol=1e-15)
    np.testing.assert_allclose(z2[..., 2], 0.0, atol=1e-15)  # horizontal
    leg = g[:, None, :] + m.platform_joint_offsets - m.base_joints
    unit = leg / np.linalg.norm(leg, axis=-1, keepdims=True)
    np.testing.assert_allclose(np.einsum("nik,nik->ni", z2, unit), 0.0, atol=1e-15)
    np.testing.assert_allclose(x2, unit, atol=1e-15)  # cylinder axis from A1 to A4
    np.testing.assert_allclose(z3, unit, atol=1e-15)  # piston axis along the leg


AXES = ["vertical", "tangent", "random"]


def test_vertical_base_frames_are_the_papers_eq2():
    """Eqs. (2)-(3): p10 = rot(z, phi10) a_delta theta3 a_alpha,
    p21 = rot(z, phi21) a_beta theta1^T."""
    from upu3.spatial import rot_x, rot_y, rot_z

    m = upu3.Manipulator.paper()
    for i, alpha in enumerate((0.0, 2 * np.pi / 3, -2 * np.pi / 3)):
        paper = rot_z(m.delta) @ rot_y(np.pi) @ rot_z(alpha)
        np.testing.assert_allclose(m.base_joint_frames[i], paper, atol=1e-15)
        np.testing.assert_allclose(
            m.cylinder_frame_offsets[i], rot_z(m.beta) @ rot_x(np.pi / 2).T, atol=1e-15
        )


def test_tangent_axes_are_tangent_to_the_base_circle():
    m = upu3.Manipulator(base_axis="tangent")
    config = inverse_kinematics(m, m.central_position + np.array([0.02, -0.03, 0.05]))
    z1 = config.p10[0, :, 2, :]
    alpha = np.array([0.0, 2 * np.pi / 3, -2 * np.pi / 3])
    np.testing.assert_allclose(
        z1, np.stack([-np.sin(alpha), np.cos(alpha), 0 * alpha], -1), atol=1e-15
    )
    leg = config.leg_vector[0]
    z2 = config.p20[0, :, 2, :]
    np.testing.assert_allclose(np.einsum("ik,ik->i", z2, z1), 0.0, atol=1e-15)
    np.testing.assert_allclose(np.einsum("ik,ik->i", z2, leg), 0.0, atol=1e-15)


@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("seed", range(5))
def test_loop_closure(seed, axis):
    rng = np.random.default_rng(seed)
    m = (
        upu3.Manipulator(base_axis=axis)
        if seed == 0 and axis != "random"
        else (random_manipulator(rng, axis))
    )
    g = m.central_position + rng.uniform(-0.08, 0.08, size=(200, 3))
    config = inverse_kinematics(m, g)
    expected = g[:, None, :] + m.platform_joint_offsets  # A4 of each leg on the platform
    np.testing.assert_allclose(leg_end_points(m, config), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("case", CASES)
def test_velocities_and_accelerations_match_finite_differences(paper_manipulator, case):
    m = paper_manipulator
    motion = upu3.paper_motion(case, m)
    t = np.linspace(0.05, 2.95, 30)
    s = motion.evaluate(t)
    k = solve_kinematics(m, s.position, s.velocity, s.acceleration)
    offsets, weights = _fd_weights(1e-3)
    positions = [
        inverse_kinematics(m, across_ends(motion, t + o).position).joint_position for o in offsets
    ]
    fd_velocity = sum(w * p for w, p in zip(weights, positions, strict=True))
    np.testing.assert_allclose(k.joint_velocity, fd_velocity, rtol=0, atol=1e-9)
    velocities = []
    for o in offsets:
        so = across_ends(motion, t + o)
        velocities.append(
            solve_kinematics(m, so.position, so.velocity, so.acceleration).joint_velocity
        )
    fd_acceleration = sum(w * v for w, v in zip(weights, velocities, strict=True))
    np.testing.assert_allclose(k.joint_acceleration, fd_acceleration, rtol=0, atol=1e-8)


@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("seed", range(1, 6))
def test_random_manipulators_finite_differences(seed, axis):
    rng = np.random.default_rng(seed)
    m = random_manipulator(rng, axis)
    motion = random_motion(rng, m)
    t = np.linspace(0.02, 0.98, 15) * motion.duration
    s = motion.evaluate(t)
    k = solve_kinematics(m, s.position, s.velocity, s.acceleration)
    offsets, weights = _fd_weights(1e-3)
    fd_v = sum(
        w * inverse_kinematics(m, across_ends(motion, t + o).position).joint_position
        for w, o in zip(weights, offsets, strict=True)
    )
    fd_a = 0.0
    for w, o in zip(weights, offsets, strict=True):
        so = across_ends(motion, t + o)
        fd_a = (
            fd_a + w * solve_kinematics(m, so.position, so.velocity, so.acceleration).joint_velocity
        )
    np.testing.assert_allclose(k.joint_velocity, fd_v, rtol=0, atol=1e-8)
    np.testing.assert_allclose(k.joint_acceleration, fd_a, rtol=0, atol=1e-7)


def _forward_position(m: upu3.Manipulator, sliders: np.ndarray, guess: np.ndarray) -> np.ndarray:
    """G for given slider positions, by Newton iteration on |G + A4_i - A1_i| = lambda_i + l3."""

    def residual(g):
        legs = g + m.platform_joint_offsets - m.base_joints
        return np.linalg.norm(legs, axis=1) - (sliders + m.piston_length)

    g, info, ier, msg = fsolve(residual, guess, xtol=1e-15, full_output=True)
    # Older MINPACK builds (SciPy 1.10) may stop at machine precision with ier = 3
    # ("xtol is too small, no further improvement"): accept that only with a zero residual.
    assert ier == 1 or (ier == 3 and np.max(np.abs(residual(g))) < 1e-14), msg
    return g


def test_virtual_velocities_are_unit_slider_motions(paper_manipulator, rng):
    """Eq. (8): virtual motion a moves slider a at unit rate, the others not at all.

    Checked by finite differences of the joint variables under a small change of
    one slider, G found by an independent forward-kinematics solve.
    """
    m = paper_manipulator
    g0 = m.central_position + np.array([0.03, -0.02, -0.05])
    config = inverse_kinematics(m, g0)
    virtual = virtual_velocities(np.linalg.inv(connectivity_matrix(m, config)))
    sliders = config.slider_position[0]
    eps = 1e-6
    for a in range(3):
        step = np.zeros(3)
        step[a] = eps
        g_plus = _forward_position(m, sliders + step, g0)
        g_minus = _forward_position(m, sliders - step, g0)
        fd_platform = (g_plus - g_minus) / (2 * eps)
        fd_joint = (
            inverse_kinematics(m, g_plus).joint_position[0]
            - inverse_kinematics(m, g_minus).joint_position[0]
        ) / (2 * eps)
        np.testing.assert_allclose(virtual.platform[0, a], fd_platform, atol=1e-7)
        np.testing.assert_allclose(virtual.joint[0, a], fd_joint, atol=1e-7)
        np.testing.assert_allclose(virtual.joint[0, a, :, 2], np.eye(3)[a], atol=1e-14)


def test_unreachable_pose_names_leg_and_time(paper_manipulator):
    m = paper_manipulator
    far = m.central_position + np.array([0.0, 0.0, 1.5])
    with pytest.raises(upu3.UnreachablePoseError, match=r"t = 2\.0 s.*leg A.*lambda32"):
        inverse_kinematics(m, np.stack([m.central_position, far]), times=np.array([0.0, 2.0]))


def test_shapes_are_batch_first(paper_manipulator):
    m = paper_manipulator
    k = solve_kinematics(m, m.central_position, np.zeros(3), np.zeros(3))
    assert k.joint_velocity.shape == (1, 3, 3)
    with pytest.raises(upu3.MotionError, match=r"velocity: shape \(2, 3\) does not match"):
        solve_kinematics(m, m.central_position, np.zeros((2, 3)), np.zeros(3))


@SETTINGS
@given(cases())
def test_loop_closure_along_any_regular_motion(case):
    m, motion, t = case
    position = motion.evaluate(t).position
    reached = leg_end_points(m, inverse_kinematics(m, position))
    np.testing.assert_allclose(
        reached, position[:, None, :] + m.platform_joint_offsets, rtol=0, atol=1e-12
    )


@pytest.mark.parametrize(
    "shape_a, shape_b",
    [((3,), (3,)), ((3,), (7, 3)), ((7, 1, 3), (7, 3, 3)), ((5, 3, 3), (3,)), ((2, 3), (2, 3))],
)
def test_cross_is_numpys_cross_to_the_bit(rng, shape_a, shape_b):
    # upu3's cross product (spatial.cross, which every NumPy computation uses) against
    # NumPy's own, with broadcasting: the same bits, values of every magnitude.
    from upu3.spatial import cross

    scale = 10.0 ** rng.uniform(-8, 8, size=(2,))
    a, b = rng.standard_normal(shape_a) * scale[0], rng.standard_normal(shape_b) * scale[1]
    expected = np.cross(a, b)
    got = cross(a, b)
    assert got.shape == expected.shape
    assert np.array_equal(got.view(np.uint64), expected.view(np.uint64))


def test_a_yaw_given_as_lists_is_the_yaw_given_as_arrays(paper_manipulator):
    # The rotation of a platform with a free axis: solve_kinematics indexed the rates as
    # arrays, so lists (array_like, as documented and typed) failed. Vertical base axes
    # leave the platform free to turn about z0.
    m = paper_manipulator
    pose = np.tile(m.central_position, (2, 1))
    still = np.zeros((2, 3))
    yaw = ([0.0, 0.01], [0.0, 0.2], [0.0, -0.5])
    as_arrays = solve_kinematics(m, pose, still, still, yaw=tuple(map(np.array, yaw)))
    as_lists = solve_kinematics(m, pose, still, still, yaw=yaw)
    np.testing.assert_array_equal(as_lists.joint_velocity, as_arrays.joint_velocity)
    np.testing.assert_array_equal(as_lists.joint_acceleration, as_arrays.joint_acceleration)
