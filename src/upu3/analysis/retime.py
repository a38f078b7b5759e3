"""The fastest rest-to-rest timing of a path under the actuators' limits (``upu3 retime``).

Along a path ``p(s)`` timed by ``s(t)``, G's velocity is ``p' s_dot`` and its acceleration
``p'' s_dot^2 + p' s_ddot``; the inverse dynamics (eqs. 12-17) is linear in the
acceleration and quadratic in the velocity, so each actuator force is
``f = a(s) s_ddot + b(s) s_dot^2 + c(s)``, the slider speed ``v32 = w(s) s_dot`` and the
slider acceleration ``gamma32 = g(s) s_ddot + h(s) s_dot^2``. :func:`path_dynamics`
obtains these exactly from the solver at three states of each grid point (rest; unit
``s_ddot``; unit ``s_dot``); :func:`retime` hands them to TOPP-RA
(:mod:`upu3.analysis.topp`) and returns the motion as a trajectory table.

Coulomb friction (``[actuators] coulomb``) adds ``coulomb_i sign(v32_i)`` to each force;
along a forward motion (``s_dot > 0``, rest to rest) ``sign(v32_i) = sign(w_i(s))``, a
function of ``s`` alone, so it belongs to ``c(s)``. Viscous friction (``viscous_i v32_i =
viscous_i w_i s_dot``) adds ``d(s) s_dot``, ``d = viscous w``: linear in ``s_dot``, not in
``s_dot^2``, so a manipulator with it is retimed by the exact stages of
:mod:`upu3.analysis.topp_viscous` instead of TOPP-RA's linear programs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..dynamics import inverse_dynamics
from ..errors import LimitError, MotionError, SingularPoseError, UnreachablePoseError, show
from ..model.manipulator import Manipulator  # at run time: typing.get_type_hints resolves it
from ..model.paper import LEG_NAMES
from ..motion.base import Motion
from ..motion.path import Path
from ..motion.path_curve import path_from
from ..motion.table import TableMotion
from .path_limits import coulomb_along, default_force, limit_vector
from .topp import InfeasibleError, time_optimal
from .topp_viscous import time_optimal_viscous

DEFAULT_GRIDPOINTS = 200


@dataclass(frozen=True)
class PathDynamics:
    """The dynamics along a path at N grid points, all arrays (N, 3), one column a leg.

    ``f = force_acceleration s_ddot + force_speed s_dot^2 + static_force`` (N),
    ``v32 = slider_rate s_dot`` (m/s), ``gamma32 = slider_acceleration_gain s_ddot +
    slider_speed_gain s_dot^2`` (m/s^2); ``s_dot`` in m/s, ``s_ddot`` in m/s^2."""

    arc_length: np.ndarray
    position: np.ndarray  # p(s), m
    force_acceleration: np.ndarray  # a(s), N per m/s^2 (kg)
    force_speed: np.ndarray  # b(s), N per m^2/s^2 (kg/m)
    static_force: np.ndarray  # c(s), N
    slider_rate: np.ndarray  # w(s), dimensionless
    slider_acceleration_gain: np.ndarray  # dimensionless
    slider_speed_gain: np.ndarray  # 1/m
    viscous_force: np.ndarray  # d(s), N per m/s of s_dot: viscous_i w_i(s)


def path_dynamics(
    manipulator: Manipulator, path: Path, arc_length: np.ndarray, *, engine: str = "compiled"
) -> PathDynamics:
    """The coefficients ``a, b, c`` of the forces (and those of the sliders) along
    ``path`` at ``arc_length`` (N,) m, from three solves of the recursive method (eqs.
    12-17): at rest (``c``), at ``s_ddot = 1`` (``a + c``) and at ``s_dot = 1`` (``b +
    c``); exact, the forces being affine in ``s_ddot`` and in ``s_dot^2``. The actuators'
    Coulomb friction is in ``c``, for a forward motion (``s_dot > 0``; see the module),
    their viscous friction in ``d``: ``f = a s_ddot + b s_dot^2 + c + d s_dot``.

    Raises
    ------
    MotionError
        A grid point of the path out of reach, singular or beyond a joint limit, with its
        arc length and the solver's reason.
    """
    samples = path.evaluate(arc_length)
    p, t, k = samples.position, samples.tangent, samples.curvature
    zero = np.zeros_like(p)
    try:
        rest = inverse_dynamics(manipulator, p, zero, zero, reactions=False, engine=engine)
    except (UnreachablePoseError, SingularPoseError, LimitError) as error:
        raise MotionError(f"path {_at(error, samples)}") from None
    moving = inverse_dynamics(
        manipulator,
        np.concatenate([p, p]),
        np.concatenate([zero, t]),
        np.concatenate([t, k]),
        reactions=False,
        engine=engine,
    )
    n = len(p)
    c = rest.force  # at rest: no friction (sign(0) = 0)
    accelerating, coasting = moving.force[:n], moving.force[n:]
    rate = moving.slider_velocity[n:]  # w(s), the slider speed at s_dot = 1
    # The solver's coasting force holds the friction at v32 = w: Coulomb's is c's
    # (the same at every s_dot > 0), the viscous d's (at s_dot = 1), none of it b's.
    friction = coulomb_along(manipulator, rate)
    viscous = np.broadcast_to(np.asarray(manipulator.viscous_friction, dtype=float), (3,))
    viscous_force = viscous * rate
    slider_acc = moving.slider_acceleration
    return PathDynamics(
        arc_length=samples.arc_length,
        position=p,
        force_acceleration=accelerating - c,
        force_speed=coasting - friction - viscous_force - c,
        static_force=c + friction,
        slider_rate=rate,
        slider_acceleration_gain=slider_acc[:n] - rest.slider_acceleration,
        slider_speed_gain=slider_acc[n:] - rest.slider_acceleration,
        viscous_force=viscous_force,
    )


def _at(error: Exception, samples: Any) -> str:
    """The solver's message on sample k, said at the arc length of grid point k."""
    text = str(error)
    words = text.split("sample ", 1)
    if len(words) == 2 and words[1].split(":")[0].split()[0].isdigit():
        k = int(words[1].split(":")[0].split()[0])
        detail = text.split(":", 1)[-1].strip() if ":" in text else text
        s, g = float(samples.arc_length[k]), samples.position[k].tolist()
        return f"at s = {show(s)} m (G at {g!r}): {detail}"
    return text


def _grid(path: Path, gridpoints: int) -> list[tuple[Path, np.ndarray]]:
    """Each smooth piece of ``path`` with its grid, ``gridpoints`` shared by length."""
    if isinstance(gridpoints, bool) or not isinstance(gridpoints, int | np.integer):
        raise MotionError(f"gridpoints = {show(gridpoints)}: expected an integer >= 3")
    if gridpoints < 3:
        raise MotionError(f"gridpoints = {show(gridpoints)}: must be >= 3")
    pieces = path.pieces()
    total = sum(piece.length for piece in pieces)
    grids = []
    for piece in pieces:
        count = max(3, round(gridpoints * piece.length / total))
        grids.append((piece, np.linspace(0.0, piece.length, count)))
    return grids


def _check_static(
    dynamics: PathDynamics, force: np.ndarray, offset: float, rubbing: bool = False
) -> None:
    """Refuse a force limit below the static force anywhere (with the Coulomb friction
    along the path when ``rubbing``): no motion is possible."""
    excess = np.abs(dynamics.static_force) - force
    if np.any(excess > 0.0):
        k, j = np.unravel_index(int(np.argmax(excess)), excess.shape)
        s = float(dynamics.arc_length[k]) + offset
        static = float(dynamics.static_force[k, j])
        friction = " with its Coulomb friction" if rubbing else ""
        raise MotionError(
            f"force_limit = {show(float(force[j]))} N for actuator {LEG_NAMES[j]}: below its "
            f"static force{friction}, |f| = {show(abs(static))} N (f = "
            f"{show(static)} N) at s = {show(s)} m of the path "
            f"(G at {dynamics.position[k].tolist()!r}); no motion is possible"
        )


def _bands(dynamics: PathDynamics, force: np.ndarray, acceleration: np.ndarray, static: np.ndarray):
    """The limits as gains (N, M, 3), of ``s_ddot``, ``s_dot^2`` and ``s_dot``, and bands
    (N, M, 2), with ``static`` (N, 3) the forces at ``s_dot = s_ddot = 0``, N."""
    zero = np.zeros_like(dynamics.viscous_force)
    gains = np.concatenate(
        [
            np.stack(
                [dynamics.force_acceleration, dynamics.force_speed, dynamics.viscous_force], -1
            ),
            np.stack([dynamics.slider_acceleration_gain, dynamics.slider_speed_gain, zero], -1),
        ],
        axis=1,
    )
    c = static
    bands = np.concatenate(
        [
            np.stack([-force - c, force - c], -1),
            np.stack(np.broadcast_arrays(-acceleration, acceleration), -1)
            + np.zeros((len(c), 3, 2)),
        ],
        axis=1,
    )
    return gains, bands


def _row_controls(
    control: np.ndarray, x: np.ndarray, gains: np.ndarray, bands: np.ndarray
) -> np.ndarray:
    """The acceleration ``s_ddot`` of each grid point's row: of the two intervals that
    meet there (both of whose controls meet the limits at that point), the one that
    brings a limit nearest to its bound, so that the table shows the active limit."""
    before = np.concatenate([control[:1], control])  # the interval ending at the point
    after = np.concatenate([control, control[-1:]])  # the interval starting there

    def nearness(u: np.ndarray) -> np.ndarray:
        value = (
            gains[..., 0] * u[:, None]
            + gains[..., 1] * x[:, None]
            + gains[..., 2] * np.sqrt(x)[:, None]
        )
        with np.errstate(invalid="ignore"):  # |f| / F: the band's centre is -c, its half F
            share = np.abs(value - bands.mean(-1)) / (0.5 * (bands[..., 1] - bands[..., 0]))
        return np.max(np.where(np.isfinite(share), share, 0.0), axis=1)

    return np.where(nearness(before) > nearness(after), before, after)


def retime(
    manipulator: Manipulator,
    path: Path | Motion,
    *,
    force_limit: float | Any | None = None,
    speed_limit: float | Any | None = None,
    acceleration_limit: float | Any | None = None,
    gridpoints: int = DEFAULT_GRIDPOINTS,
    engine: str = "compiled",
) -> TableMotion:
    """The time-optimal rest-to-rest motion along ``path`` under the actuators' limits.

    Parameters
    ----------
    manipulator : Manipulator
        The mechanism; the forces are the recursive method's (eqs. 12-17), with the
        actuators' Coulomb and viscous friction (see the module).
    path : Path or Motion
        The geometry (:func:`~upu3.path_from`); a motion is turned into its path.
    force_limit : float or sequence of 3 floats, optional
        ``|f_i| <= F``, N, one for all actuators or one each (A, B, C); default the
        manipulator's ``limits.force`` (``[limits] force`` of its file), required when
        it has none.
    speed_limit : float or sequence of 3 floats, optional
        ``|v32_i| <= V``, m/s (default none).
    acceleration_limit : float or sequence of 3 floats, optional
        ``|gamma32_i| <= A``, m/s^2 (default none).
    gridpoints : int
        Grid points along the path (shared among its smooth pieces by length), >= 3.
    engine : str
        ``"compiled"`` or ``"reference"``, as every solve.

    Returns
    -------
    TableMotion
        Rows ``t, x, y, z, vx, vy, vz, ax, ay, az`` at the grid points; each row's state meets
        every limit (the acceleration is that of the interval the row starts).

    Raises
    ------
    MotionError
        A bad limit (naming it), a force limit below a static force (naming the actuator,
        the static force and where), a path point out of reach or singular, limits that do
        not bound the speed.
    """
    if not isinstance(path, Path):
        path = path_from(path)
    force = limit_vector("force_limit", default_force(manipulator, force_limit), "N", True)
    speed = limit_vector("speed_limit", speed_limit, "m/s")
    acceleration = limit_vector("acceleration_limit", acceleration_limit, "m/s^2")
    rows: list[np.ndarray] = []
    start_time, offset = 0.0, 0.0
    for index, (piece, grid) in enumerate(_grid(path, gridpoints)):
        dynamics = path_dynamics(manipulator, piece, grid, engine=engine)
        _check_static(dynamics, force, offset, bool(np.any(manipulator.coulomb_friction)))
        # At both ends of a piece G is at rest (x = 0): no Coulomb friction there (sign(0)
        # = 0, as the solver has it), only the rigid bodies' force with the acceleration
        # that starts or stops the motion.
        static = dynamics.static_force.copy()
        static[[0, -1]] -= coulomb_along(manipulator, dynamics.slider_rate[[0, -1]])
        gains, bands = _bands(dynamics, force, acceleration, static)
        with np.errstate(divide="ignore"):
            speed_bound = np.min((speed / np.abs(dynamics.slider_rate)) ** 2, axis=1)
        try:
            if np.any(dynamics.viscous_force):
                timing = time_optimal_viscous(dynamics.arc_length, gains, bands, speed_bound)
            else:
                timing = time_optimal(dynamics.arc_length, gains[..., :2], bands, speed_bound)
        except InfeasibleError as error:
            s = float(dynamics.arc_length[error.grid_index]) + offset
            raise MotionError(f"retime at s = {show(s)} m of the path: {error}") from None
        x = timing.squared_speed
        roots = np.sqrt(x)
        if np.any(roots[:-1] + roots[1:] <= 0.0):
            k = int(np.flatnonzero(roots[:-1] + roots[1:] <= 0.0)[0])
            s = float(dynamics.arc_length[k]) + offset
            raise MotionError(
                f"retime at s = {show(s)} m of the path: the limits leave no margin over the "
                "static forces there; no motion is possible"
            )
        times = start_time + np.concatenate(
            [[0.0], np.cumsum(2.0 * np.diff(grid) / (roots[:-1] + roots[1:]))]
        )
        control = _row_controls(timing.acceleration, x, gains, bands)
        samples = piece.evaluate(grid)
        velocity = samples.tangent * roots[:, None]
        accel = samples.curvature * x[:, None] + samples.tangent * control[:, None]
        block = np.column_stack([times, samples.position, velocity, accel])
        # At a sharp corner G is at rest, at one time, at the end of one piece and the
        # start of the next: one row (the stopping one, whose state meets the limits too).
        rows.append(block if index == 0 else block[1:])
        start_time, offset = float(times[-1]), offset + piece.length
    table = np.concatenate(rows)
    return TableMotion(table[:, 0], table[:, 1:4], table[:, 4:7], table[:, 7:10])


def uniform_duration(
    manipulator: Manipulator,
    motion: Motion,
    *,
    force_limit: float | Any | None = None,
    speed_limit: float | Any | None = None,
    acceleration_limit: float | Any | None = None,
    samples: int = DEFAULT_GRIDPOINTS,
    engine: str = "compiled",
) -> float:
    """The shortest duration of ``motion``'s own timing law, scaled uniformly in time
    (``t -> k t``), that meets the limits at ``samples`` times, s.

    Scaling by ``k`` divides the velocities by ``k`` and the accelerations by ``k^2``: with
    ``y = 1 / k^2``, ``f = c + (f_1 - c) y``, ``|v32| = |v32_1| sqrt(y)``, ``|gamma32| =
    |gamma32_1| y``, each limit bounds ``y``; the duration is ``T / sqrt(y_max)``. The
    actuators' Coulomb friction, ``coulomb_i sign(v32_i)``, does not scale (it is part of
    ``c``); their viscous friction ``v = viscous_i v32_1`` scales as the velocities: then
    ``f = c + v z + (f_1 - c - v) z^2``, ``z = sqrt(y)``, and the force limit bounds ``z``
    by the first root of ``f = +-F`` from ``z = 0``. ``force_limit`` defaults to the
    manipulator's ``limits.force``, as :func:`retime`'s."""
    force = limit_vector("force_limit", default_force(manipulator, force_limit), "N", True)
    speed = limit_vector("speed_limit", speed_limit, "m/s")
    acceleration = limit_vector("acceleration_limit", acceleration_limit, "m/s^2")
    times = np.linspace(0.0, motion.duration, samples)
    state = motion.evaluate(times)
    zero = np.zeros_like(state.position)
    rest = inverse_dynamics(
        manipulator, state.position, zero, zero, reactions=False, engine=engine
    ).force
    result = inverse_dynamics(
        manipulator,
        state.position,
        state.velocity,
        state.acceleration,
        reactions=False,
        engine=engine,
    )
    rest = rest + coulomb_along(manipulator, result.slider_velocity)  # unchanged by k
    moving = result.force - rest
    with np.errstate(divide="ignore", invalid="ignore"):
        room = np.where(moving > 0.0, (force - rest) / moving, (-force - rest) / moving)
        room = np.where(moving == 0.0, math.inf, room)
        viscous = np.broadcast_to(np.asarray(manipulator.viscous_friction, dtype=float), (3,))
        if np.any(viscous):
            room = _first_root(moving, viscous * result.slider_velocity, rest, force) ** 2
        bounds = [
            room.min(),
            np.min((speed / np.abs(result.slider_velocity)) ** 2),
            np.min(acceleration / np.abs(result.slider_acceleration)),
        ]
    largest = float(np.nanmin(bounds))
    if not largest > 0.0:
        return math.inf
    return motion.duration / math.sqrt(largest)


def _first_root(moving: np.ndarray, viscous: np.ndarray, rest: np.ndarray, force: np.ndarray):
    """The smallest ``z > 0`` where ``rest + viscous z + (moving - viscous) z^2`` reaches
    ``+-force`` (N each; ``inf`` where it never does), for each sample and actuator."""
    quadratic = moving - viscous
    smallest = np.full(moving.shape, math.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        for bound in (force, -force):
            constant = rest - bound
            root = np.sqrt(viscous**2 - 4.0 * quadratic * constant)  # nan: no real root
            linear = np.where(quadratic == 0.0, -constant / viscous, np.nan)
            for z in (
                (-viscous - root) / (2.0 * quadratic),
                (-viscous + root) / (2.0 * quadratic),
                linear,
            ):
                smallest = np.where((z > 0.0) & (z < smallest), z, smallest)
    return smallest
