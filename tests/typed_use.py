"""Every public function used as the documentation shows it; type-checked by mypy --strict
in tests/test_mypy.py (never run: it only has to type-check)."""

from __future__ import annotations

import numpy as np

import upu3


def kinematics_and_dynamics() -> None:
    m = upu3.Manipulator.paper()
    limits: upu3.Limits = m.limits  # a Limits at run time, typed so
    stroke = limits.stroke
    again = upu3.Manipulator.from_mapping(m.to_dict())
    own = upu3.Manipulator(cylinder_length=0.8, limits={"stroke": [0.05, 0.75]})
    high: float = own.limits.stroke[1] if own.limits.stroke else 0.0
    motion = upu3.paper_motion("combined", again, duration=3.0)
    times = upu3.uniform_times(motion.duration, 301)
    samples = motion.evaluate(times)
    result = upu3.solve_motion(m, motion, times, method="lagrange", engine="reference")
    peak: float = float(np.abs(result.force).max())
    for piece in upu3.solve_motion_chunks(m, motion, times, chunk=100):
        piece.force.sum()
    direct = upu3.inverse_dynamics(
        m,
        [[0.0, 0.0, 0.8]],  # lists are accepted, as documented
        [[0.0, 0.0, 0.0]],
        [[0.0, 0.0, 0.0]],
        times=[0.0],
        reactions=False,
        condition_limits=upu3.ConditionLimits(warning=1e3, error=1e6),
    )
    for chunk in upu3.inverse_dynamics_chunks(
        m, samples.position, samples.velocity, samples.acceleration, times=times, chunk=50
    ):
        chunk.force.max()
    solver = upu3.Solver(m, method="recursive")
    f: np.ndarray = solver.forces(samples.position[0], samples.velocity[0], samples.acceleration[0])
    full = solver.solve(samples.position, samples.velocity, samples.acceleration, times=times)
    configuration = upu3.inverse_kinematics(m, samples.position, times)
    kinematics = upu3.solve_kinematics(
        m, samples.position, samples.velocity, samples.acceleration, times
    )
    sliders = configuration.joint_position[:, :, 2]
    position = upu3.forward_kinematics(m, sliders, assembly="below")
    jacobian = upu3.kinematic_jacobian(m, position)
    points = upu3.mechanism_points(m, configuration.joint_position)
    report = upu3.mobility(m, samples.position, times)
    fit = upu3.fit_example("vertical", [m], within_joint_limits=True)
    space = upu3.workspace(m, 12, condition_limits=upu3.ConditionLimits(warning=1e3))
    stiff = upu3.stiffness(m, samples.position[:3], times=times[:3])
    envelope = upu3.operating_envelope(result, m)
    print(stroke, high, peak, direct, f, full, kinematics, jacobian, points, report, fit, space)
    print(stiff, envelope, result.summary(), result[10:20], result.to_dict())
    rows: list[dict[str, float]] = list(result)  # one mapping a sample: pd.DataFrame(result)
    print(rows, list(space), lists_where_arrays_are_documented(m, solver))


def lists_where_arrays_are_documented(m: upu3.Manipulator, solver: upu3.Solver) -> object:
    """Every array input given as (nested) lists, as the docs allow ("array_like"); the
    attributes read as what they hold at run time."""
    pose, still, times = [0.0, 0.0, 0.8], [0.0, 0.0, 0.0], [0.0, 0.5]
    poses, stills = [pose, pose], [still, still]
    f: np.ndarray = solver.forces(pose, still, still)
    full = solver.solve(poses, stills, stills, times=times)
    position = upu3.forward_kinematics(m, [[0.3, 0.3, 0.3]], assembly="below")
    configuration = upu3.inverse_kinematics(m, poses, times, yaw=[0.0, 0.1], axis=[0, 0, 1])
    kinematics = upu3.solve_kinematics(
        m, poses, stills, stills, times, yaw=([0.0, 0.1], [0.0, 0.0], [0.0, 0.0])
    )
    jacobian = upu3.kinematic_jacobian(m, pose)
    points = upu3.mechanism_points(m, [[[0.0, 0.0, 0.3]] * 3])
    report = upu3.mobility(m, poses, times)
    y, _ = upu3.regressor(m, poses, stills, stills)
    stiff = upu3.stiffness(m, poses, stills, stills, [[0.0, 0.0, 10.0]] * 2, times=times)
    found = upu3.identify(m, times, [[1.0, 2.0, 3.0]] * 2, positions=poses)
    samples = upu3.paper_motion("vertical", m).evaluate([0.0, 1.5])
    simulated = upu3.simulate(
        m, lambda t: [0.0, 0.0, 0.0], (0.0, 0.05), initial_state={"position": pose}, times=[0, 0.05]
    )
    com: float = m.cylinder_com + m.piston_com  # None given: held as the middle of the body
    moments: tuple[float, float, float] = m.platform_inertia  # None given: a disc's
    own = upu3.Manipulator(cylinder_inertia=[0.05, 0.4, 0.4], viscous_friction=[1.0, 2.0, 3.0])
    legs: tuple[float, float, float] = own.cylinder_inertia
    return (f, full, position, configuration, kinematics, jacobian, points, report, y, stiff,
            found, samples, simulated, com, moments, legs)  # fmt: skip


def simulation_and_identification() -> None:
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("vertical", m)
    times = np.linspace(0.0, 1.0, 11)
    result = upu3.solve_motion(m, motion, times)
    table = upu3.ForceTable(times, result.force)
    simulated = upu3.simulate(m, table, (0.0, 1.0), times=times)
    controlled = upu3.simulate_control(m, motion, rate=1000.0)
    theta, names = upu3.parameters(m)
    y, columns = upu3.regressor(
        m, result.position, result.velocity, result.acceleration, method="recursive"
    )
    base = upu3.base_parameters(m, samples=30)
    exciting = upu3.exciting_trajectory(m, duration=2.0)
    found = upu3.identify(m, times, result.force, positions=result.position)
    path = upu3.path_from(motion)
    timed = upu3.retime(m, path, force_limit=500.0)
    loaded = upu3.load_trajectory("trajectory.csv", m)
    mapped = upu3.trajectory_from_mapping({"type": "waypoints"}, m)
    print(simulated, controlled, theta, names, y, columns, base, exciting, found, timed)
    print(loaded, mapped)


if __name__ == "__main__":
    rows = upu3.sweep("spec.toml", out="sweep", workers=2)
    print(rows)
