"""Hypothesis strategies and settings the property-based tests share: random regular
manipulators, eq. (4) motions near their central pose, and the settings of the
properties and of the fuzzing of the loaders (derandomized: CI cannot flake)."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, assume, settings
from hypothesis import strategies as st

import upu3
from upu3.kinematics.inverse import inverse_kinematics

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
            m,
            motion.evaluate(t).position,
            condition_limits=upu3.ConditionLimits(warning=1e3, error=1e3),
        )
        inverse_kinematics(m, motion.evaluate(t + 2e-3, extrapolate=True).position)
        inverse_kinematics(m, motion.evaluate(t - 2e-3, extrapolate=True).position)
    except upu3.Upu3Error:
        assume(False)
    return m, motion, t


FUZZ = settings(
    max_examples=300,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
