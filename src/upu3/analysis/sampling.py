"""Random manipulators and motions inside the reachable, non-singular region.

Used by ``upu3 verify`` and by the tests to exercise the solvers away from the
paper's one design. Ranges are plausible for a bench-top 3-UPU (SI units).
"""

from __future__ import annotations

import numpy as np

from ..arrays import as_samples
from ..conditioning import DEFAULT_LIMITS, ConditionLimits
from ..errors import Upu3Error
from ..kinematics.inverse import inverse_kinematics
from ..model.manipulator import Manipulator
from ..motion.base import uniform_times
from ..motion.cosine import CosineMotion


def random_manipulator(rng: np.random.Generator, base_axis: str = "vertical") -> Manipulator:
    """A well-conditioned 3-UPU with unequal transverse inertia moments.

    Moments are drawn about each centre of mass (obeying the triangle
    inequality), then shifted to the joints. ``base_axis`` is ``"vertical"``,
    ``"tangent"`` or ``"random"`` (three random unit vectors, each at least 30
    degrees away from its leg's central direction).
    """
    for _ in range(1000):  # geometry with the slider mid-stroke at the central configuration
        l0 = rng.uniform(0.4, 0.9)
        r = rng.uniform(0.1, 0.35)
        l2 = rng.uniform(0.9, 1.4)
        l3 = rng.uniform(0.4, 0.8)
        h = rng.uniform(0.5, 1.0)
        nu = rng.uniform(10.0, 50.0)
        rho = np.hypot(l0 - r * np.cos(np.radians(nu)), r * np.sin(np.radians(nu)))
        if 0.2 * l2 < np.hypot(h, rho) - l3 < 0.6 * l2:
            break
    else:  # pragma: no cover - the ranges make this practically impossible
        raise Upu3Error("random_manipulator: no geometry found in 1000 draws")
    m2, m3 = rng.uniform(0.5, 2.0), rng.uniform(0.3, 1.5)
    c2, c3 = rng.uniform(0.3, 0.7) * l2, rng.uniform(0.3, 0.7) * l3
    b2, d2 = rng.uniform(0.05, 0.12, size=2)
    a2 = abs(b2 - d2) + rng.uniform(0.002, 0.02)
    b3, d3 = rng.uniform(0.03, 0.09, size=2)
    a3 = abs(b3 - d3) + rng.uniform(0.002, 0.02)
    values = dict(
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
    if base_axis != "random":
        return Manipulator(**values, base_axis=base_axis)
    legs = Manipulator(**values).central_leg_vectors
    legs = legs / np.linalg.norm(legs, axis=1, keepdims=True)
    axes = []
    for leg in legs:
        axis = rng.normal(size=3)
        while abs(axis @ leg) >= np.cos(np.radians(30.0)) * np.linalg.norm(axis):
            axis = rng.normal(size=3)  # redraw: too close to the leg
        axes.append(tuple(float(v) for v in axis / np.linalg.norm(axis)))
    return Manipulator(**values, base_axis=tuple(axes))


def is_regular(
    manipulator: Manipulator, position: np.ndarray, condition_limit: float = DEFAULT_LIMITS.error
) -> bool:
    """True when every sample of ``position`` (N, 3) is reachable and its condition numbers
    (gimbal lock, parallel singularity: :class:`~upu3.conditioning.ConditionLimits`) stay
    below ``condition_limit``; never warns."""
    condition_limits = ConditionLimits(warning=condition_limit, error=condition_limit)
    try:
        inverse_kinematics(
            manipulator, as_samples(position, "position"), condition_limits=condition_limits
        )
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


def random_workspace_motion(
    rng: np.random.Generator,
    manipulator: Manipulator,
    check_samples: int = 41,
    condition_limit: float = 1e3,
) -> CosineMotion:
    """An eq. (4) motion starting anywhere in the reachable workspace (not only the central
    pose), regular and with condition numbers below ``condition_limit`` along the way."""
    span = np.array([0.5, 0.5, 0.5]) * manipulator.cylinder_length
    for _ in range(1000):
        start = manipulator.central_position + rng.uniform(-1.0, 1.0, size=3) * span
        amplitude = rng.uniform(-1.0, 1.0, size=3) * 0.1 * manipulator.cylinder_length
        motion = CosineMotion(
            start=tuple(float(v) for v in start),
            amplitude=tuple(float(v) for v in amplitude),
            duration=float(rng.uniform(0.5, 4.0)),
        )
        samples = motion.evaluate(uniform_times(motion.duration, check_samples))
        if is_regular(manipulator, samples.position, condition_limit):
            return motion
    raise Upu3Error("random_workspace_motion: no regular motion found in 1000 draws")
