"""The interactive report (upu3 report), the animation (upu3 animate) and the bodies'
points they draw (upu3.mechanism_points)."""

from __future__ import annotations

import numpy as np
import pytest

import upu3
from upu3.kinematics.inverse import leg_end_points


# ------------------------------------------------------------ the bodies' points, by hand
@pytest.fixture(scope="module")
def combined():
    m = upu3.Manipulator.paper()
    result = upu3.solve_motion(m, upu3.paper_motion("combined", m), np.linspace(0, 3, 31))
    return m, result


def test_piston_ends_at_the_platform_joint(combined):
    """Loop closure: the piston's end reached through the joints is G + (A4 - G)."""
    m, result = combined
    points = upu3.mechanism_points(m, result.joint_position)
    offsets = m.model.platform_joint_offsets
    np.testing.assert_allclose(
        points.platform_joint, result.position[:, None, :] + offsets, rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(points.platform_centre, result.position, rtol=0, atol=1e-12)
    configuration = upu3.inverse_kinematics(m, result.position)
    np.testing.assert_allclose(
        points.platform_joint, leg_end_points(m, configuration), rtol=0, atol=1e-12
    )


def test_leg_lengths_by_hand(combined):
    """|A1 A3| = lambda32, |A3 A4| = l3, |A1 cylinder end| = l2, all along one line; the
    base joints at l0 (cos alpha, sin alpha, 0)."""
    m, result = combined
    p = upu3.mechanism_points(m, result.joint_position)
    alpha = np.array([0.0, 2 * np.pi / 3, -2 * np.pi / 3])
    a1 = 0.6 * np.stack([np.cos(alpha), np.sin(alpha), np.zeros(3)], -1)
    np.testing.assert_allclose(p.base_joint, np.broadcast_to(a1, p.base_joint.shape), atol=1e-15)
    lam = result.slider_position
    np.testing.assert_allclose(np.linalg.norm(p.slider_joint - p.base_joint, axis=-1), lam)
    np.testing.assert_allclose(np.linalg.norm(p.platform_joint - p.slider_joint, axis=-1), 0.6)
    np.testing.assert_allclose(np.linalg.norm(p.cylinder_end - p.base_joint, axis=-1), 1.0)
    leg = p.platform_joint - p.base_joint
    length = np.linalg.norm(leg, axis=-1)
    np.testing.assert_allclose(length, lam + 0.6)
    np.testing.assert_allclose(leg / length[..., None], p.leg_axis, atol=1e-14)
    # The slider stays inside its cylinder: A3 between A1 and the cylinder's end.
    assert np.all((lam >= 0) & (lam <= 1.0))


def test_joint_axes_by_hand(combined):
    """Vertical base axes (z1 = -z0); z2 unit, normal to z1 and to the leg."""
    m, result = combined
    p = upu3.mechanism_points(m, result.joint_position)
    np.testing.assert_allclose(
        p.first_axis, np.broadcast_to([0, 0, -1.0], p.first_axis.shape), atol=1e-15
    )
    np.testing.assert_allclose(np.linalg.norm(p.second_axis, axis=-1), 1.0)
    np.testing.assert_allclose(np.sum(p.second_axis * p.first_axis, -1), 0.0, atol=1e-14)
    np.testing.assert_allclose(np.sum(p.second_axis * p.leg_axis, -1), 0.0, atol=1e-14)


def test_one_sample_is_a_batch_of_one(combined):
    m, result = combined
    one = upu3.mechanism_points(m, result.joint_position[5])
    many = upu3.mechanism_points(m, result.joint_position)
    assert one.platform_joint.shape == (1, 3, 3)
    np.testing.assert_array_equal(one.platform_joint[0], many.platform_joint[5])
    with pytest.raises(upu3.Upu3Error, match=r"joint_position: expected shape \(N, 3, 3\)"):
        upu3.mechanism_points(m, np.zeros((4, 3)))
