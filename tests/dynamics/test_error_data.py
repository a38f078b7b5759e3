"""Errors carry their data: the leg, sample, time, value, limit and parameter at fault,
the same from the compiled kernel's report and from the NumPy reference (issue 25,
item 5)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import upu3
from upu3.simulation import ForceInputError

ENGINES = ("reference", "compiled")


@pytest.fixture(scope="module")
def m():
    return upu3.Manipulator.paper()


def _samples(m, depths):
    """Positions of G straight below the centre at ``depths`` (m), at rest."""
    position = np.array([[0.0, 0.0, z] for z in depths])
    return position, np.zeros_like(position), np.zeros_like(position)


@pytest.mark.parametrize("engine", ENGINES)
def test_an_unreachable_pose_names_its_leg_sample_time_and_slider(m, engine):
    # G at z = 1.6 m: every leg needs lambda32 = |A1A4| - l3 beyond l2 = 1 m; sample 2.
    position, velocity, acceleration = _samples(m, [0.8, 0.9, 1.6, 0.8])
    times = np.array([0.0, 0.5, 1.25, 2.0])
    with pytest.raises(upu3.UnreachablePoseError) as caught:
        upu3.inverse_dynamics(m, position, velocity, acceleration, times=times, engine=engine)
    error = caught.value
    assert (error.parameter, error.leg, error.sample, error.time) == ("position", "A", 2, 1.25)
    leg = np.array([0.0, 0.0, 1.6]) + m.platform_joint_offsets[0] - m.base_joints[0]
    assert error.value == pytest.approx(np.linalg.norm(leg) - m.piston_length, rel=1e-12)
    assert error.limit == m.cylinder_length
    assert f"{error.value!r}" in str(error)  # the message shows the same number


@pytest.mark.parametrize("engine", ENGINES)
def test_a_singular_pose_gives_its_condition_number_and_limit(m, engine):
    # Every pose is "singular" against an error limit of 2 (the gimbal condition, the
    # first checked, is 1 / sin of the leg's angle to its base axis, > 1).
    position, velocity, acceleration = _samples(m, [0.8])
    strict = upu3.ConditionLimits(error=1.0 + 1e-9)
    with pytest.raises(upu3.SingularPoseError) as caught:
        upu3.inverse_dynamics(
            m, position, velocity, acceleration, condition_limits=strict, engine=engine
        )
    error = caught.value
    assert error.parameter == "position" and error.sample == 0 and error.time is None
    assert error.leg in ("A", "B", "C") and error.limit == strict.error
    leg = "ABC".index(error.leg)
    vector = position[0] + m.platform_joint_offsets[leg] - m.base_joints[leg]
    sine = np.linalg.norm(np.cross(vector, m.base_axis_vectors[leg])) / np.linalg.norm(vector)
    assert error.value == pytest.approx(1.0 / sine, rel=1e-9) and error.value > error.limit


@pytest.mark.parametrize("engine", ENGINES)
def test_a_limit_error_gives_the_joint_value_and_its_range(engine):
    m = upu3.Manipulator(limits={"stroke": [0.05, 0.35]})
    position, velocity, acceleration = _samples(m, [0.8, 0.95])
    with pytest.raises(upu3.LimitError) as caught:
        upu3.inverse_dynamics(m, position, velocity, acceleration, times=[0.0, 0.1], engine=engine)
    error = caught.value
    assert error.parameter == "limits.stroke" and error.limit == (0.05, 0.35)
    assert (error.sample, error.time, error.leg) == (1, 0.1, "A")
    expected = upu3.inverse_kinematics(m, position).joint_position[1, 0, 2]
    assert error.value == pytest.approx(expected, rel=1e-12) and error.value > 0.35


def test_an_error_keeps_its_data_through_pickle(m):
    position, velocity, acceleration = _samples(m, [1.6])
    with pytest.raises(upu3.UnreachablePoseError) as caught:
        upu3.inverse_dynamics(m, position, velocity, acceleration, engine="reference")
    back = pickle.loads(pickle.dumps(caught.value))
    assert str(back) == str(caught.value)
    assert (back.leg, back.sample, back.value) == (caught.value.leg, 0, caught.value.value)
    assert upu3.Upu3Error("plain").leg is None  # every error has the attributes


def test_no_private_exception_leaves_simulate(m):
    with pytest.raises(upu3.MotionError) as caught:
        upu3.simulate(m, lambda t: [0.0, np.nan, 0.0], t_span=(0.0, 0.1))
    error = caught.value
    assert type(error) is ForceInputError and not type(error).__name__.startswith("_")
    assert (error.parameter, error.leg, error.time) == ("forces", "B", 0.0)
    assert np.isnan(error.value)


def test_the_documented_classes_are_exported():
    import upu3.analysis.fit
    import upu3.kinematics

    for name, home in (
        ("ForceTable", upu3.simulation), ("JointReactions", upu3.dynamics),
        ("Configuration", upu3.kinematics), ("ExampleError", upu3.analysis.fit),
        ("ForceInputError", upu3.simulation),
    ):  # fmt: skip
        assert getattr(upu3, name) is getattr(home, name) and name in upu3.__all__


def test_simulate_takes_its_span_from_the_times(m):
    weight = upu3.inverse_dynamics(m, m.central_position, np.zeros(3), np.zeros(3)).force[0]
    times = np.linspace(0.0, 0.01, 3)
    result = upu3.simulate(m, lambda t: weight, times=times)  # no t_span needed
    spanned = upu3.simulate(m, lambda t: weight, t_span=(0.0, 0.01), times=times)
    np.testing.assert_array_equal(result.time, times)
    np.testing.assert_array_equal(result.position, spanned.position)
    with pytest.raises(upu3.MotionError, match="t_span: required"):
        upu3.simulate(m, lambda t: weight)


def test_a_paper_motion_refuses_times_beyond_its_end(m):
    motion = upu3.paper_motion("combined", m)  # 3 s
    with pytest.raises(upu3.MotionError, match=r"t = 4.999 s is outside the motion"):
        motion.evaluate(4.999)
    # asked for, eq. (4) goes on past the end (the cosine's next half period)
    beyond = motion.evaluate([4.999], extrapolate=True)
    omega = np.pi / motion.duration
    expected = np.array(motion.start) + (1.0 - np.cos(omega * 4.999)) * motion.direction
    np.testing.assert_allclose(beyond.position[0], expected, rtol=1e-15)
    assert motion.evaluate(3.0 + 1e-12).time[0] == 3.0  # a rounding past the end is the end
