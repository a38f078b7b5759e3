"""Forward kinematics (issue 12, item 2): the platform position from the sliders, both
assembly modes, the Jacobians both ways, and ``upu3 fk``."""

from __future__ import annotations

import dataclasses
import json
import re

import numpy as np
import pytest
from conftest import (
    DESIGNER_TOML,
    LIMITED_DESIGNER_TOML,
    config_file,
    one_line_error,
    run,
    write_file,
)

import upu3
from upu3.analysis.sampling import random_manipulator, random_workspace_motion
from upu3.conditioning import ConditionLimits, actuation_condition
from upu3.errors import (
    LimitError,
    LimitWarning,
    MotionError,
    NearSingularWarning,
    SingularPoseError,
    UnreachablePoseError,
)
from upu3.motion.base import uniform_times


def _workspace_positions(rng, manipulator, motions=5, samples=41):
    """Positions of G along random motions anywhere in the regular workspace; (N, 3) m."""
    positions = []
    for _ in range(motions):
        motion = random_workspace_motion(rng, manipulator)
        positions.append(motion.evaluate(uniform_times(motion.duration, samples)).position)
    return np.concatenate(positions)


def _hand_sliders(m, position):
    """lambda32 = |G + (A4 - G) - A1| - l3 (eq. 1), straight from the joint points."""
    legs = position[:, None, :] + m.platform_joint_offsets - m.base_joints
    return np.linalg.norm(legs, axis=-1) - m.piston_length


@pytest.mark.parametrize("base_axis", ["vertical", "tangent", "random"])
def test_forward_after_inverse_is_the_identity_over_the_workspace(rng, base_axis):
    manipulators = [upu3.Manipulator.paper()] if base_axis == "vertical" else []
    manipulators += [random_manipulator(rng, base_axis) for _ in range(4)]
    for m in manipulators:
        position = _workspace_positions(rng, m)
        sliders = upu3.inverse_kinematics(m, position).slider_position
        back = upu3.forward_kinematics(m, sliders)
        assert back.shape == position.shape
        assert np.max(np.abs(back - position)) <= 1e-12, np.max(np.abs(back - position))
        # A Model works as the Manipulator does, to the bit.
        assert upu3.forward_kinematics(m.model, sliders).tobytes() == back.tobytes()


def test_central_configuration_by_hand(paper_manipulator):
    """Equal sliders l1 = h / sin(beta) - l3 put G on the axis at depth h (eq. 1);
    above the base, at height h."""
    m = paper_manipulator
    sliders = np.full((1, 3), m.initial_slider)
    np.testing.assert_allclose(upu3.forward_kinematics(m, sliders), [[0, 0, 0.8]], atol=1e-15)
    np.testing.assert_allclose(
        upu3.forward_kinematics(m, sliders, assembly="above"), [[0, 0, -0.8]], atol=1e-15
    )


def test_equal_sliders_on_the_vertical_axis_by_hand(paper_manipulator):
    """On x = y = 0 every leg has the same horizontal reach rho = |(A4 - G) - A1| in plan,
    so equal sliders lambda put G at depth sqrt((lambda + l3)^2 - rho^2)."""
    m = paper_manipulator
    rho = np.hypot(m.base_radius - m.platform_radius * np.cos(np.pi / 6), 0.1)  # r sin(nu)
    lam = np.array([0.05, 0.2, 0.5, 0.9])
    depth = np.sqrt((lam + m.piston_length) ** 2 - rho**2)
    below = upu3.forward_kinematics(m, np.repeat(lam[:, None], 3, axis=1))
    np.testing.assert_allclose(below[:, :2], 0.0, atol=1e-15)
    np.testing.assert_allclose(below[:, 2], depth, rtol=1e-14)


def test_above_mirrors_below_in_the_base_plane(rng):
    """The "above" mode is the mirror image of "below" in the base plane z0 = 0 (the base
    joints and the platform offsets lie in planes normal to z0), checked by hand: the
    same x, y, the opposite z < 0, and each leg still of length lambda32 + l3."""
    for m in [upu3.Manipulator.paper(), random_manipulator(rng), random_manipulator(rng)]:
        position = _workspace_positions(rng, m, motions=3)
        sliders = _hand_sliders(m, position)
        below = upu3.forward_kinematics(m, sliders, assembly="below")
        above = upu3.forward_kinematics(m, sliders, assembly="above")
        assert np.all(below[:, 2] > 0) and np.all(above[:, 2] < 0)
        np.testing.assert_allclose(above[:, :2], below[:, :2], rtol=0, atol=1e-15)
        np.testing.assert_allclose(above[:, 2], -below[:, 2], rtol=0, atol=1e-15)
        np.testing.assert_allclose(_hand_sliders(m, above), sliders, rtol=0, atol=1e-12)


def test_one_sample_is_a_batch_of_one(paper_manipulator):
    m = paper_manipulator
    sliders = np.array([[0.3, 0.32, 0.35], [0.2, 0.25, 0.3]])
    batch = upu3.forward_kinematics(m, sliders)
    single = upu3.forward_kinematics(m, sliders[1])
    assert single.shape == (1, 3)
    assert single.tobytes() == upu3.forward_kinematics(m, sliders[1:]).tobytes()
    np.testing.assert_allclose(single[0], batch[1], rtol=0, atol=1e-15)


def test_unreachable_sliders_name_the_sample_and_why(paper_manipulator):
    m = paper_manipulator
    good = [0.3, 0.3, 0.3]
    cases = (
        ([0.3, -0.01, 0.3], r"sliders\[2\] = \[0.3, -0.01, 0.3\]: leg B .* below 0"),
        ([0.3, 0.3, 1.2], r"sliders\[2\] = \[0.3, 0.3, 1.2\]: leg C .* above cylinder_length"),
        ([0.0, 0.95, 0.0], r"sliders\[2\] = \[0.0, 0.95, 0.0\]: no platform position .* meet"),
    )
    for bad, pattern in cases:
        with pytest.raises(UnreachablePoseError, match=pattern) as caught:
            upu3.forward_kinematics(m, [good, good, bad])
        assert "\n" not in str(caught.value) and "np." not in str(caught.value)
    with pytest.raises(MotionError, match="assembly = 'up': must be one of below, above"):
        upu3.forward_kinematics(m, good, assembly="up")
    with pytest.raises(MotionError, match=r"sliders\[0, 1\] = nan: must be finite"):
        upu3.forward_kinematics(m, [0.3, np.nan, 0.3])


def test_jacobian_against_central_differences_both_ways(rng):
    step = 1e-6
    for m in [upu3.Manipulator.paper(), random_manipulator(rng, "random")]:
        position = _workspace_positions(rng, m, motions=2, samples=7)
        jacobian = upu3.kinematic_jacobian(m, position)
        sliders = _hand_sliders(m, position)
        for k in range(3):
            shift = np.zeros(3)
            shift[k] = step
            # d lambda / d G_k: the inverse kinematics, differentiated (column k)
            numeric = (_hand_sliders(m, position + shift) - _hand_sliders(m, position - shift)) / (
                2 * step
            )
            np.testing.assert_allclose(
                jacobian.d_slider_d_position[:, :, k], numeric, rtol=0, atol=1e-8
            )
            # d G / d lambda_k: the forward kinematics, differentiated (column k)
            numeric = (
                upu3.forward_kinematics(m, sliders + shift)
                - upu3.forward_kinematics(m, sliders - shift)
            ) / (2 * step)
            np.testing.assert_allclose(
                jacobian.d_position_d_slider[:, :, k], numeric, rtol=0, atol=1e-7
            )
        identity = np.broadcast_to(np.eye(3), jacobian.d_slider_d_position.shape)
        np.testing.assert_allclose(
            jacobian.d_slider_d_position @ jacobian.d_position_d_slider, identity, atol=1e-12
        )
        np.testing.assert_allclose(
            jacobian.d_position_d_slider @ jacobian.d_slider_d_position, identity, atol=1e-12
        )
        # The slider velocities of inverse kinematics, eqs. (5)-(7): v32 = (d lambda / d G) v.
        velocity = rng.normal(size=position.shape)
        kinematics = upu3.solve_kinematics(m, position, velocity, np.zeros_like(position))
        np.testing.assert_allclose(
            np.einsum("nij,nj->ni", jacobian.d_slider_d_position, velocity),
            kinematics.joint_velocity[..., 2],
            atol=1e-12,
        )


def test_jacobian_condition_uses_the_library_limits(paper_manipulator):
    """Near the base plane the legs are nearly coplanar: the condition number of the
    actuation matrix grows, and the ConditionLimits warn and refuse as everywhere."""
    m = paper_manipulator
    near = np.array([[0.0, 0.0, 1e-4]])
    loose = ConditionLimits(warning=1e6, error=1e10)
    position = np.array([[0.0, 0.0, 0.8], [0.1, 0.05, 0.6], [0.0, 0.0, 1e-4]])
    legs = upu3.inverse_kinematics(m, position[:2]).leg_vector
    # The one test of conditioning.py: the condition number inverse kinematics checks.
    expected = actuation_condition(legs / np.linalg.norm(legs, axis=-1, keepdims=True))
    with pytest.warns(NearSingularWarning):
        condition = upu3.kinematic_jacobian(m, position).condition
    np.testing.assert_allclose(condition[:2], expected, rtol=1e-14)
    assert condition[2] > 1e3
    with pytest.warns(NearSingularWarning, match=r"parallel singularity") as said:
        upu3.kinematic_jacobian(m, near)
    assert said[0].message.detail.startswith("position[0] = [0.0, 0.0, 0.0001]: the legs'")
    assert said[0].message.position.tolist() == [0.0, 0.0, 0.0001]
    with pytest.raises(SingularPoseError, match=r"nearly coplanar .* limit 1e\+03\)"):
        upu3.kinematic_jacobian(m, near, condition_limits=ConditionLimits(error=1000.0))
    with pytest.raises(SingularPoseError, match=r"coplanar \(parallel singularity"):
        upu3.kinematic_jacobian(m, [0.0, 0.0, 0.0])
    short = upu3.Manipulator.from_mapping({"geometry": {"piston_length": 0.3}})
    sliders = _hand_sliders(short, near)  # a short piston reaches the base plane
    np.testing.assert_allclose(
        upu3.forward_kinematics(short, sliders, condition_limits=loose), near, atol=1e-11
    )
    with pytest.warns(NearSingularWarning, match=r"assembly modes nearly meet") as said:
        upu3.forward_kinematics(short, sliders)
    assert re.match(r"sliders\[0\] = .* nearly coplanar", said[0].message.detail)
    with pytest.raises(SingularPoseError, match=r"sliders\[0\] = .* limit 1e\+03\)"):
        upu3.forward_kinematics(short, sliders, condition_limits=ConditionLimits(error=1000.0))


# --- the command line -------------------------------------------------------------------


def test_fk_command_prints_full_precision_csv(capsys, paper_manipulator):
    m = paper_manipulator
    position = np.array([[0.03, -0.02, 0.71]])
    sliders = upu3.inverse_kinematics(m, position).slider_position[0]
    text = ",".join(repr(float(v)) for v in sliders)
    status, out, err = run(capsys, "fk", "--sliders", text)
    assert status == 0 and err == ""
    header, row, *rest = out.splitlines()
    assert header == "x,y,z" and rest == []
    expected = upu3.forward_kinematics(m, sliders)[0]
    assert row == ",".join(repr(float(v)) for v in expected)  # repr: every bit kept
    assert np.max(np.abs(np.array([float(v) for v in row.split(",")]) - position[0])) <= 1e-12


def test_fk_command_json_assembly_and_model_options(capsys, tmp_path):
    config = tmp_path / "designer.toml"
    config.write_text("[geometry]\nbase_radius = 0.4\nplatform_radius = 0.15\nheight = 0.6\n")
    m = upu3.Manipulator.from_toml(config)
    sliders = [m.initial_slider] * 3
    text = ",".join(repr(v) for v in sliders)
    argv = ["fk", "--sliders", text, "--config", str(config), "--base-axis", "tangent"]
    status, out, err = run(capsys, *argv, "--assembly", "above", "--format", "json")
    assert status == 0, err
    document = json.loads(out)
    assert document["units"] == {"x": "m", "y": "m", "z": "m"}
    assert document["meta"]["assembly"] == "above" and document["meta"]["sliders"] == sliders
    assert document["meta"]["manipulator"]["joints"]["base_axis"] == "tangent"
    point = [document["columns"][axis][0] for axis in "xyz"]
    np.testing.assert_allclose(point, [0.0, 0.0, -0.6], atol=1e-15)


def test_fk_command_errors_are_one_line(capsys):
    status, out, err = run(capsys, "fk", "--sliders", "-0.1,0.3,0.3")  # no '=' needed
    one_line_error(status, out, err)
    assert "sliders[0] = [-0.1, 0.3, 0.3]: leg A slider position lambda32 = -0.1 m" in err
    status, out, err = run(capsys, "fk", "--sliders", "0,0.95,0")
    one_line_error(status, out, err)
    assert "no platform position has these leg lengths" in err
    for argv, words in (
        (["--sliders", "0.3,0.3"], "--sliders '0.3,0.3': expected 3 comma-separated numbers"),
        (["--sliders", "0.3,x,0.3"], "'x' is not a number"),
        (["--sliders", "0.3,0.3,0.3", "--assembly", "up"], "invalid choice: 'up'"),
        ([], "the following arguments are required: --sliders"),
    ):
        status, out, err = run(capsys, "fk", *argv)
        one_line_error(status, out, err)
        assert words in err, err


def test_fk_checks_the_joint_angle_limits_as_solve_does(capsys, tmp_path):
    """Sliders within the stroke whose pose has a universal-joint angle beyond [limits]:
    forward kinematics refuses it (the sample, the leg, the value and the limit), as
    inverse kinematics with the limits check refuses that very pose; --allow-limits warns."""
    import warnings

    from upu3.kinematics.limits import check_joint_limits

    config = write_file(tmp_path, "mine.toml", LIMITED_DESIGNER_TOML)
    m = upu3.Manipulator.from_toml(config)
    central = upu3.inverse_kinematics(m, m.central_position).slider_position[0]
    sliders = np.array([central, [0.4, 0.4, 0.02]])
    with pytest.raises(LimitError) as caught:
        upu3.forward_kinematics(m, sliders)
    message = str(caught.value)
    assert message.startswith(
        "sliders[1] = [0.4, 0.4, 0.02]: leg A universal-joint angle phi10 = -54.4"
    ), message
    assert "deg is beyond the limit min = -40.0 deg (limits.phi10_deg = [-40.0, 40.0])" in message
    with pytest.warns(LimitWarning, match=r"; 1 sample\(s\) beyond the joint limits"):
        position = upu3.forward_kinematics(m, sliders, allow_limits=True)
    # The pose is the geometry's (inverse kinematics gives the sliders back), and the
    # check of every solve refuses it for the same leg and angle.
    joints = upu3.inverse_kinematics(m, position).joint_position
    np.testing.assert_allclose(joints[..., 2], sliders, rtol=0, atol=1e-12)
    assert np.degrees(joints[1, 0, 0]) < -40.0
    with pytest.raises(LimitError, match=r"leg A at sample 1: universal-joint angle phi10"):
        check_joint_limits(m.limits, joints)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the central pose is within every limit
        upu3.forward_kinematics(m, central)
    status, out, err = run(capsys, "fk", "--config", config, "--sliders", "0.4,0.4,0.02")
    one_line_error(status, out, err)
    assert "leg A universal-joint angle phi10 = -54.4" in err
    status, out, err = run(
        capsys, "fk", "--config", config, "--sliders", "0.4,0.4,0.02", "--allow-limits"
    )
    assert status == 0 and err.startswith("upu3: warning: sliders[0] = [0.4, 0.4, 0.02]: leg A")
    with pytest.warns(LimitWarning):
        alone = upu3.forward_kinematics(m, sliders[1], allow_limits=True)
    assert out == "x,y,z\n" + ",".join(repr(float(v)) for v in alone[0]) + "\n"


# --- forward kinematics honours [limits] stroke -------------------------------------------


def test_forward_kinematics_refuses_sliders_beyond_the_stroke_limits():
    import warnings

    m = dataclasses.replace(upu3.Manipulator.paper(), limits={"stroke": [0.1, 0.9]})
    # Sliders of known poses (inverse kinematics): two within [0.1, 0.9] m, then one with
    # leg C at 0.917 m and one with every leg at 0.0955 m.
    poses = [[0.0, 0.0, 0.8], [0.05, 0.02, 0.8], [0.25, 0.1, 1.35], [0.0, 0.0, 0.54]]
    sliders = upu3.inverse_kinematics(m.model, poses).slider_position
    inside = sliders[:2]
    with pytest.raises(upu3.LimitError) as caught:
        upu3.forward_kinematics(m, sliders)
    assert str(caught.value) == (
        f"sliders[2] = {sliders[2].tolist()}: leg C slider position lambda32 = "
        f"{float(sliders[2, 2])!r} m is beyond the stroke limit max = 0.9 m "
        "(limits.stroke = [0.1, 0.9])"
    )
    with pytest.warns(upu3.LimitWarning) as said:
        position = upu3.forward_kinematics(m, sliders, allow_limits=True)
    assert len(said) == 1
    assert str(said[0].message).endswith("; 2 sample(s) beyond the joint limits (allowed)")
    # Allowed, the poses are the geometry's: inverse kinematics gives the sliders back.
    np.testing.assert_allclose(position, poses, rtol=0, atol=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # within the limits: no warning
        upu3.forward_kinematics(m, inside)
    # The cylinder is still the physical reach, whatever is allowed.
    with pytest.raises(upu3.UnreachablePoseError, match="leg C .* above cylinder_length"):
        upu3.forward_kinematics(m, [0.3, 0.3, 1.05], allow_limits=True)


def test_fk_command_honours_the_file_stroke(capsys, tmp_path):
    config = config_file(capsys, tmp_path / "narrow.toml", stroke=(0.1, 0.9))
    args = ("fk", "--config", config, "--sliders", "0.3,0.3,0.05")
    status, out, err = run(capsys, *args)
    assert status != 0 and out == "" and len(err.splitlines()) == 1
    assert err.startswith("upu3: error: sliders[0] = [0.3, 0.3, 0.05]: leg C slider position")
    assert "beyond the stroke limit min = 0.1 m (limits.stroke = [0.1, 0.9])" in err
    status, out, err = run(capsys, *args, "--allow-limits")
    assert status == 0 and err.startswith("upu3: warning: sliders[0] = [0.3, 0.3, 0.05]")
    m = upu3.Manipulator.from_toml(config)
    expected = upu3.forward_kinematics(m, [0.3, 0.3, 0.05], allow_limits=True)
    assert out == "x,y,z\n" + ",".join(repr(float(v)) for v in expected[0]) + "\n"
    # The designer's geometry with a stroke of its own: the file's key is named too.
    stroke = DESIGNER_TOML + "[limits]\nstroke = [0.12, 0.6]\n"
    designer = write_file(tmp_path, "lim.toml", stroke)
    status, out, err = run(capsys, "fk", "--config", designer, "--sliders", "0.05,0.05,0.05")
    assert "limits.stroke" in err
