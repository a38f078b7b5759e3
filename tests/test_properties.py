"""Property-based tests (hypothesis) over random manipulators and motions."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from physics import energy_rate

import upu3
from upu3.kinematics.inverse import inverse_kinematics, leg_end_points

SETTINGS = settings(
    max_examples=30,
    deadline=None,
    derandomize=True,  # the same examples on every run: CI cannot flake
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


@st.composite
def manipulators(draw, axes=("vertical", "tangent")):
    l2 = draw(st.floats(0.8, 1.5))
    l3 = draw(st.floats(0.3, 0.8))
    m2 = draw(st.floats(0.2, 3.0))
    m3 = draw(st.floats(0.2, 3.0))
    c2 = draw(st.floats(0.2, 0.8)) * l2
    c3 = draw(st.floats(0.2, 0.8)) * l3
    # Principal moments about each centre of mass, obeying the triangle inequality.
    b2, d2 = draw(st.floats(0.01, 0.2)), draw(st.floats(0.01, 0.2))
    a2 = abs(b2 - d2) + draw(st.floats(0.001, 0.05))
    b3, d3 = draw(st.floats(0.01, 0.2)), draw(st.floats(0.01, 0.2))
    a3 = abs(b3 - d3) + draw(st.floats(0.001, 0.05))
    try:
        return upu3.Manipulator(
            base_radius=draw(st.floats(0.3, 1.0)),
            platform_radius=draw(st.floats(0.05, 0.4)),
            height=draw(st.floats(0.4, 1.2)),
            twist_deg=draw(st.floats(5.0, 60.0)),
            cylinder_length=l2,
            piston_length=l3,
            cylinder_mass=m2,
            piston_mass=m3,
            platform_mass=draw(st.floats(0.5, 20.0)),
            cylinder_com=c2,
            piston_com=c3,
            cylinder_inertia=(a2, b2 + m2 * c2**2, d2 + m2 * c2**2),
            piston_inertia=(b3 + m3 * c3**2, d3 + m3 * c3**2, a3),
            gravity=draw(st.floats(0.0, 20.0)),
            base_axis=draw(st.sampled_from(axes)),
        )
    except upu3.ConfigError:
        assume(False)


@st.composite
def cases(draw, axes=("vertical", "tangent")):
    """A manipulator and an eq. (4) motion from a pose near its central one, regular."""
    m = draw(manipulators(axes))
    offset = np.array([draw(st.floats(-0.1, 0.1)) for _ in range(3)])
    amplitude = tuple(draw(st.floats(-0.05, 0.05)) for _ in range(3))
    motion = upu3.CosineMotion(
        start=tuple(m.central_position + offset),
        amplitude=amplitude,
        duration=draw(st.floats(0.5, 5.0)),
    )
    t = np.linspace(0.0, motion.duration, 7)
    try:
        inverse_kinematics(
            m, motion.evaluate(t).position, limits=upu3.ConditionLimits(warning=1e3, error=1e3)
        )
        inverse_kinematics(m, motion.evaluate(t + 2e-3).position)
        inverse_kinematics(m, motion.evaluate(t - 2e-3).position)
    except upu3.Upu3Error:
        assume(False)
    return m, motion, t


@SETTINGS
@given(cases())
def test_energy_balance(case):
    m, motion, t = case
    for method in upu3.METHODS:
        result = upu3.solve_motion(m, motion, t, method=method, reactions=False)
        scale = max(1.0, np.max(np.abs(result.power)))
        residual = result.power.sum(1) - energy_rate(m, motion, t)
        assert np.max(np.abs(residual)) < 1e-7 * scale


@SETTINGS
@given(cases(axes=("vertical", "tangent")))
def test_two_methods_agree(case):
    m, motion, t = case
    a = upu3.solve_motion(m, motion, t, method="recursive")
    b = upu3.solve_motion(m, motion, t, method="lagrange")
    assert np.max(np.abs(a.force - b.force)) <= 1e-8 * np.max(np.abs(a.force)) + 1e-12
    assert np.max(np.abs(a.yaw_moment - b.yaw_moment)) <= 1e-8 * (
        1.0 + np.max(np.abs(a.yaw_moment))
    )


@SETTINGS
@given(cases())
def test_loop_closure(case):
    m, motion, t = case
    position = motion.evaluate(t).position
    reached = leg_end_points(m, inverse_kinematics(m, position))
    np.testing.assert_allclose(
        reached, position[:, None, :] + m.platform_joint_offsets, rtol=0, atol=1e-12
    )


def _rotate(vectors, angle):
    c, s = np.cos(angle), np.sin(angle)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return vectors @ rotation.T


@SETTINGS
@given(cases(), st.sampled_from(list(upu3.METHODS)))
def test_symmetry_a_motion_turned_by_120_degrees_permutes_the_legs(case, method):
    m, motion, t = case
    s = motion.evaluate(t)
    turn = 2 * np.pi / 3
    base = upu3.inverse_dynamics(m, s.position, s.velocity, s.acceleration, method=method)
    turned = upu3.inverse_dynamics(
        m,
        _rotate(s.position, turn),
        _rotate(s.velocity, turn),
        _rotate(s.acceleration, turn),
        method=method,
    )
    # Leg B sits where leg A was, C where B was, A where C was.
    permutation = [2, 0, 1]
    np.testing.assert_allclose(turned.force, base.force[:, permutation], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(turned.power, base.power[:, permutation], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(turned.yaw_moment, base.yaw_moment, rtol=1e-9, atol=1e-9)


@SETTINGS
@given(cases(), st.floats(0.1, 10.0), st.sampled_from(list(upu3.METHODS)))
def test_linearity_in_the_masses(case, k, method):
    m, motion, t = case
    scaled = upu3.Manipulator(
        **{
            **m.to_dict(),
            "cylinder_mass": k * m.cylinder_mass,
            "piston_mass": k * m.piston_mass,
            "platform_mass": k * m.platform_mass,
            "cylinder_inertia": tuple(k * v for v in m.cylinder_inertia),
            "piston_inertia": tuple(k * v for v in m.piston_inertia),
        }
    )
    base = upu3.solve_motion(m, motion, t, method=method)
    np.testing.assert_allclose(
        upu3.solve_motion(scaled, motion, t, method=method).force,
        k * base.force,
        rtol=1e-10,
        atol=1e-10,
    )


def test_strategies_produce_cases():
    """The filters above must not reject everything (a property over nothing is no test)."""
    from hypothesis import find

    found = find(cases(), lambda case: True, settings=settings(max_examples=200, deadline=None))
    assert isinstance(found[0], upu3.Manipulator)
