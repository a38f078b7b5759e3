"""Joint limits (issue #12, item 3): the sliders' stroke and the universal joints' angle
ranges, in the model and its TOML file, checked by every solve (NumPy reference, compiled
kernel, Solver, chunks), refused at the first violation or warned about when allowed."""

from __future__ import annotations

import dataclasses
import math
import re
import warnings

import numpy as np
import pytest
from conftest import assert_same_reaction, config_file, one_line_error, run

import upu3
from upu3.errors import LimitError, LimitWarning
from upu3.model.limits import Limits

METHODS = ("recursive", "lagrange")
PAPER = upu3.Manipulator.paper()


# ------------------------------------------------------------------ hand calculations
def hand_joints(m: upu3.Manipulator, position: np.ndarray) -> np.ndarray:
    """``(phi10, phi21, lambda32)`` of each leg at one pose G (3,), for vertical base axes,
    from the geometry alone (docs/theory.md#frames-and-geometry): lambda32 = |A1A4| - l3;
    phi10 the turn about z1 = -z0 of the leg's horizontal projection from the central one;
    beta + phi21 the leg's angle below the horizontal (z0 down). Shape (3, 3), rad and m."""
    joints = np.empty((3, 3))
    for leg in range(3):
        alpha = 2.0 * math.pi / 3.0 * (0, 1, -1)[leg]
        nu = math.radians(m.twist_deg)
        a1 = m.base_radius * np.array([math.cos(alpha), math.sin(alpha), 0.0])
        offset = m.platform_radius * np.array([math.cos(alpha + nu), math.sin(alpha + nu), 0.0])
        central = np.array([0.0, 0.0, m.height]) + offset - a1
        leg_vector = position + offset - a1
        h0 = central * [1, 1, 0]
        h = leg_vector * [1, 1, 0]
        z1 = np.array([0.0, 0.0, -1.0])
        phi10 = math.atan2(np.cross(h0, h) @ z1, h0 @ h)
        beta = math.atan2(m.height, np.linalg.norm(h0))  # eq. (1)
        phi21 = math.atan2(leg_vector[2], np.linalg.norm(h)) - beta
        joints[leg] = (phi10, phi21, np.linalg.norm(leg_vector) - m.piston_length)
    return joints


def vertical_slider(m: upu3.Manipulator, t: float) -> float:
    """lambda32 of every leg along the paper's vertical example at time t (s), by hand:
    G rises by z* (1 - cos(pi t / 3)), eq. (4), z* = 0.15 m."""
    horizontal = math.hypot(
        m.base_radius - m.platform_radius * math.cos(math.radians(m.twist_deg)),
        m.platform_radius * math.sin(math.radians(m.twist_deg)),
    )
    depth = m.height - 0.15 * (1.0 - math.cos(math.pi * t / 3.0))
    return math.hypot(horizontal, depth) - m.piston_length


@pytest.fixture(params=upu3.ENGINES)
def engine(request):
    """Each engine in turn: the compiled kernel and the NumPy reference."""
    return request.param


def _number_after(text: str, name: str) -> float:
    return float(re.search(rf"{name} = (-?[0-9.e+-]+)", text).group(1))


# ------------------------------------------------------------------ the stroke
def _stroke_manipulator() -> tuple[upu3.Manipulator, float]:
    low = vertical_slider(PAPER, 2.05)  # the sliders pass below it between 2.0 and 2.1 s
    return upu3.Manipulator(limits={"stroke": [low, 0.95]}), low


TIMES = np.linspace(0.0, 3.0, 31)


@pytest.mark.parametrize("method", METHODS)
def test_stroke_violation_names_leg_time_value_and_limit(method, engine):
    m, low = _stroke_manipulator()
    motion = upu3.paper_motion("vertical", m)
    with pytest.raises(LimitError) as caught:
        upu3.solve_motion(m, motion, TIMES, method=method, engine=engine)
    text = str(caught.value)
    assert text.startswith("leg A at t = 2.1 s (sample 21): slider position lambda32 = ")
    assert _number_after(text, "lambda32") == pytest.approx(vertical_slider(PAPER, 2.1), abs=1e-11)
    assert _number_after(text, "min") == pytest.approx(low, abs=1e-11)
    assert "beyond the stroke limit min = " in text and " m (limits.stroke = [" in text
    assert "np.float64" not in text and "\n" not in text


@pytest.mark.parametrize("method", METHODS)
def test_chunks_name_the_sample_in_the_whole_run(method, engine):
    m, _ = _stroke_manipulator()
    motion = upu3.paper_motion("vertical", m)
    pieces = upu3.solve_motion_chunks(m, motion, TIMES, method=method, engine=engine, chunk=4)
    taken = []
    with pytest.raises(LimitError, match=r"^leg A at t = 2\.1 s \(sample 21\): "):
        for piece in pieces:
            taken.append(piece)
    assert len(taken) == 5  # samples 0-19; the piece of samples 20-23 is refused
    samples = motion.evaluate(TIMES)
    with pytest.raises(LimitError, match=r"^leg A at sample 21: slider position"):
        upu3.inverse_dynamics(m, samples.position, samples.velocity, samples.acceleration,
                              method=method, engine=engine, chunk=5)  # fmt: skip


@pytest.mark.parametrize("method", METHODS)
def test_solver_refuses_and_allows_as_inverse_dynamics(method):
    m, _ = _stroke_manipulator()
    samples = upu3.paper_motion("vertical", m).evaluate(TIMES)
    p, v, a = samples.position, samples.velocity, samples.acceleration
    solver = upu3.Solver(m, method=method)
    with pytest.raises(LimitError, match=r"^leg A at sample 21: slider position lambda32"):
        solver.forces(p, v, a)
    with pytest.raises(LimitError, match=r"^leg A at t = 2\.1 s \(sample 21\): "):
        solver.solve(p, v, a, times=TIMES)
    with pytest.raises(LimitError, match=r"^leg A at sample 0: slider position lambda32"):
        solver.forces(p[25], v[25], a[25], out=np.empty(3))  # the control-loop call
    allowing = upu3.Solver(m, method=method, allow_limits=True)
    with pytest.warns(LimitWarning, match=r"sample 21: .*; 10 sample\(s\) beyond the joint"):
        force = allowing.forces(p, v, a)
    # Allowed, the forces are those of the manipulator without limits.
    np.testing.assert_array_equal(force, upu3.Solver(PAPER, method=method).forces(p, v, a))
    with pytest.warns(LimitWarning):
        allowing.forces(p[25], v[25], a[25], out=np.empty(3))


@pytest.mark.parametrize("method", METHODS)
def test_allow_limits_warns_once_with_the_count(method, engine):
    m, _ = _stroke_manipulator()
    motion = upu3.paper_motion("vertical", m)
    for chunk in (None, 4):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = upu3.solve_motion(
                m, motion, TIMES, method=method, engine=engine, chunk=chunk, allow_limits=True
            )
        limit_warnings = [w for w in caught if issubclass(w.category, LimitWarning)]
        assert len(limit_warnings) == 1, [str(w.message) for w in caught]
        text = str(limit_warnings[0].message)
        assert text.startswith("leg A at t = 2.1 s (sample 21): slider position")
        assert text.endswith("; 10 sample(s) beyond the joint limits (allowed)")
        reference = upu3.solve_motion(PAPER, motion, TIMES, method=method, engine=engine)
        # Bit for bit, but for the NumPy 1 Lagrange code's batch-size last bits (chunk=4).
        assert_same_reaction(result.force, reference.force, "force", method)


# ------------------------------------------------------------------ the angles
POSE = np.array([0.06, -0.03, 0.72])


@pytest.mark.parametrize("joint, name", [(0, "phi10"), (1, "phi21")])
@pytest.mark.parametrize("method", METHODS)
def test_angle_violations_name_leg_value_and_limit(method, joint, name, engine):
    hand = np.degrees(hand_joints(PAPER, POSE)[:, joint])
    assert np.all(np.abs(hand) > 0.5)  # the pose turns every joint
    for leg in range(3):
        for side in ("max", "min"):
            # A range that leg `leg` alone leaves, on `side`.
            if side == "max":
                low, high = -179.0, hand[leg] - 1e-6
                if np.any(np.delete(hand, leg) > high):
                    continue
            else:
                low, high = hand[leg] + 1e-6, 179.0
                if np.any(np.delete(hand, leg) < low):
                    continue
            m = upu3.Manipulator(limits={f"{name}_deg": (low, high)})
            zero = np.zeros((1, 3))
            with pytest.raises(LimitError) as caught:
                upu3.inverse_dynamics(
                    m, POSE[None], zero, zero, method=method, engine=engine, times=[1.25]
                )
            text = str(caught.value)
            leg_name = "ABC"[leg]
            assert text.startswith(
                f"leg {leg_name} at t = 1.25 s (sample 0): universal-joint angle {name} = "
            ), text
            assert _number_after(text, name) == pytest.approx(hand[leg], abs=1e-9)
            assert f" deg is beyond the limit {side} = " in text
            assert f"(limits.{name}_deg = [" in text
            # Solver.forces, single sample, says the same about sample 0.
            with pytest.raises(LimitError) as single:
                upu3.Solver(m, method=method, engine=engine).forces(
                    POSE, np.zeros(3), np.zeros(3), out=np.empty(3)
                )
            assert str(single.value) == text.replace("t = 1.25 s (sample 0)", "sample 0")


def test_the_hand_joints_are_the_library_joints():
    """The hand calculation used above is the library's reading of eq. (2) (checked on
    inverse_kinematics, so that the angle tests test the limits, not the convention)."""
    joints = upu3.inverse_kinematics(PAPER, POSE[None]).joint_position[0]
    np.testing.assert_allclose(joints, hand_joints(PAPER, POSE), atol=1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_kernel_and_reference_find_the_same_first_violation(method, rng):
    m = upu3.Manipulator(
        limits={"stroke": (0.2, 0.45), "phi10_deg": (-4.0, 4.0), "phi21_deg": (-6.0, 5.0)}
    )
    messages = set()
    for _ in range(20):
        position = m.central_position + rng.uniform(-0.12, 0.12, (50, 3))
        v, a = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
        found = []
        for engine in upu3.ENGINES:
            try:
                upu3.inverse_dynamics(
                    m, position, v, a, method=method, reactions=False, engine=engine
                )
                found.append(None)
            except LimitError as error:
                found.append(str(error))
        assert found[0] == found[1]
        messages.add(found[0].split(":")[1].split("=")[0] if found[0] else None)
    assert len(messages) >= 3  # both angles and the stroke were met


def test_singular_and_unreachable_poses_come_before_the_limits():
    m = upu3.Manipulator(limits={"stroke": (0.3, 0.35)})
    far = m.central_position + [0.0, 0.0, 5.0]  # every slider beyond l2: cannot be assembled
    zero = np.zeros((1, 3))
    for allow in (False, True):
        with pytest.raises(upu3.UnreachablePoseError):
            upu3.inverse_dynamics(m, far[None], zero, zero, allow_limits=allow)


# ------------------------------------------------------------------ the model and its file
def test_default_stroke_is_the_cylinder_and_follows_it():
    assert PAPER.limits == Limits(stroke=(0.0, 1.0))
    assert PAPER.limits.phi10_deg is None and PAPER.limits.phi21_deg is None
    longer = dataclasses.replace(PAPER, cylinder_length=1.2, cylinder_com=0.5)
    assert longer.limits.stroke == (0.0, 1.2)
    fixed = upu3.Manipulator(limits={"stroke": (0.1, 0.8)})
    assert dataclasses.replace(fixed, cylinder_length=1.2, cylinder_com=0.5).limits.stroke == (
        0.1,
        0.8,
    )


@pytest.mark.parametrize("case", list(upu3.PAPER_CASES))
def test_the_paper_cases_lie_inside_the_default_limits(case):
    motion = upu3.paper_motion(case, PAPER)
    t = np.linspace(0.0, 3.0, 301)
    result = upu3.solve_motion(PAPER, motion, t)  # no LimitError
    sliders = result.joint_position[..., 2]
    # By hand, the vertical case's sliders run from l1 down to their value at t = 3 s.
    if case == "vertical":
        assert sliders.max() == pytest.approx(vertical_slider(PAPER, 0.0), abs=1e-12)
        assert sliders.min() == pytest.approx(vertical_slider(PAPER, 3.0), abs=1e-12)
    assert 0.0 < sliders.min() and sliders.max() < PAPER.cylinder_length


@pytest.mark.parametrize(
    "limits, words",
    [
        ({"stroke": (0.5, 0.5)}, "limits.stroke = [0.5, 0.5]: min must be below max (m)"),
        ({"stroke": (0.6, 0.2)}, "limits.stroke = [0.6, 0.2]: min must be below max"),
        ({"stroke": (-0.1, 0.5)}, "limits.stroke = [-0.1, 0.5]: min -0.1 m is below 0"),
        ({"stroke": (0.1, 1.5)}, "limits.stroke = [0.1, 1.5]: max 1.5 m is beyond cylinder_length"),
        ({"stroke": (0.1, math.inf)}, "limits.stroke[1] = inf: must be finite"),
        ({"stroke": (0.1,)}, "limits.stroke = (0.1,): expected [min, max] in m"),
        ({"phi10_deg": (-400.0, 10.0)}, "limits.phi10_deg[0] = -400.0: must be at most 360"),
        ({"phi21_deg": (10.0, -10.0)}, "limits.phi21_deg = [10.0, -10.0]: min must be below"),
        ({"phi21_deg": (float("nan"), 1.0)}, "limits.phi21_deg[0] = nan: must be finite"),
        ({"phi10_deg": ("a", 1.0)}, "limits.phi10_deg[0] = 'a': expected a number"),
        ({"strok": (0.1, 0.2)}, "unknown key 'limits.strok'"),
    ],
)
def test_bad_limits_are_refused_in_one_line(limits, words):
    with pytest.raises(upu3.ConfigError) as caught:
        upu3.Manipulator(limits=limits)
    assert str(caught.value).startswith(words), str(caught.value)
    assert "\n" not in str(caught.value) and "np." not in str(caught.value)


def test_limits_round_trip_through_toml(tmp_path):
    given = upu3.Manipulator(limits={"stroke": [0.05, 0.9], "phi21_deg": [-20, 25.5]})
    path = tmp_path / "limits.toml"
    path.write_text(given.to_toml())
    back = upu3.Manipulator.from_toml(path)
    assert back == given and back.limits == given.limits
    assert back.limits.phi10_deg is None and back.limits.phi21_deg == (-20.0, 25.5)
    # to_dict has the file's sections; an absent limit is left out, as in the file
    assert given.to_dict()["limits"] == {"stroke": (0.05, 0.9), "phi21_deg": (-20.0, 25.5)}
    assert upu3.Manipulator.from_mapping(given.to_dict()) == given


def test_dump_writes_the_derived_stroke_commented_out(tmp_path):
    text = PAPER.to_toml()
    assert re.search(
        r"(?m)^# stroke = \[0\.0, 1\.0\] .*derived: \[0, geometry\.cylinder_length\]", text
    )
    assert re.search(r"(?m)^# phi10_deg = .*absent: unlimited", text)
    # Edited and read back, the stroke is derived again from the new cylinder.
    edited = re.sub(r"(?m)^cylinder_length = [^ ]+", "cylinder_length = 1.1", text)
    edited = re.sub(r"(?m)^cylinder = \[.*?\]", "cylinder = [0.01, 0.41, 0.41]", edited)
    path = tmp_path / "m.toml"
    path.write_text(edited)
    assert upu3.Manipulator.from_toml(path).limits.stroke == (0.0, 1.1)


def test_toml_errors_name_the_file_and_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[limits]\nstroke = [0.9, 0.1]\n")
    with pytest.raises(upu3.ConfigError, match=r"bad\.toml: limits\.stroke = \[0\.9, 0\.1\]: min"):
        upu3.Manipulator.from_toml(path)
    path.write_text("[limits]\nphi10 = [-10, 10]\n")
    with pytest.raises(upu3.ConfigError, match=r"unknown key 'limits\.phi10'; did you mean"):
        upu3.Manipulator.from_toml(path)
    path.write_text("[geometry]\nstroke = [0.1, 0.2]\n")
    with pytest.raises(upu3.ConfigError, match=r"did you mean 'limits\.stroke'\?"):
        upu3.Manipulator.from_toml(path)
    path.write_text("[limits]\nstroke = [0.1, 1.5]\n")
    with pytest.raises(upu3.ConfigError, match=r"max 1\.5 m is beyond geometry\.cylinder_length"):
        upu3.Manipulator.from_toml(path)


# ------------------------------------------------------------------ the command line
def _limited_config(tmp_path) -> str:
    low = vertical_slider(PAPER, 2.05)
    path = tmp_path / "limited.toml"
    path.write_text(f"[limits]\nstroke = [{low!r}, 0.95]\n")
    return str(path)


def test_solve_refuses_and_allow_limits_warns(tmp_path, capsys):
    config = _limited_config(tmp_path)
    # The paper's case asked for (with no motion option it is scaled to fit the limits).
    args = ("solve", "--case", "vertical", "--config", config, "--samples", "31")
    status, out, err = run(capsys, *args)
    one_line_error(status, out, err)
    assert "leg A at t = 2.1 s (sample 21): slider position lambda32 = " in err
    status, out, err = run(capsys, *args, "--allow-limits")
    assert status == 0 and len(out.splitlines()) == 32
    assert err.startswith("upu3: warning: leg A at t = 2.1 s (sample 21)")
    assert "10 sample(s) beyond the joint limits (allowed)" in err


def test_check_reports_the_violations(tmp_path, capsys):
    config = _limited_config(tmp_path)
    status, out, _ = run(capsys, "check", "--config", config, "--case", "vertical")
    assert status == 0
    assert re.search(
        r"(?m)^joint limits: 10 of 31 samples beyond them, first leg A at t = 2\.1 s "
        r"\(sample 21\): slider position",
        out,
    )
    status, out, err = run(capsys, "check", "--strict", "--base-axis", "tangent", "--config",
                           config, "--case", "vertical")  # fmt: skip
    assert status == 1 and "10 of 31 samples beyond the joint limits, first leg A" in err
    # --allow-limits: reported, and no failure of --strict.
    status, out, err = run(capsys, "check", "--strict", "--base-axis", "tangent", "--config",
                           config, "--case", "vertical", "--allow-limits")  # fmt: skip
    assert status == 0 and err == ""
    assert "joint limits: 10 of 31 samples beyond them, first leg A" in out and "(allowed)" in out
    status, out, _ = run(capsys, "check")
    assert "joint limits: every sample within them" in out


def test_config_prints_the_limits_section(tmp_path, capsys):
    status, out, _ = run(capsys, "config", "--config", _limited_config(tmp_path))
    assert status == 0
    assert re.search(r"(?m)^\[limits\]", out) and re.search(r"(?m)^stroke = \[0\.", out)


def test_reproduce_and_verify_take_allow_limits(tmp_path, capsys):
    config = _limited_config(tmp_path)
    # Without --allow-limits the examples are scaled to keep within the limits (and say
    # why: tests/analysis/test_fit.py); with it, the paper's run, and warn.
    status, out_text, err = run(capsys, "-v", "verify", "--config", config, "--random", "0",
                                "--samples", "7")  # fmt: skip
    assert status == 0 and "all 3 cases agree" in out_text
    assert "upu3: verify: vertical example scaled by" in err
    assert "beyond the stroke limit min" in err and "(allowed)" not in err
    status, out_text, err = run(capsys, "verify", "--config", config, "--random", "0",
                                "--samples", "7", "--allow-limits")  # fmt: skip
    assert status == 0 and "all 3 cases agree" in out_text
    assert "beyond the joint limits (allowed)" in err and "scaled" not in err


def test_allow_limits_runs_the_paper_default_and_warns(capsys, tmp_path):
    from upu3.analysis.fit import fit_example

    config = config_file(capsys, tmp_path / "narrow.toml", stroke=(0.1, 0.9))
    m = upu3.Manipulator.from_toml(config)
    assert fit_example("vertical", [m], within_joint_limits=False).factor == 1.0
    status, out, err = run(capsys, "solve", "--config", config, "--allow-limits")
    assert status == 0 and "scaled" not in err
    assert err.startswith("upu3: warning: leg A at t = 2.3 s (sample 23): slider position")
    status, paper, _ = run(
        capsys, "solve", "--config", config, "--case", "vertical", "--allow-limits"
    )
    assert out == paper
    # check reports the poses beyond the limits of a motion given.
    status, out, err = run(capsys, "check", "--config", config, "--case", "vertical")
    assert status == 0 and err == ""
    # By hand: lambda32 = hypot(0.4268, 0.1) - 0.6 < 0.1 m where G is above z = 0.5458 m,
    # 0.15 (1 - cos(pi t / 3)) > 0.2542 m: t > 2.233 s, the 8 samples t = 2.3 ... 3.0 s.
    assert "motion: vertical, 31 samples" in out
    assert "joint limits: 8 of 31 samples beyond them, first leg A at t = 2.3 s" in out
