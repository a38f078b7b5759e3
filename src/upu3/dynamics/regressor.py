"""The dynamics linear in the parameters: the regressor ``Y`` with ``f = Y @ theta``.

The actuator forces are linear in the inertial parameters of each body written about its
joint (its mass ``m``, its first moment ``m c`` along the leg and its principal moments
``J`` about the joint, as eqs. (12) and (22) take them) and in the actuators' friction
coefficients (:mod:`.friction`): the Newton-Euler equations of a body about a point of
it are linear in ``(m, m c, J)``, and eq. (17)'s virtual work sums them. This is the
classical parametrization of identification (Khalil and Dombre, *Modeling,
Identification and Control of Robots*, 2002, chapters 9 and 12; Gautier and Khalil,
"Direct calculation of minimum set of inertial parameters of serial robots", IEEE
Trans. Robotics and Automation 6(3), 1990), here for the closed chains of the 3-UPU.

Each column of ``Y`` is the inverse dynamics (either method, either engine) of the
mechanism with that one parameter set to 1 and every other to 0, with the manipulator's
geometry and gravity; a first moment's column is the difference of a body with unit mass
and its centre of mass at 1 m and at the joint. The platform's inertia enters only a
turning platform, never the translational forces, and is no parameter here.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
from numpy.typing import ArrayLike

from ..conditioning import DEFAULT_LIMITS, ConditionLimits
from ..model.constants import Model, as_model, inertia_about_com
from ..model.manipulator import Manipulator
from ..model.paper import LEG_NAMES
from .core import array_pieces, options, solve_pieces

__all__ = ["PARAMETER_NAMES", "manipulator_with", "parameters", "regressor"]

# The parameters, in the order of theta, named as the manipulator file's keys.
_BODY_NAMES = {
    "cylinder": ("mass.cylinder", "mass.cylinder * mass.cylinder_com",
                 "inertia.cylinder[x2]", "inertia.cylinder[y2]", "inertia.cylinder[z2]"),
    "piston": ("mass.piston", "mass.piston * mass.piston_com",
               "inertia.piston[x3]", "inertia.piston[y3]", "inertia.piston[z3]"),
}  # fmt: skip
PARAMETER_NAMES: tuple[str, ...] = (
    *_BODY_NAMES["cylinder"],
    *_BODY_NAMES["piston"],
    "mass.platform",
    *(f"actuators.viscous[{leg}]" for leg in LEG_NAMES),
    *(f"actuators.coulomb[{leg}]" for leg in LEG_NAMES),
)
# Units of each parameter, in the order of PARAMETER_NAMES.
PARAMETER_UNITS: tuple[str, ...] = (
    *("kg", "kg m", "kg m^2", "kg m^2", "kg m^2") * 2,
    "kg",
    *("N s/m",) * 3,
    *("N",) * 3,
)
RIGID = 11  # the rigid bodies' parameters come first; the six friction coefficients last


def parameters(manipulator: Manipulator | Model) -> tuple[np.ndarray, tuple[str, ...]]:
    """The parameter vector ``theta`` of ``manipulator`` and its names.

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism (SI units).

    Returns
    -------
    theta : ndarray, shape (17,)
        In the order of :data:`PARAMETER_NAMES`: per cylinder and piston its mass (kg),
        first moment ``m c`` (kg m), principal moments about its joint (kg m^2); the
        platform's mass (kg); the viscous (N s/m) and Coulomb (N) friction of actuators
        A, B, C.
    names : tuple of str
        :data:`PARAMETER_NAMES`.
    """
    model = as_model(manipulator)
    theta = np.array(
        [
            model.cylinder_mass,
            model.cylinder_mass * model.cylinder_com,
            *model.cylinder_inertia,
            model.piston_mass,
            model.piston_mass * model.piston_com,
            *model.piston_inertia,
            model.platform_mass,
            *model.viscous_friction,
            *model.coulomb_friction,
        ],
        dtype=float,
    )
    return theta, PARAMETER_NAMES


def _bodies_model(model: Model, cylinder, piston, platform_mass: float) -> Model:
    """``model`` with other masses and inertias and no friction, unchecked (a mass may be
    0): ``cylinder`` and ``piston`` are ``(m, c, J)``."""
    (m2, c2, j2), (m3, c3, j3) = cylinder, piston
    legs = tuple(
        leg._replace(
            m2=m2,
            m3=m3,
            c2=c2,
            c3=c3,
            J2x=j2[0],
            J2y=j2[1],
            J2z=j2[2],
            J3x=j3[0],
            J3y=j3[1],
            J3z=j3[2],
        )  # fmt: skip
        for leg in model.lagrange_constants
    )
    return dataclasses.replace(
        model,
        cylinder_mass=m2, cylinder_com=c2, cylinder_inertia=tuple(j2),
        cylinder_inertia_com=inertia_about_com(tuple(j2), 0, m2, c2),
        piston_mass=m3, piston_com=c3, piston_inertia=tuple(j3),
        piston_inertia_com=inertia_about_com(tuple(j3), 2, m3, c3),
        platform_mass=platform_mass, lagrange_constants=legs,
        viscous_friction=np.zeros(3), coulomb_friction=np.zeros(3),
    )  # fmt: skip


def _unit_models(model: Model) -> list[Model]:
    """The models whose rigid forces give the columns: per body, unit mass at the joint,
    unit mass at 1 m (the first moment's column is their difference), each unit moment;
    then the platform's unit mass."""
    none = (0.0, 0.0, (0.0, 0.0, 0.0))
    units = [tuple(float(k == j) for k in range(3)) for j in range(3)]
    models = []
    for body in ("cylinder", "piston"):
        variants = [(1.0, 0.0, (0.0, 0.0, 0.0)), (1.0, 1.0, (0.0, 0.0, 0.0))]
        variants += [(0.0, 0.0, unit) for unit in units]
        for variant in variants:
            pair = (variant, none) if body == "cylinder" else (none, variant)
            models.append(_bodies_model(model, *pair, 0.0))
    models.append(_bodies_model(model, none, none, 1.0))
    return models


def regressor(
    manipulator: Manipulator | Model,
    position: ArrayLike,
    velocity: ArrayLike,
    acceleration: ArrayLike,
    *,
    method: str = "recursive",
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
    allow_limits: bool = False,
    engine: str = "compiled",
) -> tuple[np.ndarray, tuple[str, ...]]:
    """The regressor ``Y`` of the actuator forces: ``force = Y @ theta``.

    Parameters
    ----------
    manipulator : Manipulator or Model
        The mechanism: its geometry and gravity (its masses, inertias and friction do
        not enter ``Y``).
    position, velocity, acceleration : array_like, shape (N, 3)
        The motion of G in frame 0: m, m/s, m/s^2 (batch first).
    method : str
        ``"recursive"`` or ``"lagrange"``: the method of each column (the same ``Y``).
    condition_limits : ConditionLimits
        When to warn about, and when to refuse, a pose near a singularity (the
        ``limits`` of :func:`upu3.inverse_dynamics`).
    allow_limits : bool
        Warn, rather than refuse, a pose beyond the joint limits.
    engine : str
        ``"compiled"`` (the kernel) or ``"reference"`` (NumPy).

    Returns
    -------
    Y : ndarray, shape (N, 3, 17)
        ``Y[n, i, k]``: the force of actuator i at sample n per unit of parameter k (N
        per the parameter's unit, :data:`PARAMETER_UNITS`).
    names : tuple of str
        The parameters' names, in the order of :func:`parameters`' ``theta``.

    Raises
    ------
    UnreachablePoseError, SingularPoseError, LimitError, MotionError
        As :func:`upu3.inverse_dynamics` for the same samples.
    """
    model = as_model(manipulator)
    settings = options(
        method=method, engine=engine, reactions=False, condition_limits=condition_limits, threads=1,
        allow_limits=allow_limits, chunk=None,
    )  # fmt: skip
    columns = []
    slider_velocity = None
    for index, unit in enumerate(_unit_models(model)):
        pieces, _ = array_pieces(
            position, velocity, acceleration, None, settings.chunk, settings.engine
        )
        with warnings.catch_warnings():
            if index:  # the poses' warnings once, with the first column
                warnings.simplefilter("ignore")
            results = list(solve_pieces(unit, pieces, settings, refuse_forces=False))
        columns.append(np.concatenate([r.force for r in results]))
        if slider_velocity is None:
            slider_velocity = np.concatenate([r.joint_velocity[:, :, 2] for r in results])
    n = columns[0].shape[0]
    y = np.empty((n, 3, len(PARAMETER_NAMES)))
    for start in (0, 5):  # cylinder, piston: m, m c (a difference), J
        at_joint, at_one, *moments = columns[start : start + 5]
        y[:, :, start] = at_joint
        y[:, :, start + 1] = at_one - at_joint
        for k, column in enumerate(moments):
            y[:, :, start + 2 + k] = column
    y[:, :, 10] = columns[10]
    eye = np.eye(3)
    y[:, :, RIGID : RIGID + 3] = slider_velocity[:, :, None] * eye
    y[:, :, RIGID + 3 :] = np.sign(slider_velocity)[:, :, None] * eye
    return y, PARAMETER_NAMES


def manipulator_with(manipulator: Manipulator, theta: np.ndarray) -> Manipulator:
    """``manipulator`` with the parameters ``theta`` (as :func:`parameters` orders them):
    masses, centres of mass ``m c / m``, moments about the joints, friction; its geometry,
    gravity, platform inertia and limits kept.

    Raises
    ------
    ConfigError
        When ``theta`` is no physical body (a mass <= 0, a centre of mass off its body,
        moments about the centre of mass not positive or breaking the triangle inequality,
        friction < 0): the manipulator's own message.
    """
    theta = np.asarray(theta, dtype=float)

    def friction(values: np.ndarray) -> float | tuple[float, float, float]:
        numbers = tuple(float(v) for v in values)
        return numbers[0] if numbers[0] == numbers[1] == numbers[2] else numbers

    m2, m3 = float(theta[0]), float(theta[5])
    return dataclasses.replace(
        manipulator,
        cylinder_mass=m2,
        cylinder_com=float(theta[1]) / m2 if m2 > 0.0 else float(theta[1]),
        cylinder_inertia=tuple(float(v) for v in theta[2:5]),
        piston_mass=m3,
        piston_com=float(theta[6]) / m3 if m3 > 0.0 else float(theta[6]),
        piston_inertia=tuple(float(v) for v in theta[7:10]),
        platform_mass=float(theta[10]),
        viscous_friction=friction(theta[RIGID : RIGID + 3]),
        coulomb_friction=friction(theta[RIGID + 3 :]),
    )
