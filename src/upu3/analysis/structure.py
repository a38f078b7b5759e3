"""Stiffness, deflection and natural frequencies of the platform at poses: :func:`stiffness`.

The actuators are springs along their legs (``[stiffness] actuator``, N/m), preloaded by
the forces of each sample (upu3's signs: ``f > 0`` pushes the piston out, so the leg
pushes the platform along ``u = (A4 - A1) / |A4 - A1|``). With ``f(G) = f0 - k (L(G) -
L0)`` the force that holds the platform displaced is ``W(G) = -sum f_i u_i`` and its
Cartesian stiffness ``K = dW/dG = sum k_i u_i u_i^T - sum f_i (I - u_i u_i^T) / L_i``
(the second sum is the preload's geometric stiffness; J.-P. Merlet, *Parallel Robots*,
2006, ch. 8). The deflection of G under the sample's forces: a leg that pushes is
shortened by ``f / k``, so ``delta = -J^-1 (f / k)`` with ``J = d lambda32 / d G``.

Small motions about a pose obey ``M_x x'' + K x = 0``, ``M_x`` the mass matrix of the
whole mechanism in the coordinates of G, from its kinetic energy
(:func:`upu3.analysis.structure_mass.mass_matrix`); the natural frequencies are the
square roots of the generalized eigenvalues of ``(K, M_x)`` over ``2 pi``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..arrays import as_samples, as_times
from ..conditioning import DEFAULT_LIMITS, ConditionLimits
from ..dynamics.api import inverse_dynamics
from ..errors import ConfigError, MotionError, NearSingularWarning
from ..kinematics.velocity import Kinematics, solve_kinematics
from ..model.manipulator import Manipulator
from .clearance import buckling_margin, leg_clearance
from .structure_mass import mass_matrix

__all__ = ["StiffnessResult", "stiffness", "stiffness_matrix", "structural_result"]


@dataclass(frozen=True)
class StiffnessResult:
    """The stiffness and natural frequencies of the platform at N poses (SI units).

    Attributes
    ----------
    times : ndarray, shape (N,) or None
        Times of the samples, s.
    position : ndarray, shape (N, 3)
        G, m.
    force : ndarray, shape (N, 3)
        The actuators' forces the stiffness is preloaded by (the motion's, plus those
        holding the external load), N.
    stiffness : ndarray, shape (N, 3, 3)
        ``K``, symmetric, N/m.
    eigenvalues : ndarray, shape (N, 3)
        Of ``K``, ascending, N/m.
    eigenvectors : ndarray, shape (N, 3, 3)
        Unit eigenvectors of ``K``, as columns (``eigenvectors[n, :, k]``).
    compliance : ndarray, shape (N, 3, 3)
        ``K^-1``, m/N.
    deflection : ndarray, shape (N, 3)
        The displacement of G the actuators' compliance under ``force`` causes, m.
    mass_matrix : ndarray, shape (N, 3, 3)
        ``M_x``, the mechanism's mass matrix in the coordinates of G, kg.
    frequencies_hz : ndarray, shape (N, 3)
        Natural frequencies, ascending, Hz; a negative one is ``-sqrt(-lambda) / 2 pi`` of
        a negative generalized eigenvalue: the pose is statically unstable there.
    modes : ndarray, shape (N, 3, 3)
        The mode shapes, unit columns (``modes[n, :, k]`` for ``frequencies_hz[n, k]``).
    clearance : ndarray, shape (N, 3) or None
        Of the pairs of legs AB, BC, CA, m (``[collision]`` given).
    buckling_margin : ndarray, shape (N, 3) or None
        Euler's load over the compressive force of each leg, inf in tension
        (``[structure]`` given).
    """

    times: np.ndarray | None
    position: np.ndarray
    force: np.ndarray
    stiffness: np.ndarray
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    compliance: np.ndarray
    deflection: np.ndarray
    mass_matrix: np.ndarray
    frequencies_hz: np.ndarray
    modes: np.ndarray
    clearance: np.ndarray | None = None
    buckling_margin: np.ndarray | None = None

    @property
    def k_min(self) -> np.ndarray:
        """The smallest eigenvalue of ``K`` at each pose, N/m; shape (N,)."""
        return self.eigenvalues[:, 0]

    @property
    def lowest_frequency(self) -> np.ndarray:
        """The lowest natural frequency at each pose, Hz; shape (N,)."""
        return self.frequencies_hz[:, 0]


def stiffness_matrix(
    leg_vector: np.ndarray, force: np.ndarray, actuator_stiffness: np.ndarray
) -> np.ndarray:
    """``K = sum k_i u_i u_i^T - sum f_i (I - u_i u_i^T) / L_i``, N/m; shape (N, 3, 3).

    Parameters
    ----------
    leg_vector : ndarray, shape (N, 3, 3)
        ``A4 - A1`` of each leg, m.
    force : ndarray, shape (N, 3)
        Each actuator's force, N (> 0 pushes the piston out).
    actuator_stiffness : ndarray, shape (3,)
        Each actuator's axial stiffness, N/m.
    """
    length = np.linalg.norm(leg_vector, axis=-1)
    unit = leg_vector / length[..., None]
    along = np.einsum("nli,nlj->nlij", unit, unit)
    across = np.eye(3) - along
    axial = np.einsum("l,nlij->nij", actuator_stiffness, along)
    geometric = np.einsum("nl,nlij->nij", force / length, across)
    return axial - geometric


def _generalized_eigen(k: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending, 1/s^2) and unit eigenvectors (columns) of ``K x = w^2 M x``,
    through the Cholesky factor of M: ``L^-1 K L^-T y = w^2 y``, ``x = L^-T y``."""
    lower = np.linalg.cholesky(m)
    inverse = np.linalg.inv(lower)
    reduced = inverse @ k @ np.swapaxes(inverse, -1, -2)
    reduced = 0.5 * (reduced + np.swapaxes(reduced, -1, -2))
    values, vectors = np.linalg.eigh(reduced)
    modes = np.swapaxes(inverse, -1, -2) @ vectors
    return values, oriented(modes)


def oriented(vectors: np.ndarray) -> np.ndarray:
    """The columns of ``vectors`` (..., 3, 3) at unit length, each with its largest
    component positive (an eigenvector's sign is free; this fixes it)."""
    vectors = vectors / np.linalg.norm(vectors, axis=-2, keepdims=True)
    largest = np.take_along_axis(vectors, np.abs(vectors).argmax(-2)[..., None, :], -2)
    return vectors * np.where(largest > 0.0, 1.0, -1.0)


def compiled_result(
    manipulator: Manipulator,
    position: np.ndarray,
    force: np.ndarray,
    load: np.ndarray,
    times: np.ndarray | None = None,
) -> StiffnessResult:
    """:func:`structural_result` by the compiled kernel
    (:mod:`upu3.dynamics.kernel.structure`) at the checked poses ``position`` under the
    actuators' ``force`` and the external ``load`` on G (each (N, 3))."""
    from ..dynamics.kernel.structure import structure_kernel

    structure = manipulator.structure
    n = position.shape[0]
    matrices = [np.empty((n, 3, 3)) for _ in range(6)]
    vectors = [np.empty((n, 3)) for _ in range(4)]
    k, eigenvectors, compliance, masses, modes, _ = matrices
    eigenvalues, deflection, frequencies, preload = vectors
    structure_kernel()(
        np.ascontiguousarray(position, dtype=float), np.ascontiguousarray(force, dtype=float),
        np.ascontiguousarray(load, dtype=float), manipulator.base_joints,
        manipulator.platform_joint_offsets, manipulator.base_axis_vectors,
        np.asarray(structure.actuator_stiffness, dtype=float),
        np.array([manipulator.cylinder_mass, manipulator.piston_mass, manipulator.platform_mass]),
        np.array([manipulator.cylinder_com, manipulator.piston_com]),
        np.asarray(manipulator.cylinder_inertia_com, dtype=float),
        np.asarray(manipulator.piston_inertia_com, dtype=float),
        float(manipulator.piston_length), k, eigenvalues, eigenvectors, compliance,
        deflection, masses, frequencies, modes, preload,
    )  # fmt: skip
    return StiffnessResult(
        times=times,
        position=position,
        force=preload,
        stiffness=k,
        eigenvalues=eigenvalues,
        eigenvectors=eigenvectors,
        compliance=compliance,
        deflection=deflection,
        mass_matrix=masses,
        frequencies_hz=frequencies,
        modes=modes,
        **_clearance_and_buckling(manipulator, structure, position, preload),
    )


def _clearance_and_buckling(manipulator, structure, position, force) -> dict:
    """The result's ``clearance`` and ``buckling_margin``, each None when its section
    ([collision], [structure]) is not given; shared by both engines' results."""
    return {
        "clearance": leg_clearance(manipulator, position) if structure.collision_given else None,
        "buckling_margin": (
            buckling_margin(manipulator, position, force) if structure.buckling_given else None
        ),
    }


def stiffness(
    manipulator: Manipulator,
    position: ArrayLike,
    velocity: ArrayLike | None = None,
    acceleration: ArrayLike | None = None,
    load: ArrayLike | None = None,
    *,
    times: ArrayLike | None = None,
    condition_limits: ConditionLimits = DEFAULT_LIMITS,
    allow_limits: bool = False,
    engine: str = "compiled",
) -> StiffnessResult:
    """Stiffness, compliance, deflection and natural frequencies of the platform at poses.

    Parameters
    ----------
    manipulator : Manipulator
        With its ``[stiffness]`` section (``structure.actuator_stiffness``, N/m).
    position : array_like, shape (N, 3)
        G, frame 0, m (one pose may be given as (3,)).
    velocity, acceleration : array_like, shape (N, 3), optional
        Of G, m/s and m/s^2, for the forces that preload the springs; None: at rest
        (the static forces).
    load : array_like, shape (3,) or (N, 3), optional
        An external force on G, N; the actuators' forces that hold it are added.
    times : array_like, shape (N,), optional
        Times of the samples, s (carried into the result and error messages).
    condition_limits : ConditionLimits
        When to warn about, and when to refuse, poses near a singularity.
    allow_limits : bool
        A pose beyond the joint limits warns instead of raising (default False).
    engine : str
        ``"compiled"`` or ``"reference"``: the engine of the actuators' forces.

    Returns
    -------
    StiffnessResult
        With the clearances when ``[collision]`` is given and the buckling margins when
        ``[structure]`` is.

    Raises
    ------
    ConfigError
        If the manipulator has no ``[stiffness]`` section.
    """
    structure = manipulator.structure
    if structure is None or not structure.stiffness_given:
        raise ConfigError(
            "stiffness.actuator is not given: the stiffness needs the [stiffness] section "
            "(actuator = the axial stiffness of each actuator, N/m)"
        )
    position = as_samples(position, "position")
    n = position.shape[0]
    rest = np.zeros_like(position)
    velocity = rest if velocity is None else as_samples(velocity, "velocity")
    acceleration = rest if acceleration is None else as_samples(acceleration, "acceleration")
    times = None if times is None else as_times(times)
    for name, array in (("velocity", velocity), ("acceleration", acceleration)):
        if array.shape[0] != n:
            raise MotionError(f"{name}: shape {array.shape} does not match position ({n}, 3)")
    dynamics = inverse_dynamics(
        manipulator, position, velocity, acceleration, times=times, reactions=False,
        condition_limits=condition_limits, allow_limits=allow_limits, engine=engine,
    )  # fmt: skip
    external = np.zeros_like(position)
    if load is not None:
        try:
            external = np.broadcast_to(np.asarray(load, dtype=float), position.shape)
        except ValueError:
            raise MotionError(
                f"load: shape {np.shape(load)} is neither (3,) nor that of position ({n}, 3)"
            ) from None
        if not np.all(np.isfinite(external)):
            raise MotionError(f"load: must be finite, got {external[0].tolist()!r} N")
    if engine == "compiled":
        return compiled_result(manipulator, position, dynamics.force, external, times)
    with warnings.catch_warnings():  # the poses' warnings were given by the solve above
        warnings.simplefilter("ignore", NearSingularWarning)
        kinematics = solve_kinematics(
            manipulator, position, velocity, acceleration, times, condition_limits
        )
    jacobian = kinematics.q_inverse[..., 2, :]  # d lambda32 / d G: row i is u_i
    # Virtual work: J^T df = -F keeps the platform in equilibrium under the load F.
    transpose = np.swapaxes(jacobian, -1, -2)
    force = dynamics.force - np.linalg.solve(transpose, external[..., None])[..., 0]
    return structural_result(manipulator, kinematics, force, times)


def structural_result(
    manipulator: Manipulator,
    kinematics: Kinematics,
    force: np.ndarray,
    times: np.ndarray | None = None,
) -> StiffnessResult:
    """The :class:`StiffnessResult` at the poses of ``kinematics`` (from
    :func:`~upu3.solve_kinematics`) under the actuators' ``force`` (N, 3), N: what
    :func:`stiffness` returns, for forces already computed (a solve's)."""
    structure = manipulator.structure
    position = kinematics.configuration.platform_position
    jacobian = kinematics.q_inverse[..., 2, :]  # d lambda32 / d G: row i is u_i
    springs = np.asarray(structure.actuator_stiffness, dtype=float)
    k = stiffness_matrix(kinematics.configuration.leg_vector, force, springs)
    eigenvalues, eigenvectors = np.linalg.eigh(k)
    eigenvectors = oriented(eigenvectors)
    shortening = force / springs  # a leg that pushes is shortened by f / k
    deflection = -np.linalg.solve(jacobian, shortening[..., None])[..., 0]
    masses = mass_matrix(manipulator, kinematics)
    values, modes = _generalized_eigen(k, masses)
    frequencies = np.sign(values) * np.sqrt(np.abs(values)) / (2.0 * math.pi)
    return StiffnessResult(
        times=times,
        position=position,
        force=force,
        stiffness=k,
        eigenvalues=eigenvalues,
        eigenvectors=eigenvectors,
        compliance=np.linalg.inv(k),
        deflection=deflection,
        mass_matrix=masses,
        frequencies_hz=frequencies,
        modes=modes,
        **_clearance_and_buckling(manipulator, structure, position, force),
    )
