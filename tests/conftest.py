"""Shared fixtures: the paper's manipulator and seeded random manipulators and motions."""

from __future__ import annotations

import numpy as np
import pytest

import upu3


@pytest.fixture
def paper_manipulator() -> upu3.Manipulator:
    return upu3.Manipulator.paper()


def random_manipulator(rng: np.random.Generator) -> upu3.Manipulator:
    """A plausible, well-conditioned 3-UPU with unequal transverse inertia moments."""
    l0 = rng.uniform(0.4, 0.9)
    r = rng.uniform(0.1, 0.35)
    l2 = rng.uniform(0.9, 1.4)
    l3 = rng.uniform(0.4, 0.8)
    m2, m3 = rng.uniform(0.5, 2.0), rng.uniform(0.3, 1.5)
    c2, c3 = rng.uniform(0.3, 0.7) * l2, rng.uniform(0.3, 0.7) * l3
    # Moments about the centres of mass (triangle inequality), then shifted to the joints.
    b2, d2 = rng.uniform(0.05, 0.12, size=2)
    a2 = abs(b2 - d2) + rng.uniform(0.002, 0.02)
    b3, d3 = rng.uniform(0.03, 0.09, size=2)
    a3 = abs(b3 - d3) + rng.uniform(0.002, 0.02)
    while True:
        h = rng.uniform(0.5, 1.0)
        nu = rng.uniform(10.0, 50.0)
        rho = np.hypot(l0 - r * np.cos(np.radians(nu)), r * np.sin(np.radians(nu)))
        slider = np.hypot(h, rho) - l3
        if 0.2 * l2 < slider < 0.6 * l2:
            break
    return upu3.Manipulator(
        base_radius=l0,
        platform_radius=r,
        height=h,
        twist_deg=nu,
        cylinder_length=l2,
        piston_length=l3,
        cylinder_mass=m2,
        piston_mass=m3,
        platform_mass=rng.uniform(1.0, 10.0),
        cylinder_com=c2,
        piston_com=c3,
        cylinder_inertia=(a2, b2 + m2 * c2**2, d2 + m2 * c2**2),
        piston_inertia=(b3 + m3 * c3**2, d3 + m3 * c3**2, a3),
        gravity=rng.uniform(5.0, 12.0),
    )


def random_motion(rng: np.random.Generator, manipulator: upu3.Manipulator) -> upu3.CosineMotion:
    """An eq. (4) motion of random direction and moderate amplitude from the central pose."""
    amplitude = rng.uniform(-1.0, 1.0, size=3) * np.array([0.05, 0.05, 0.06])
    return upu3.CosineMotion(
        start=tuple(manipulator.central_position),
        amplitude=tuple(amplitude),
        duration=rng.uniform(1.0, 4.0),
    )


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)
