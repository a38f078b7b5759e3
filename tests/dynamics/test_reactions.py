"""Joint reactions and the orientation-holding moment against independent free bodies."""

from __future__ import annotations

import numpy as np
import pytest
from physics import (
    DOWN,
    base_axes,
    body_momentum_rates,
    free_body_forces,
    leg_geometry,
    static_forces,
)

import upu3
from upu3.analysis.sampling import random_manipulator, random_motion
from upu3.dynamics.holding import platform_couples

METHODS = list(upu3.METHODS)
AXES = ["vertical", "tangent", "random"]


def _case(axis: str, seed: int):
    rng = np.random.default_rng(200 + seed)
    if seed < 2 and axis != "random":
        m = upu3.Manipulator(base_axis=axis)
        return m, upu3.paper_motion(("horizontal", "combined")[seed], m)
    m = random_manipulator(rng, axis)
    return m, random_motion(rng, m)


@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("seed", range(4))
def test_every_body_is_in_newton_euler_balance(method, axis, seed):
    """Cylinder, piston and platform, each with its reactions, weight and momentum rates
    (finite differences of momenta computed from first principles in tests/physics.py)."""
    m, motion = _case(axis, seed)
    t = np.linspace(0.0, motion.duration, 7)
    result = upu3.solve_motion(m, motion, t, method=method)
    r = result.reactions
    s = motion.evaluate(t)
    d, _, e, _, length = leg_geometry(m, s.position, s.velocity)
    p2_rate, h2_rate, p3_rate, h3_rate = body_momentum_rates(m, motion, t)
    g = m.gravity * DOWN
    slider = (length - m.piston_length)[..., None]  # A1A3 along e
    w2, w3 = m.cylinder_mass * g, m.piston_mass * g
    tol = dict(rtol=0, atol=1e-9)
    # Cylinder: base on it at A1, piston on it (-F32, -M32 about A3), weight at C2.
    np.testing.assert_allclose(r.base_force - r.slider_force + w2, p2_rate, **tol)
    np.testing.assert_allclose(
        r.base_moment
        - r.slider_moment
        - np.cross(slider * e, r.slider_force)
        + np.cross(m.cylinder_com * e, np.broadcast_to(w2, e.shape)),
        h2_rate,
        **tol,
    )
    # Piston: cylinder on it at A3, platform on it at A4, weight at C3; moments about A1.
    np.testing.assert_allclose(r.slider_force + r.platform_force + w3, p3_rate, **tol)
    np.testing.assert_allclose(
        r.slider_moment
        + np.cross(slider * e, r.slider_force)
        + r.platform_moment
        + np.cross(d, r.platform_force)
        + np.cross((slider + m.piston_com) * e, np.broadcast_to(w3, e.shape)),
        h3_rate,
        **tol,
    )
    # Platform (translates only): legs' reactions, weight, and the holding moment. The
    # leg-end forces are the independent free bodies' of tests/physics.py: with the
    # method's own platform_force this balance would be an identity for Lagrange, whose
    # holding moment is built from it.
    _, leg_end = free_body_forces(m, motion, t)
    np.testing.assert_allclose(r.platform_force, leg_end, **tol)
    np.testing.assert_allclose(
        -leg_end.sum(1) + m.platform_mass * g, m.platform_mass * s.acceleration, **tol
    )
    lever = m.platform_joint_offsets
    np.testing.assert_allclose(
        -(r.platform_moment.sum(1) + np.cross(lever, leg_end).sum(1)) + r.holding_moment,
        0.0,
        **tol,
    )
    # Each couple lies along c_i ~ a (a.e) - e (= z1 x z2), and the holding moment is
    # normal to every couple (it acts only about the free rotations): with the balance
    # above this fixes both, independently of how a method splits the moment.
    a = base_axes(m)
    c = a * np.sum(a * e, -1, keepdims=True) - e
    c /= np.linalg.norm(c, axis=-1, keepdims=True)
    np.testing.assert_allclose(np.cross(r.platform_moment, c), 0.0, **tol)
    np.testing.assert_allclose(np.einsum("nj,nij->ni", r.holding_moment, c), 0.0, **tol)
    # What the joints can carry: the slider transmits only the actuator force along the
    # leg, and neither universal joint a moment about its axes.
    np.testing.assert_allclose(np.sum(r.slider_force * e, -1), result.force, **tol)
    b = np.cross(a, e)
    b /= np.linalg.norm(b, axis=-1, keepdims=True)
    for moment in (r.base_moment, r.platform_moment):
        np.testing.assert_allclose(np.sum(moment * a, -1), 0.0, **tol)
        np.testing.assert_allclose(np.sum(moment * b, -1), 0.0, **tol)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("seed", range(4))
def test_static_yaw_moment_from_a_free_body_of_the_platform(method, seed):
    """Vertical axes, at rest. The legs' couples are horizontal, so about z0 only the
    leg-end forces Lambda_i (found by the free-body solve of tests/physics.py) act on
    the platform: M_yaw + sum_i ((A4_i - G) x (-Lambda_i)) . z0 = 0."""
    rng = np.random.default_rng(seed)
    m = upu3.Manipulator.paper() if seed == 0 else random_manipulator(rng)
    pose = m.central_position + (0.0 if seed == 0 else rng.uniform(-0.05, 0.05, 3))
    _, leg_end = static_forces(m, pose)
    expected = np.cross(m.platform_joint_offsets, leg_end).sum(0)[2]
    result = upu3.inverse_dynamics(m, pose, np.zeros(3), np.zeros(3), method=method)
    np.testing.assert_allclose(result.yaw_moment[0], expected, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(result.holding_moment[0, :2], 0.0, atol=1e-12)
    assert abs(expected) > 0.1  # the trap is real: the twisted legs turn the platform


@pytest.mark.parametrize("method", METHODS)
def test_yaw_moment_reference_value_of_model_md(method):
    # docs/theory.md#reference-values: vertical example, t = 0: +6.100 N m (four significant
    # figures).
    result = upu3.solve_motion(
        upu3.Manipulator.paper(), upu3.paper_motion("vertical"), [0.0], method=method
    )
    np.testing.assert_allclose(result.yaw_moment[0], 6.100, rtol=1e-4)


@pytest.mark.parametrize("method", METHODS)
def test_tangent_axes_hold_the_orientation_with_determinate_couples(method):
    """Tangent axes: no holding moment; the three couples, along c_i ~ a (a.e) - e,
    balance the moment of the leg-end forces about G (a 3 x 3 solve written here)."""
    m = upu3.Manipulator(base_axis="tangent")
    rng = np.random.default_rng(7)
    pose = m.central_position + rng.uniform(-0.05, 0.05, 3)
    forces, leg_end = static_forces(m, pose)
    result = upu3.inverse_dynamics(m, pose, np.zeros(3), np.zeros(3), method=method)
    np.testing.assert_allclose(result.holding_moment, 0.0, atol=0)
    np.testing.assert_allclose(result.force[0], forces, rtol=1e-11)
    _, _, e, _, _ = leg_geometry(m, pose[None], np.zeros((1, 3)))
    a = base_axes(m)
    c = a * np.sum(a * e[0], -1, keepdims=True) - e[0]
    c /= np.linalg.norm(c, axis=-1, keepdims=True)
    # Platform about G: -sum(mu_i c_i + rho_i x Lambda_i) = 0.
    mu = np.linalg.solve(c.T, -np.cross(m.platform_joint_offsets, leg_end).sum(0))
    reported = result.reactions.platform_moment[0]
    np.testing.assert_allclose(reported, mu[:, None] * c, rtol=1e-9, atol=1e-10)


# --- the couples need only NumPy 1.24's pinv ----------------------------------------------


def test_the_couples_need_only_the_pinv_of_numpy_1_24(monkeypatch):
    """NumPy 1.24's pinv has no ``rtol``: the platform statics must not need it."""
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    t = np.linspace(0.0, 3.0, 7)
    newest = upu3.solve_motion(m, motion, t)
    real_pinv = np.linalg.pinv

    def pinv_of_numpy_1_24(a, rcond=1e-15, hermitian=False):
        return real_pinv(a, rcond, hermitian)

    monkeypatch.setattr(np.linalg, "pinv", pinv_of_numpy_1_24)
    oldest = upu3.solve_motion(m, motion, t)
    np.testing.assert_array_equal(oldest.reactions.couple, newest.reactions.couple)
    np.testing.assert_array_equal(oldest.holding_moment, newest.holding_moment)
    # The least-norm split is a split: the couples carry what lies in their span.
    couples = np.tile(np.eye(3)[[0, 1, 0]], (1, 1, 1))
    magnitude, remainder = platform_couples(couples, np.array([[1.0, 2.0, 3.0]]))
    np.testing.assert_allclose(magnitude, [[0.5, 2.0, 0.5]], atol=1e-15)
    np.testing.assert_allclose(remainder, [[0.0, 0.0, 3.0]], atol=1e-15)
