"""Forward dynamics: the motion of the mechanism under given actuator forces.

The state is the platform's position and velocity, and, for vertical base
axes (whose legs let the platform turn about z0), its yaw angle and rate. The
accelerations come from the recursive inverse dynamics, which is affine in the
accelerations: ``Q = A(q) qddot + b(q, qdot)`` with ``Q = (f_A, f_B, f_C[, M])``
(M the moment applied to the platform about +z0). ``A`` and ``b`` are read off
inverse-dynamics calls (as Pinocchio builds its mass matrix from RNEA), and
``qddot = A^-1 (Q - b)`` is integrated by SciPy's DOP853 at tight tolerances.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import DOP853
from scipy.interpolate import CubicSpline

from .dynamics import FORCE_LIMIT
from .errors import MotionError, Upu3Error
from .kinematics import solve_kinematics
from .model import LEG_NAMES, Manipulator, show
from .motion import as_times
from .recursive import recursive_inverse_dynamics
from .tables import ForceTable

ForceInput = ForceTable | Callable[[float], np.ndarray]


def yaw_is_free(manipulator: Manipulator) -> bool:
    """True when every base axis is vertical: the legs leave the rotation about z0 free."""
    return bool(np.all(np.abs(manipulator.base_axis_vectors[:, 2]) > 1.0 - 1e-12))


def generalized_forces(
    manipulator: Manipulator, q: np.ndarray, qdot: np.ndarray, qddot: np.ndarray
) -> np.ndarray:
    """``(f_A, f_B, f_C[, M_z])`` needed for the platform motion ``q = (x, y, z[, yaw])``.

    Parameters
    ----------
    q, qdot, qddot : ndarray, shape (N, 3) or (N, 4)
        Position of G (m) and, with four columns, the yaw (rad), with their rates and
        accelerations.

    Returns
    -------
    ndarray, shape (N, 3) or (N, 4)
        Actuator forces (N) and, with the yaw, the moment about +z0 that must act
        on the platform (N m).
    """
    turning = q.shape[1] == 4
    yaw = (q[:, 3], qdot[:, 3], qddot[:, 3]) if turning else None
    kinematics = solve_kinematics(manipulator, q[:, :3], qdot[:, :3], qddot[:, :3], yaw=yaw)
    result = recursive_inverse_dynamics(manipulator, kinematics, reactions=turning)
    if not turning:
        return result.force
    return np.column_stack([result.force, result.reactions.holding_moment[:, 2]])


@dataclass(frozen=True)
class SimulationResult:
    """A simulated motion at N output times.

    Attributes
    ----------
    time : ndarray, shape (N,)
        s.
    position, velocity : ndarray, shape (N, 3)
        Of G in frame 0; m, m/s.
    yaw, yaw_rate : ndarray, shape (N,)
        Rotation of the platform about +z0 and its rate (zero when the joints hold
        the orientation); rad, rad/s.
    slider_position, slider_velocity : ndarray, shape (N, 3)
        ``lambda32`` and ``v32`` of legs A, B, C; m, m/s.
    force : ndarray, shape (N, 3)
        The applied actuator forces, N.
    yaw_free : bool
        Whether the yaw was a degree of freedom of the simulation.
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    yaw: np.ndarray
    yaw_rate: np.ndarray
    slider_position: np.ndarray
    slider_velocity: np.ndarray
    force: np.ndarray
    yaw_free: bool


def _force_function(forces: ForceInput) -> tuple[Callable[[float], np.ndarray], tuple | None]:
    if isinstance(forces, ForceTable):
        with np.errstate(over="ignore", invalid="ignore"):
            try:
                spline = CubicSpline(forces.time, forces.force, axis=0)
            except ValueError:  # the spline's slopes overflow
                message = _largest_force(forces, lambda t: np.zeros(3), 0.0)
                raise SimulationError(
                    f"forces: the cubic spline through the table overflows; {message}"
                ) from None
        return (lambda t: spline(t)), (float(forces.time[0]), float(forces.time[-1]))
    if callable(forces):
        return (lambda t: np.asarray(forces(t), dtype=float).reshape(3)), None
    raise MotionError(f"forces = {type(forces).__name__}: expected a ForceTable or a callable")


def _largest_force(forces: ForceInput, force_of: Callable[[float], np.ndarray], t: float) -> str:
    """The largest applied force (in the table, or of the function at ``t``), for the
    message of an integration that broke down."""
    if isinstance(forces, ForceTable):
        row, leg = np.unravel_index(np.argmax(np.abs(forces.force)), forces.force.shape)
        value, when = forces.force[row, leg], forces.time[row]
    else:
        applied = np.asarray(force_of(t), dtype=float)
        leg = int(np.argmax(np.abs(applied)))
        value, when = applied[leg], t
    largest = f"f_{LEG_NAMES[leg]} = {show(value)} N at t = {show(when)} s"
    if abs(value) > FORCE_LIMIT:
        return f"the forces are too large: {largest} is beyond {FORCE_LIMIT:g} N, no machine's"
    return f"check the forces' magnitudes (the largest, {largest})"


class SimulationError(Upu3Error):
    """The simulated motion left the workspace or could not be integrated."""


def simulate(
    manipulator: Manipulator,
    forces: ForceInput,
    t_span: tuple[float, float] | None = None,
    initial_state: dict[str, np.ndarray | float] | None = None,
    times: np.ndarray | None = None,
    yaw_moment: Callable[[float], float] | None = None,
    rtol: float = 1e-11,
    atol: float = 1e-12,
) -> SimulationResult:
    """Integrate the mechanism's motion under the actuator forces ``forces``.

    Parameters
    ----------
    manipulator : Manipulator
        The mechanism. With vertical base axes the platform's yaw is simulated too.
    forces : ForceTable or callable
        ``f_A, f_B, f_C`` (N) against time: a table (interpolated by a cubic
        spline) or a function of t (s) returning 3 values.
    t_span : (float, float), optional
        Start and end, s; default the table's span (required with a callable).
    initial_state : dict, optional
        ``position`` (3,), ``velocity`` (3,), ``yaw``, ``yaw_rate``; default the central
        configuration at rest.
    times : array_like, shape (N,), optional
        Output times inside ``t_span``, s; default 101 uniform times.
    yaw_moment : callable, optional
        Moment applied to the platform about +z0 (N m) as a function of t; default none.
    rtol, atol : float
        Tolerances of the DOP853 integrator (atol in m, m/s, rad, rad/s).

    Raises
    ------
    SimulationError
        When the motion leaves the workspace (a slider out of its cylinder, a
        singular pose), naming the time.
    """
    force_of, table_span = _force_function(forces)
    if t_span is None:
        if table_span is None:
            raise MotionError("t_span: required when the forces are a function")
        t_span = table_span
    start, end = (float(v) for v in t_span)
    if not (np.isfinite(start) and np.isfinite(end) and end > start):
        raise MotionError(f"t_span = {show(t_span)}: needs finite start < end (s)")
    if table_span is not None and (start < table_span[0] or end > table_span[1] * (1 + 1e-12)):
        raise MotionError(
            f"t_span = ({start!r}, {end!r}) s: outside the force table's time span "
            f"[{table_span[0]!r}, {table_span[1]!r}] s"
        )
    output = np.linspace(start, end, 101) if times is None else as_times(times, "times")
    if np.any(output < start) or np.any(output > end) or np.any(np.diff(output) <= 0):
        raise MotionError(f"times: must increase within t_span = ({start!r}, {end!r}) s")
    turning = yaw_is_free(manipulator)
    k = 4 if turning else 3
    state = initial_state or {}
    position = np.asarray(state.get("position", manipulator.central_position), dtype=float)
    velocity = np.asarray(state.get("velocity", np.zeros(3)), dtype=float)
    q0 = np.concatenate([position, [float(state.get("yaw", 0.0))]])[:k]
    v0 = np.concatenate([velocity, [float(state.get("yaw_rate", 0.0))]])[:k]
    if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(v0))):
        raise MotionError(f"initial_state = {show(state)}: must be finite")
    identity = np.eye(k)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        if not np.all(np.isfinite(y)):  # the integrator's trial state overflowed
            raise FloatingPointError("the state is not finite")
        q, qdot = y[:k], y[k:]
        # One batch: bias (with velocity), gravity alone, and unit accelerations.
        qs = np.tile(q, (k + 2, 1))
        qdots = np.vstack([qdot, np.zeros((k + 1, k))])
        qddots = np.vstack([np.zeros((2, k)), identity])
        generalized = generalized_forces(manipulator, qs, qdots, qddots)
        bias, gravity = generalized[0], generalized[1]
        mass = (generalized[2:] - gravity).T  # column j: A e_j
        applied = force_of(t)
        if turning:
            applied = np.append(applied, yaw_moment(t) if yaw_moment else 0.0)
        return np.concatenate([qdot, np.linalg.solve(mass, applied - bias)])

    y0 = np.concatenate([q0, v0])
    try:
        rhs(start, y0)
    except Upu3Error as error:
        raise SimulationError(f"initial_state: {error}") from None
    segments = []
    problem = None
    solver = None
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        try:
            solver = DOP853(rhs, start, y0, end, rtol=rtol, atol=atol)
            while solver.status == "running":
                solver.step()
                if solver.status == "failed":
                    problem = f"the integrator failed at t = {solver.t:.6g} s"
                    break
                segments.append((solver.t_old, solver.t, solver.dense_output()))
        except Upu3Error as error:
            problem = (
                f"at t = {solver.t if solver else start:.6g} s the simulated motion leaves the "
                f"workspace: {error}"
            )
        except (np.linalg.LinAlgError, FloatingPointError, ValueError) as error:
            when = solver.t if solver else start
            problem = (
                f"at t = {when:.6g} s the integration broke down ({error}): "
                + _largest_force(forces, force_of, when)
            )
    if problem:
        raise SimulationError(problem)
    states = np.empty((output.size, 2 * k))
    j = 0
    for i, t in enumerate(output):
        while j < len(segments) - 1 and t > segments[j][1]:
            j += 1
        states[i] = y0 if t == start else segments[j][2](t)
    q, qdot = states[:, :k], states[:, k:]
    yaw = (q[:, 3], qdot[:, 3], np.zeros(output.size)) if turning else None
    kinematics = solve_kinematics(
        manipulator, q[:, :3], qdot[:, :3], np.zeros((output.size, 3)), yaw=yaw
    )
    zeros = np.zeros(output.size)
    return SimulationResult(
        time=output,
        position=q[:, :3],
        velocity=qdot[:, :3],
        yaw=q[:, 3] if turning else zeros,
        yaw_rate=qdot[:, 3] if turning else zeros,
        slider_position=kinematics.configuration.joint_position[..., 2],
        slider_velocity=kinematics.joint_velocity[..., 2],
        force=np.array([force_of(t) for t in output]),
        yaw_free=turning,
    )
