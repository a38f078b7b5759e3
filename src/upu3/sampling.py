"""Random manipulators and motions inside the reachable, non-singular region.

Used by ``upu3 verify`` and by the tests to exercise the solvers away from the
paper's one design. Ranges are plausible for a bench-top 3-UPU (SI units).
"""

from __future__ import annotations

import numpy as np

from .errors import Upu3Error
from .kinematics import as_samples, connectivity_matrix, inverse_kinematics, virtual_velocities
from .model import Manipulator
from .motion import CosineMotion, uniform_times


def random_manipulator(rng: np.random.Generator) -> Manipulator:
    """A well-conditioned 3-UPU with unequal transverse inertia moments.

    Moments are drawn about each centre of mass (obeying the triangle
    inequality), then shifted to the joints.
    """
    l0 = rng.uniform(0.4, 0.9)
    r = rng.uniform(0.1, 0.35)
    l2 = rng.uniform(0.9, 1.4)
    l3 = rng.uniform(0.4, 0.8)
    m2, m3 = rng.uniform(0.5, 2.0), rng.uniform(0.3, 1.5)
    c2, c3 = rng.uniform(0.3, 0.7) * l2, rng.uniform(0.3, 0.7) * l3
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
    return Manipulator(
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


def is_regular(manipulator: Manipulator, position: np.ndarray) -> bool:
    """True when every sample of ``position`` (N, 3) is reachable and non-singular."""
    try:
        configuration = inverse_kinematics(manipulator, as_samples(position, "position"))
        virtual_velocities(np.linalg.inv(connectivity_matrix(manipulator, configuration)))
    except Upu3Error:
        return False
    return True


def random_motion(
    rng: np.random.Generator, manipulator: Manipulator, check_samples: int = 41
) -> CosineMotion:
    """An eq. (4) motion of random direction and moderate amplitude from the central pose,
    reachable and non-singular at ``check_samples`` uniform times (redrawn until it is)."""
    for _ in range(100):
        amplitude = rng.uniform(-1.0, 1.0, size=3) * np.array([0.05, 0.05, 0.06])
        motion = CosineMotion(
            start=tuple(float(v) for v in manipulator.central_position),
            amplitude=tuple(float(v) for v in amplitude),
            duration=float(rng.uniform(1.0, 4.0)),
        )
        samples = motion.evaluate(uniform_times(motion.duration, check_samples))
        if is_regular(manipulator, samples.position):
            return motion
    raise Upu3Error("random_motion: no regular motion found in 100 draws")
